"""rsl_rl's PPO (``OnPolicyRunner``) on :class:`~mc_gym.envs.wrappers.RslRlVecEnv`.

The runner config is ``configs/agents/rsl_rl_ppo.yml``'s entry of the task (``runner``,
``num_envs``, ``env_kwargs``, ``n_timesteps``); the run folder gets rsl_rl's
tensorboard events and its checkpoints ``model_<iteration>.pt``, which ``resume``
continues from.
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import yaml

from mc_gym.agents.algorithms import CONFIG_DIR, ModelCard
from mc_gym.agents.demonstrations import make_task
from mc_gym.exceptions import AgentError

__all__ = ["RslRlActor", "train_rsl_rl"]

_KEYS = {"num_envs", "env_kwargs", "n_timesteps", "runner"}


def _config(task: str, path: str | Path | None) -> dict:
    file = Path(path) if path is not None else CONFIG_DIR / "rsl_rl_ppo.yml"
    entries = yaml.safe_load(file.read_text()) or {}
    if task not in entries:
        raise AgentError(f"{file}: no entry for task {task!r}; it has {', '.join(entries)}")
    entry = dict(entries[task])
    unknown = sorted(set(entry) - _KEYS)
    if unknown:
        raise AgentError(f"{file} [{task}]: unknown keys {unknown}; the keys are {sorted(_KEYS)}")
    return entry


def _latest(run: Path) -> Path | None:
    found = [
        (int(m.group(1)), p)
        for p in run.glob("model_*.pt")
        if (m := re.search(r"model_(\d+)", p.name))
    ]
    return max(found)[1] if found else None


def train_rsl_rl(
    task: str,
    out: str | Path,
    n_envs: int | None,
    total_steps: int | None,
    resume: str | Path | None,
    seed: int,
    config_path: str | Path | None,
    init: str | Path | None = None,
) -> Path:
    """Train rsl_rl's PPO; returns the last checkpoint."""
    from rsl_rl.runners import OnPolicyRunner

    from mc_gym.agents.training import TRAIN_SEEDS
    from mc_gym.envs.wrappers import RslRlVecEnv

    if init is not None:
        raise AgentError("rsl_rl_ppo starts from scratch or --resume; --init takes SB3 models")
    entry = _config(task, config_path)
    make_task(task).close()
    run = (
        Path(resume)
        if resume is not None
        else Path(out) / f"rsl_rl_ppo-{task.split('/')[-1]}-s{seed}"
    )
    start = _latest(run) if resume is not None else None
    if resume is not None and start is None:
        raise AgentError(f"{run}: no checkpoint to resume from")
    runner_cfg = {**entry["runner"], "seed": seed}
    num_envs = n_envs or int(entry.get("num_envs", 1))
    env_kwargs = {"low_level": "statics", **entry.get("env_kwargs", {}), "scene_seeds": TRAIN_SEEDS}
    env = RslRlVecEnv(task, num_envs=num_envs, seed=seed, **env_kwargs)
    run.mkdir(parents=True, exist_ok=True)
    runner = OnPolicyRunner(env, runner_cfg, log_dir=str(run), device="cpu")
    if start is not None:
        runner.load(str(start))
    steps = int(float(total_steps or entry.get("n_timesteps", 1e4)))
    per_iteration = num_envs * int(runner_cfg["num_steps_per_env"])
    done = (runner.current_learning_iteration or 0) * per_iteration
    iterations = max((steps - done + per_iteration - 1) // per_iteration, 1)
    runner.learn(num_learning_iterations=iterations)
    env.close()
    last = _latest(run)
    assert last is not None  # the runner saves once at the end
    wrapper: list[tuple[str, dict]] = [("mc_gym.envs.wrappers.FlatContactAction", {})]
    notes = {"runner": runner_cfg, "num_envs": num_envs}
    ModelCard("rsl_rl_ppo", task, wrapper, env_kwargs, notes).save(last)
    return last


class RslRlActor:
    """The deterministic actor of an rsl_rl checkpoint, on one observation dict."""

    def __init__(self, checkpoint: str | Path, card: ModelCard) -> None:
        from rsl_rl.runners import OnPolicyRunner

        from mc_gym.envs.wrappers import RslRlVecEnv

        kwargs = {k: v for k, v in card.env_kwargs.items() if k != "scene_seeds"}
        env = RslRlVecEnv(card.task, num_envs=1, **kwargs)
        runner = OnPolicyRunner(env, dict(card.notes["runner"]), log_dir=None, device="cpu")
        runner.load(str(checkpoint))
        self.actor = runner.get_inference_policy()
        self.space = env.envs[0].env.observation_space  # the Dict before flattening
        env.close()

    def __call__(self, observation: dict[str, np.ndarray]) -> np.ndarray:
        """The flat action's mean (move scores, then ``where``)."""
        import gymnasium as gym
        import torch
        from tensordict import TensorDict

        flat = torch.as_tensor(gym.spaces.flatten(self.space, observation))[None]
        group = TensorDict({"policy": flat, "critic": flat}, batch_size=[1])
        with torch.no_grad():
            return self.actor(group).numpy()[0]
