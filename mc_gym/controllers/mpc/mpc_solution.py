"""What a centroidal MPC returns, and how a previous answer seeds the next one."""

from __future__ import annotations

import bisect
from typing import NamedTuple

import numpy as np

from mc_gym.controllers.mpc.mpc_horizon import MpcHorizon, PhaseKey

__all__ = ["MpcSolution", "failed_solution", "shifted_intervals"]


class MpcSolution(NamedTuple):
    r"""A planned COM trajectory over the horizon, or why there is none.

    Accelerations are constant over each interval (zero-order hold), so the COM is
    piecewise quadratic in time and :meth:`sample` is exact between knots.

    Attributes:
        success: whether the plan satisfies every constraint.
        t: (N + 1,) knot times from 0 [s].
        com: (N + 1, 3) COM positions at the knots [m]; ``com[-1]`` is the target.
        com_vel: (N + 1, 3) COM velocities [m/s]; ``com_vel[-1]`` is zero.
        com_acc: (N, 3) COM acceleration over interval k, :math:`[t_k, t_{k+1})` [m/s²].
        solve_time: wall time of :meth:`solve` [s].
        reason: empty on success, else why the request is infeasible.
        phase: (N,) phase index of each interval.
        angular_momentum: (N + 1, 3) :math:`L_G` at the knots [kg m²/s]; zero where the
            formulation keeps :math:`\dot L_G = 0`; NaN on its yaw axis where it is not
            modelled.
        wrenches: per interval, (n_contacts, 6) contact wrenches ``[f; tau]`` taken at
            each patch center, world frame [N, N m]; empty for acceleration-only
            formulations.
        iterations: QP solver iterations, summed over the QPs solved.
        qp_count: QPs solved (SQP iterations for the nonlinear formulation).
        warm_started: whether a previous solution seeded this one.
    """

    success: bool
    t: np.ndarray
    com: np.ndarray
    com_vel: np.ndarray
    com_acc: np.ndarray
    solve_time: float
    reason: str
    phase: np.ndarray
    angular_momentum: np.ndarray
    wrenches: tuple[np.ndarray, ...]
    iterations: int
    qp_count: int
    warm_started: bool

    @property
    def duration(self) -> float:
        """Length of the horizon [s]."""
        return float(self.t[-1])

    def sample(self, time: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """COM position, velocity and acceleration at ``time`` [s], clamped to the horizon.

        After the horizon the COM stays at the target, at rest.
        """
        if time >= self.t[-1]:
            return self.com[-1].copy(), np.zeros(3), np.zeros(3)
        # Python's bisect and min/max: np.clip's dispatch costs more than the search.
        k = min(max(bisect.bisect_right(self.t, time) - 1, 0), len(self.t) - 2)
        tau = max(time - float(self.t[k]), 0.0)
        acc = self.com_acc[k]
        vel = self.com_vel[k] + tau * acc
        return self.com[k] + tau * self.com_vel[k] + 0.5 * tau**2 * acc, vel, acc.copy()


def failed_solution(
    horizon: MpcHorizon, reason: str, solve_time: float, iterations: int = 0, qp_count: int = 0
) -> MpcSolution:
    """A ``success=False`` answer with NaN trajectories on the horizon's knots."""
    n = horizon.num_intervals
    nan = np.full((n + 1, 3), np.nan)
    return MpcSolution(
        success=False,
        t=horizon.t.copy(),
        com=nan,
        com_vel=nan.copy(),
        com_acc=np.full((n, 3), np.nan),
        solve_time=solve_time,
        reason=reason,
        phase=horizon.phase.copy(),
        angular_momentum=nan.copy(),
        wrenches=(),
        iterations=iterations,
        qp_count=qp_count,
        warm_started=False,
    )


def shifted_intervals(
    previous: MpcSolution | None,
    previous_keys: tuple[PhaseKey, ...],
    com: np.ndarray,
    com_vel: np.ndarray,
    horizon: MpcHorizon,
    tolerance: float = 0.02,
) -> np.ndarray | None:
    """Map each new interval to the previous solution's interval at the same instant.

    The time elapsed since the previous call: when the new horizon ends like the
    previous one (same last phase, no longer), it is the difference of their lengths
    (a horizon shrinking towards a fixed end, e.g. replanning the rest of a step from
    the measured state); otherwise the time of the previous knot nearest to
    ``(com, com_vel)`` (a receding horizon that grew new phases starts where the last
    plan said the robot would be).

    Returns:
        (N,) index of the previous interval for each new one, -1 where the previous
        plan has none (beyond its end); None when neither rule applies (no previous
        plan, or no knot with position and velocity within ``tolerance`` [m], [m/s]).
    """
    if previous is None or not previous.success or not previous_keys:
        return None
    elapsed = float(previous.t[-1] - horizon.t[-1])
    if previous_keys[-1] != horizon.keys[-1] or elapsed < -1e-9:
        distance = np.linalg.norm(previous.com - com, axis=1) + np.linalg.norm(
            previous.com_vel - com_vel, axis=1
        )
        start = int(np.argmin(distance))
        if distance[start] > tolerance:
            return None
        elapsed = float(previous.t[start])
    midpoints = elapsed + 0.5 * (horizon.t[:-1] + horizon.t[1:])
    index = np.searchsorted(previous.t, midpoints, side="right") - 1
    index[midpoints >= previous.t[-1]] = -1
    return index
