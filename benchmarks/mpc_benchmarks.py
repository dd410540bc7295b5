"""Centroidal MPC benchmarks (issue 7): first, cold and warm solve times per formulation.

Three 2 s horizons over 2-4 contact phases of a 33 kg G1-like robot (soles 0.2 m x
0.1 m, μ = 0.7): a weight shift (2 phases), one step (3 phases) and a step-up onto a
10 cm step with a hand on a wall (4 phases).

- *First*: the first solve of a new controller on newly built patches: the contact
  sets' wrench cones (Prop. 5: facet enumeration where no closed form applies) and
  static regions, the COM polytopes, their acceleration cones and the condensing are
  all computed, then the QP is solved without an initial guess.
- *Cold*: a controller that has solved the first request re-solves from the state
  one interval (0.1 s) later, on the horizon shortened accordingly, with
  ``warm_start=False``: the new COM polytopes' acceleration cones and the QP (eq.
  56-58 for the linearized centroidal MPC) are built and the QP solved without an
  initial guess, on the contact sets' wrench cones known from the first solve. This
  is the chapter's measure ("sub-millisecond computation times to solve the QP (56),
  (57), and (58)"): contact sets recur along a plan, and each set's cone is
  computed once (the polyhedral step of Prop. 5, §2.2.2), not per solve.
- *Warm*: the same re-solve with the shifted previous solution as initial guess.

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


def _times(cls: type, repeat: int) -> tuple[dict[str, list[float]], list[str]]:
    times: dict[str, list[float]] = {"first": [], "cold": [], "warm": []}
    notes = []
    for name in scenarios():
        runs: dict[str, list[float]] = {kind: [] for kind in times}
        iters: tuple[int, ...] = ()
        for _ in range(repeat):
            phases, target = scenarios()[name]  # new patches: no per-patch caches either
            mpc = cls(MASS)
            started = time.perf_counter()
            first = mpc.solve(COM, np.zeros(3), phases, target)
            runs["first"].append(time.perf_counter() - started)
            if not first.success:
                notes.append(f"{name}: {first.reason}")
                break
            kwargs = (
                {"angular_momentum": first.angular_momentum[1]}
                if cls is NonlinearCentroidalMPC
                else {}
            )
            shifted = _shifted(phases, float(first.t[1]))
            later = (first.com[1], first.com_vel[1], shifted, target)
            started = time.perf_counter()
            again = mpc.solve(*later, **kwargs)
            runs["warm"].append(time.perf_counter() - started)
            other = cls(MASS)  # the same caches as mpc had before its warm solve
            other.solve(COM, np.zeros(3), phases, target)
            started = time.perf_counter()
            cold = other.solve(*later, warm_start=False, **kwargs)
            runs["cold"].append(time.perf_counter() - started)
            iters = (first.iterations, cold.iterations, again.iterations)
        if runs["warm"]:
            for kind in times:
                times[kind].extend(runs[kind])
            figures = " / ".join(f"{1e3 * np.median(runs[kind]):.2f}" for kind in times)
            notes.append(
                f"{name.split(' (')[0]}: {figures} ms, {' / '.join(map(str, iters))} QP iterations"
            )
    return times, notes


def mpc_rows(repeat: int = 15) -> list[Row]:
    """First, cold and warm solve times of the three formulations on 2 s horizons."""
    threads = os.environ.get("OPENBLAS_NUM_THREADS", "unset")
    rows = []
    reported = (None, "reported")
    goals = {
        LinearizedMPC: ((20e-3, "≤ 20 ms (chapter [3])"), reported, (2e-3, "≤ 2 ms")),
        LinearizedCentroidalMPC: (
            reported,
            (1e-3, "≤ 1 ms (chapter: sub-ms QP)"),
            (1e-3, "≤ 1 ms"),
        ),
        NonlinearCentroidalMPC: (reported, reported, reported),
    }
    labels = {
        "first": "first solve, new contacts",
        "cold": "cold solve, known contact sets",
        "warm": "warm solve, shifted horizon",
    }
    for cls, targets in goals.items():
        times, notes = _times(cls, repeat)
        if not times["first"]:
            rows.append(Row(f"{cls.__name__} solve", float("nan"), None, "", "", "; ".join(notes)))
            continue
        note = (
            "first / cold / warm per scenario: "
            + "; ".join(notes)
            + f"; OPENBLAS_NUM_THREADS={threads}"
        )
        for (kind, label), (goal, text) in zip(labels.items(), targets, strict=True):
            rows.append(
                Row(
                    f"{cls.__name__} {label}",
                    float(np.median(times[kind])),
                    goal,
                    "goal" if goal is not None else "",
                    text,
                    note if kind == "first" else "",
                )
            )
    return rows


if __name__ == "__main__":
    from benchmarks.timing import print_table

    print_table(mpc_rows())
