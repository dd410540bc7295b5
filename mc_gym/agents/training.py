"""RL training runs: SB3 (PPO, SAC, MaskablePPO) and rsl_rl's PPO on the contact tasks.

A run folder ``<out>/<algo>-<Task>-s<seed>/`` holds the tensorboard events (``tb/``),
checkpoints (``checkpoints/model_<steps>_steps.zip``), ``evaluations.csv`` (the
success rate on the validation scene seeds, every ``eval_freq`` decisions), the model
of the best validation so far ``best_model.zip`` and the final ``model.zip``, each
with its card. Training scenes are drawn from ``train_seeds``,
apart from the validation seeds and from any held-out seeds of a comparison.
"""

from __future__ import annotations

import csv
import re
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from mc_gym.agents.algorithms import (
    AgentConfig,
    ModelCard,
    algorithm_class,
    check_spaces,
    load_agent_config,
)
from mc_gym.agents.demonstrations import make_task
from mc_gym.agents.evaluation import run_episode
from mc_gym.exceptions import AgentError

__all__ = ["TRAIN_SEEDS", "VALIDATION_SEEDS", "latest_checkpoint", "train"]

TRAIN_SEEDS = (0, 4000)  # scene seeds of training (the demonstrations: 1000-1159)
VALIDATION_SEEDS = tuple(range(4900, 4910))  # periodic evaluation; held-out from 5000 on


def run_folder(out: str | Path, algo: str, task: str, seed: int) -> Path:
    return Path(out) / f"{algo}-{task.split('/')[-1]}-s{seed}"


def latest_checkpoint(run: Path) -> Path | None:
    """The checkpoint with the most steps in a run folder."""
    found = []
    for path in (run / "checkpoints").glob("model_*_steps.zip"):
        match = re.search(r"model_(\d+)_steps", path.name)
        if match:
            found.append((int(match.group(1)), path))
    return max(found)[1] if found else None


def _env_kwargs(config: AgentConfig) -> dict[str, Any]:
    return {**config.env_kwargs, "scene_seeds": TRAIN_SEEDS}


def _callbacks(
    run: Path,
    card: ModelCard,
    n_envs: int,
    checkpoint_freq: int,
    eval_freq: int,
    seeds: Sequence[int],
) -> Any:
    """Checkpoints every ``checkpoint_freq`` decisions and validation every ``eval_freq``."""
    from stable_baselines3.common.callbacks import BaseCallback, CallbackList, CheckpointCallback

    class Validation(BaseCallback):
        """Greedy episodes on the validation seeds; success rate to tensorboard and CSV."""

        def __init__(self) -> None:
            super().__init__()
            self.last, self.best = -eval_freq, -1.0

        def _on_step(self) -> bool:
            if self.num_timesteps - self.last < eval_freq:
                return True
            self.last = self.num_timesteps
            results = [run_episode(self.model, card, s) for s in seeds]
            rate = sum(r.success for r in results) / len(results)
            self.logger.record("eval/success_rate", rate)
            self.logger.record(
                "eval/failed_moves", sum(r.failed_moves for r in results) / len(results)
            )
            path = run / "evaluations.csv"
            new = not path.exists()
            with path.open("a", newline="") as file:
                writer = csv.writer(file)
                if new:
                    writer.writerow(["timesteps", "success_rate", "seeds"])
                writer.writerow([self.num_timesteps, rate, len(results)])
            if rate >= self.best:  # the latest of the best: validation picks the model
                self.best = rate
                self.model.save(str(run / "best_model.zip"))
                ModelCard(card.algo, card.task, card.env_wrapper, card.env_kwargs,
                          {**card.notes, "timesteps": self.num_timesteps,
                           "validation_success": rate}).save(run / "best_model.zip")  # fmt: skip
            return True

    every = max(checkpoint_freq // n_envs, 1)  # the callback counts vector steps
    checkpoints = CheckpointCallback(every, str(run / "checkpoints"), name_prefix="model")
    return CallbackList([checkpoints, Validation()])


def train(
    algo: str,
    task: str,
    out: str | Path = "runs",
    init: str | Path | None = None,
    n_envs: int | None = None,
    total_steps: int | None = None,
    resume: str | Path | None = None,
    seed: int = 0,
    config_path: str | Path | None = None,
    checkpoint_freq: int = 2000,
    eval_freq: int = 2000,
    eval_seeds: Sequence[int] = VALIDATION_SEEDS,
    progress_bar: bool = True,
) -> Path:
    """Train (or go on training) an agent; returns the final model file.

    Args:
        algo: ``ppo``, ``sac``, ``maskable_ppo`` or ``rsl_rl_ppo``.
        task: task id.
        out: folder of the run folders.
        init: a model to start from (behaviour cloning's; same algorithm and task).
        n_envs: environments (default: the config's), in subprocesses when > 1.
        total_steps: decisions to train (default: the config's ``n_timesteps``).
        resume: a run folder whose latest checkpoint to go on from.
        seed: seed of the run.
        config_path: hyperparameter file (default ``configs/agents/<algo>.yml``).
        checkpoint_freq: decisions between checkpoints.
        eval_freq: decisions between validation rounds.
        eval_seeds: validation scene seeds.
        progress_bar: show a progress bar (:class:`TrainingProgress`, a line every few
            seconds in a log).
    """
    if algo == "rsl_rl_ppo":
        from mc_gym.agents.rsl_rl_training import train_rsl_rl

        return train_rsl_rl(task, out, n_envs, total_steps, resume, seed, config_path, init)
    from stable_baselines3.common.env_util import make_vec_env
    from stable_baselines3.common.vec_env import DummyVecEnv, SubprocVecEnv

    config = load_agent_config(algo, task, config_path)
    n_envs = n_envs or config.n_envs
    steps = total_steps or config.n_timesteps
    run = Path(resume) if resume is not None else run_folder(out, algo, task, seed)
    card = ModelCard.of(config, n_envs=n_envs, train_seeds=list(TRAIN_SEEDS))
    kwargs = _env_kwargs(config)
    make_task(task).close()  # an unknown task fails before any subprocess starts
    env = make_vec_env(
        lambda: card.make_env(**kwargs),
        n_envs=n_envs,
        seed=seed,
        vec_env_cls=SubprocVecEnv if n_envs > 1 else DummyVecEnv,
    )
    cls = algorithm_class(algo)
    start = latest_checkpoint(run) if resume is not None else None
    if resume is not None and start is None:
        raise AgentError(f"{run}: no checkpoint to resume from")
    source = start or init
    if source is not None:
        model = cls.load(str(source), env=env, device="cpu", tensorboard_log=str(run / "tb"))
        check_spaces(model, env, str(source))
    else:
        model = cls(
            config.policy, env, policy_kwargs=config.policy_kwargs, seed=seed, device="cpu",
            tensorboard_log=str(run / "tb"), **config.hyperparameters,
        )  # fmt: skip
    run.mkdir(parents=True, exist_ok=True)
    card.save(run / "card.json")  # the checkpoints' card
    remaining = max(steps - (model.num_timesteps if start is not None else 0), 0)
    callbacks = [_callbacks(run, card, n_envs, checkpoint_freq, eval_freq, eval_seeds)]
    if progress_bar:
        from mc_gym.agents.training_progress import TrainingProgress

        callbacks.append(TrainingProgress(remaining, f"train {algo} {task}"))
    model.learn(
        remaining,
        callback=callbacks,
        reset_num_timesteps=start is None,
        tb_log_name="run",
    )
    final = run / "model.zip"
    model.save(str(final))
    notes = {"n_envs": n_envs, "timesteps": model.num_timesteps, "init": str(init or "")}
    ModelCard.of(config, **notes).save(final)
    env.close()
    return final
