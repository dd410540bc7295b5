"""Learned policies: inference per decision, training throughput on both cores, and the
policy's wall time per solved instance beside the stance search's on the same seeds."""

from __future__ import annotations

import sys
import time
from functools import partial
from pathlib import Path

import mc_gym  # noqa: F401  (registers the tasks)
from benchmarks.timing import Row, median_time

MODELS = Path(__file__).resolve().parents[1] / "models"
TASKS = ("mc_gym/Walk-v0", "mc_gym/Stairs-v0", "mc_gym/SteppingStones-v0", "mc_gym/TiltedSpiral-v0")
HELD_OUT = range(5000, 5010)  # the first held-out seeds of the README's table


def _model(task: str) -> Path | None:
    path = MODELS / f"{task.split('/')[-1]}.zip"
    return path if path.exists() else None


def inference_rows() -> list[Row]:
    """One greedy decision of each committed model (goal ≤ 1 ms on one core)."""
    from mc_gym.agents.algorithms import load_model
    from mc_gym.agents.evaluation import ModelPolicy

    rows = []
    for task in TASKS:
        path = _model(task)
        if path is None:
            continue
        model, card = load_model(path)
        env = card.make_env()
        observation, _ = env.reset(seed=HELD_OUT[0], options={"scene_seed": HELD_OUT[0]})
        decide = partial(ModelPolicy(model, env).scores, observation)
        seconds = median_time(decide, repeat=50, number=20)
        rows.append(Row(f"{task} policy inference / decision", seconds, 1e-3, "goal", "≤ 1×"))
        env.close()
    return rows


def throughput_rows(decisions: int = 2048) -> list[Row]:
    """PPO's training decisions per second with SubprocVecEnv on two cores against one
    env in the process (the same number of decisions, rollouts and updates)."""
    from stable_baselines3 import PPO
    from stable_baselines3.common.env_util import make_vec_env
    from stable_baselines3.common.vec_env import DummyVecEnv, SubprocVecEnv

    from mc_gym.agents.demonstrations import make_task
    from mc_gym.envs.wrappers import FlatContactAction

    def rate(n_envs: int) -> float:
        cls = SubprocVecEnv if n_envs > 1 else DummyVecEnv
        env = make_vec_env(lambda: FlatContactAction(make_task("mc_gym/Stairs-v0")), n_envs,
                           seed=0, vec_env_cls=cls)  # fmt: skip
        model = PPO("MultiInputPolicy", env, n_steps=256 // n_envs, batch_size=128, n_epochs=2,
                    seed=0, device="cpu")  # fmt: skip
        started = time.perf_counter()
        model.learn(decisions)
        elapsed = time.perf_counter() - started
        env.close()
        return decisions / elapsed

    one, two = rate(1), rate(2)
    note = f"{one:.1f} decisions/s with one env, {two:.1f} with two subprocesses"
    return [
        Row("PPO training on Stairs, 2 subprocess envs", two, one, "1 env", "reported", note, "/s")
    ]


def heldout_rows(time_limit: float = 60.0) -> list[Row]:
    """Wall time per solved instance, policy against search, on the first held-out seeds
    (goal: ≥ 10× below, ratio ≤ 0.1); the notes give both success counts."""
    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "agents"))
    from heldout import instance  # the README table's own instance runner

    rows = []
    for task in TASKS:
        path = _model(task)
        if path is None:
            continue
        runs = {
            p: [instance(p, task, s, str(path), time_limit) for s in HELD_OUT]
            for p in ("policy", "search")
        }
        per_solved = {}
        for planner, results in runs.items():
            solved = sum(r["success"] for r in results)
            per_solved[planner] = sum(r["wall_time"] for r in results) / max(solved, 1)
        note = ", ".join(f"{p} {sum(r['success'] for r in rs)}/{len(rs)}" for p, rs in runs.items())
        rows.append(Row(f"{task} wall time per solved instance, policy", per_solved["policy"],
                        per_solved["search"], "search", "≤ 0.1×", note))  # fmt: skip
    return rows
