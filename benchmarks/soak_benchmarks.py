"""The soak: many random masked decisions per task, checking that nothing breaks or leaks.

Each task takes random moves among the unmasked ones (uniform ``where``), resetting
when an episode ends, so it meets many scene seeds. It checks that no step raises,
that every observation and reward is finite, and that the resident memory after the
last decision is the one after the first ``checkpoint`` decisions (a leak grows it).
Run it alone with ``python -m benchmarks soak``.
"""

from __future__ import annotations

import sys
import time
from collections.abc import Mapping
from pathlib import Path
from typing import Any, NamedTuple

import gymnasium as gym
import numpy as np

import mc_gym  # noqa: F401  (registers the tasks)
from benchmarks.timing import Row
from mc_gym.envs import TASK_IDS

STATICS_DECISIONS = 10_000
WBC_DECISIONS = 500


class SoakResult(NamedTuple):
    """What one task's soak met: decisions made, wall time [s], episodes, the first
    exception (empty when none), non-finite observations or rewards, and the resident
    memory [MiB] after ``checkpoint`` decisions and after the last."""

    decisions: int
    seconds: float
    episodes: int
    error: str
    non_finite: int
    checkpoint: int
    rss_checkpoint: float
    rss_last: float


def resident_mib() -> float:
    """This process's resident memory [MiB] (Linux's ``VmRSS``; NaN elsewhere)."""
    status = Path("/proc/self/status")
    if not status.exists():
        return float("nan")
    for line in status.read_text().splitlines():
        if line.startswith("VmRSS:"):
            return int(line.split()[1]) / 1024
    return float("nan")


def _finite(observation: Mapping[str, Any], reward: float, info: Mapping[str, Any]) -> bool:
    values = [np.asarray(v, dtype=float) for v in observation.values()]
    terms = [reward, *info.get("reward_terms", {}).values()]
    return all(np.all(np.isfinite(v)) for v in values) and bool(np.all(np.isfinite(terms)))


def soak(task: str, low_level: str, decisions: int, seed: int = 0) -> SoakResult:
    """Random masked decisions on one task (see the module docstring)."""
    env = gym.make(task, low_level=low_level)
    rng = np.random.default_rng(seed)
    observation, info = env.reset(seed=seed)
    checkpoint = min(1000, max(1, decisions // 5))
    episodes, non_finite, error = 1, 0, ""
    rss_checkpoint = float("nan")
    done = 0
    started = time.perf_counter()
    try:
        for done in range(1, decisions + 1):
            move = int(rng.choice(np.flatnonzero(info["action_mask"])))
            action = {"move": np.int64(move), "where": rng.uniform(-1, 1, 3).astype(np.float32)}
            observation, reward, terminated, truncated, info = env.step(action)
            non_finite += not _finite(observation, float(reward), info)
            if terminated or truncated:
                observation, info = env.reset()
                episodes += 1
                non_finite += not _finite(observation, 0.0, info)
            if done == checkpoint:
                rss_checkpoint = resident_mib()
            if done % checkpoint == 0:  # a long soak's log shows how far it got
                print(
                    f"{task} {low_level}: {done} decisions in {time.perf_counter() - started:.0f} s, "
                    f"{non_finite} non-finite, RSS {resident_mib():.0f} MiB",
                    file=sys.stderr,
                    flush=True,
                )
    except Exception as exception:  # the soak reports what a training run would meet
        error = f"decision {done}: {type(exception).__name__}: {exception}"
    seconds = time.perf_counter() - started
    rss_last = resident_mib()
    env.close()
    return SoakResult(
        done, seconds, episodes, error, non_finite, checkpoint, rss_checkpoint, rss_last
    )


def _row(task: str, low_level: str, result: SoakResult) -> Row:
    growth = result.rss_last - result.rss_checkpoint
    note = (
        f"{result.decisions} decisions ({result.decisions / result.seconds:.1f}/s), "
        f"{result.episodes} episodes, {result.non_finite} non-finite, "
        f"RSS {result.rss_checkpoint:.0f} MiB after {result.checkpoint} → "
        f"{result.rss_last:.0f} MiB after the last; {result.error or 'no exception'}"
    )
    return Row(f"{task} {low_level} soak, RSS growth", growth, None, "", "flat", note, " MiB")


def soak_rows(
    statics_decisions: int = STATICS_DECISIONS,
    wbc_decisions: int = WBC_DECISIONS,
    tasks: tuple[str, ...] = TASK_IDS,
) -> list[Row]:
    """Per task, the soak with ``low_level="statics"`` then with ``"wbc"``; each row is
    printed to stderr as it finishes (the whole soak takes hours on two cores)."""
    rows = []
    for low_level, decisions in (("statics", statics_decisions), ("wbc", wbc_decisions)):
        for task in tasks if decisions > 0 else ():
            row = _row(task, low_level, soak(task, low_level, decisions))
            print(f"{row.name}: {row.ours:+.1f} MiB; {row.note}", file=sys.stderr, flush=True)
            rows.append(row)
    return rows
