"""Decisions per second of the contact tasks, and where the time goes."""

from __future__ import annotations

import time

import gymnasium as gym
import numpy as np

import mc_gym  # noqa: F401  (registers the tasks)
from benchmarks.timing import Row
from mc_gym.envs import TASK_IDS


def _rollout(task: str, low_level: str, decisions: int) -> tuple[float, dict[str, float], str]:
    """Random masked moves: decisions per second, time by part [s], failure counts."""
    env = gym.make(task, low_level=low_level)
    rng = np.random.default_rng(0)
    _, info = env.reset(seed=0)
    base = env.unwrapped
    base.timing = dict.fromkeys(base.timing, 0.0)  # type: ignore[attr-defined]
    failures: dict[str, int] = {}
    started = time.perf_counter()
    for _ in range(decisions):
        move = int(rng.choice(np.flatnonzero(info["action_mask"])))
        action = {"move": np.int64(move), "where": rng.uniform(-1, 1, 3).astype(np.float32)}
        _, _, terminated, truncated, info = env.step(action)
        failures[info["failure"] or "ok"] = failures.get(info["failure"] or "ok", 0) + 1
        if terminated or truncated:
            _, info = env.reset()
    elapsed = time.perf_counter() - started
    env.close()
    counts = ", ".join(f"{k} {v}" for k, v in sorted(failures.items()))
    return decisions / elapsed, dict(base.timing), counts  # type: ignore[attr-defined]


def _parts(timing: dict[str, float]) -> str:
    total = sum(timing.values()) or 1.0
    return ", ".join(f"{k} {100 * v / total:.0f} %" for k, v in timing.items() if v > 0)


def decision_rows(decisions: int = 100, wbc_decisions: int = 6) -> list[Row]:
    """Per task, random masked moves with ``low_level="statics"`` (goal ≥ 200/s), and on
    Walk with ``low_level="wbc"``; the notes split the time by part."""
    rows = []
    for task in TASK_IDS:
        rate, timing, counts = _rollout(task, "statics", decisions)
        timing.pop("low_level", None)
        note = f"{counts}; {_parts(timing)}"
        rows.append(Row(f"{task} statics, decisions/s", rate, 200.0, "goal", "≥ 1×", note, ""))
    rate, timing, counts = _rollout("mc_gym/Walk-v0", "wbc", wbc_decisions)
    for part in ("low_level",):
        timing.pop(part, None)
    note = f"{counts}; {_parts(timing)}"
    rows.append(Row("mc_gym/Walk-v0 wbc, decisions/s", rate, None, "", "reported", note, ""))
    return rows
