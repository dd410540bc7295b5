"""Centroidal MPC benchmarks (issue 7): cold and warm solve times per formulation.

Three 2 s horizons over 2-4 contact phases of a 33 kg G1-like robot (soles 0.2 m x
0.1 m, μ = 0.7): a weight shift (2 phases), one step (3 phases) and a step-up onto a
10 cm step with a hand on a wall (4 phases). *Cold*: the first solve of a new
controller on newly built patches (contact cones, static regions, polytopes and
condensing computed, no warm start, nothing cached from an earlier solve).
*Warm*: the re-solve one interval (0.1 s) later from the planned state, on the
horizon shortened accordingly (caches and the shifted previous solution reused).
Each figure is the median over the scenarios and repetitions.
"""

from __future__ import annotations

import os
import time

import numpy as np

from benchmarks.timing import Row
from mc_gym.contact import ContactPatch
from mc_gym.controllers import LinearizedCentroidalMPC, LinearizedMPC, NonlinearCentroidalMPC

MASS = 33.0
COM = np.array([0.0, 0.0, 0.65])
_WALL = np.column_stack([[0.0, 1.0, 0.0], [0.0, 0.0, -1.0], [-1.0, 0.0, 0.0]])


def _foot(x: float, y: float, z: float = 0.0) -> ContactPatch:
    return ContactPatch.rectangle([x, y, z], np.eye(3), 0.1, 0.05, 0.7)


def scenarios() -> dict[str, tuple[list[tuple[list[ContactPatch], float]], np.ndarray]]:
    """Name -> (phases, COM target), each horizon 2 s long."""
    left, right = _foot(0.0, 0.1), _foot(0.0, -0.1)
    step, left_2 = _foot(0.25, -0.1, 0.1), _foot(0.15, 0.1)
    hand = ContactPatch.rectangle([0.45, -0.25, 1.0], _WALL, 0.05, 0.05, 0.7)
    return {
        "weight shift (2 phases)": (
            [([left, right], 1.0), ([left], 1.0)],
            np.array([0.0, 0.1, 0.65]),
        ),
        "one step (3 phases)": (
            [([left, right], 0.7), ([right], 0.6), ([left_2, right], 0.7)],
            np.array([0.075, 0.0, 0.65]),
        ),
        "step-up, hand on wall (4 phases)": (
            [
                ([left, right], 0.4),
                ([left, right, hand], 0.4),
                ([left, hand], 0.6),
                ([left, step, hand], 0.6),
            ],
            np.array([0.125, 0.0, 0.7]),
        ),
    }


def _shifted(phases: list[tuple[list[ContactPatch], float]], elapsed: float) -> list:
    (patches, duration), *rest = phases
    return [(patches, duration - elapsed), *rest]


def _times(cls: type, repeat: int) -> tuple[list[float], list[float], list[str]]:
    cold, warm, notes = [], [], []
    for name in scenarios():
        cold_s, warm_s, iters = [], [], (0, 0)
        for _ in range(repeat):
            phases, target = scenarios()[name]  # new patches: no per-patch caches either
            mpc = cls(MASS)
            started = time.perf_counter()
            first = mpc.solve(COM, np.zeros(3), phases, target)
            cold_s.append(time.perf_counter() - started)
            if not first.success:
                notes.append(f"{name}: {first.reason}")
                break
            kwargs = (
                {"angular_momentum": first.angular_momentum[1]}
                if cls is NonlinearCentroidalMPC
                else {}
            )
            shifted = _shifted(phases, float(first.t[1]))
            started = time.perf_counter()
            again = mpc.solve(first.com[1], first.com_vel[1], shifted, target, **kwargs)
            warm_s.append(time.perf_counter() - started)
            iters = (first.iterations, again.iterations)
        if warm_s:
            cold.extend(cold_s)
            warm.extend(warm_s)
            notes.append(
                f"{name.split(' (')[0]}: {1e3 * np.median(cold_s):.2f} / {1e3 * np.median(warm_s):.2f} ms, "
                f"{iters[0]} -> {iters[1]} QP iterations"
            )
    return cold, warm, notes


def mpc_rows(repeat: int = 15) -> list[Row]:
    """Cold and warm solve times of the three formulations on 2 s horizons."""
    threads = os.environ.get("OPENBLAS_NUM_THREADS", "unset")
    rows = []
    goals = {
        LinearizedMPC: ((20e-3, "≤ 20 ms (chapter [3])"), (2e-3, "≤ 2 ms")),
        LinearizedCentroidalMPC: ((1e-3, "≤ 1 ms"), (1e-3, "≤ 1 ms (chapter: sub-ms)")),
        NonlinearCentroidalMPC: ((None, "reported"), (None, "reported")),
    }
    for cls, ((cold_goal, cold_text), (warm_goal, warm_text)) in goals.items():
        cold, warm, notes = _times(cls, repeat)
        if not cold:
            rows.append(
                Row(f"{cls.__name__} solve", float("nan"), None, "", cold_text, "; ".join(notes))
            )
            continue
        note = "; ".join(notes) + f"; OPENBLAS_NUM_THREADS={threads}"
        peer = "goal" if cold_goal is not None else ""
        rows.append(
            Row(
                f"{cls.__name__} cold solve, 2 s horizon",
                float(np.median(cold)),
                cold_goal,
                peer,
                cold_text,
                note,
            )
        )
        rows.append(
            Row(
                f"{cls.__name__} warm solve, shifted horizon",
                float(np.median(warm)),
                warm_goal,
                peer,
                warm_text,
            )
        )
    return rows


if __name__ == "__main__":
    from benchmarks.timing import print_table

    print_table(mpc_rows())
