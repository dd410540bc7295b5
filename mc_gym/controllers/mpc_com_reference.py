r"""The contact FSM's COM reference planned by a centroidal MPC (§5), replanned on the way.

A step's COM motion is planned through its contact phases — the stance before the
step, then (removing a contact) the stance after it, or (adding one) the support that
holds the body's swing — to the step's target :math:`c(q_i)`, at rest. Every
``replan_period`` the remaining phases are planned again from the measured COM
position and velocity (receding horizon, warm-started), so the MPC closes the loop
the whole-body QP's COM task tracks:

.. math::

    \ddot c_{\text{task}} = \ddot c^{\text{mpc}}(t)
        + 2\sqrt{k}\,(\dot c^{\text{mpc}}(t) - \dot c) + k\,(c^{\text{mpc}}(t) - c).

A step the MPC finds infeasible at its start (or malformed for its model, e.g. a
target its last phase cannot hold) is left to the FSM's minimum-jerk reference; a
replanning it cannot solve keeps the last plan, which still ends at the target at rest
(falling back to the minimum-jerk profile mid-step would jump the reference back to
where that slower profile is: 12 cm on a stepping-stones step).
:attr:`MpcComReference.failures` counts both.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from mc_gym.contact import ContactPatch
from mc_gym.controllers.mpc import (
    LinearizedCentroidalMPC,
    LinearizedMPC,
    MpcConfig,
    NonlinearCentroidalMPC,
)
from mc_gym.controllers.mpc.mpc_solution import MpcSolution
from mc_gym.exceptions import InvalidConfigurationError, McGymError

__all__ = ["EXECUTION_CONFIG", "MPCS", "MpcComReference", "make_mpc"]

Mpc = LinearizedMPC | LinearizedCentroidalMPC | NonlinearCentroidalMPC
MPCS: dict[str, type[Mpc]] = {
    "linear": LinearizedMPC,
    "centroidal": LinearizedCentroidalMPC,
    "nonlinear": NonlinearCentroidalMPC,
}


# The planner keeps a single-support COM within about 2 cm of the sole's axis (its
# support polygons shrunk by 0.6): the linearized centroidal MPC's COM boxes must be
# narrower than that, or their acceleration cones are empty.
EXECUTION_CONFIG = MpcConfig(com_margin=0.01, grid=0.003)


def make_mpc(name: str, mass: float, config: MpcConfig | None = None) -> Mpc | None:
    """The MPC named ``"linear"``, ``"centroidal"`` or ``"nonlinear"``; None for ``"none"``.

    Args:
        name: the formulation.
        mass: robot mass [kg].
        config: its settings (default: :data:`EXECUTION_CONFIG`).
    """
    if name == "none":
        return None
    if name not in MPCS:
        raise InvalidConfigurationError(f"mpc must be one of none, {', '.join(MPCS)}, got {name!r}")
    return MPCS[name](mass, config or EXECUTION_CONFIG)


class MpcComReference:
    """A step's COM reference from an MPC, replanned every ``replan_period`` [s].

    Attributes:
        solves: MPC solves so far.
        failures: requests the MPC could not plan (the FSM's reference took over).
        solve_time: total MPC wall time [s].
    """

    def __init__(self, mpc: Mpc, replan_period: float = 0.1) -> None:
        if not replan_period > 0:
            raise InvalidConfigurationError(f"replan_period must be positive, got {replan_period}")
        self.mpc, self.replan_period = mpc, replan_period
        self.solves, self.failures, self.solve_time = 0, 0, 0.0
        self._solution: MpcSolution | None = None

    @property
    def active(self) -> bool:
        """Whether the current step follows the MPC."""
        return self._solution is not None

    def start(
        self,
        phases: Sequence[tuple[Sequence[ContactPatch], float]],
        target: np.ndarray,
        com: np.ndarray,
        com_vel: np.ndarray,
        angular_momentum: np.ndarray,
    ) -> bool:
        """Plan a new step from time 0 (the step's start) and the measured COM position,
        velocity and angular momentum :math:`L_G`; False when the MPC cannot."""
        self._ends = np.cumsum([duration for _, duration in phases])
        self._patches = [list(patches) for patches, _ in phases]
        self._target = np.asarray(target, dtype=float)
        self._solution = None
        return self._plan(0.0, com, com_vel, angular_momentum)

    def stop(self) -> None:
        """The step no longer follows the MPC."""
        self._solution = None

    def sample(
        self, t: float, com: np.ndarray, com_vel: np.ndarray, angular_momentum: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray] | None:
        """COM position, velocity and acceleration at time t [s] of the step (replanning
        from the measured state when due); None once inactive."""
        if self._solution is None:
            return None
        # The tail of a horizon is left as planned: a replanning needs two intervals.
        remaining = self._ends[-1] - t
        tail = max(self.replan_period, 2.0 * self.mpc.config.timestep)
        if t - self._tried_at >= self.replan_period and remaining > tail:
            self._plan(t, com, com_vel, angular_momentum)
        return self._solution.sample(t - self._solved_at)

    def _plan(
        self, t: float, com: np.ndarray, com_vel: np.ndarray, angular_momentum: np.ndarray
    ) -> bool:
        self._tried_at = t
        later = self._ends > t + 1e-9
        phases = [
            (patches, float(end - max(t, start)))
            for patches, end, start, keep in zip(
                self._patches, self._ends, np.concatenate([[0.0], self._ends[:-1]]), later,
                strict=True,
            )
            if keep
        ]  # fmt: skip
        self.solves += 1
        try:
            solution = self.mpc.solve(
                com, com_vel, phases, self._target, angular_momentum=angular_momentum
            )
        except McGymError:
            solution = None
        if solution is not None:
            self.solve_time += solution.solve_time
        if solution is None or not solution.success:
            self.failures += 1
            if t == 0.0:  # at a step's start; later, the last plan goes on
                self._solution = None
            return False
        self._solution, self._solved_at = solution, t
        return True
