"""What the inverse kinematics-and-statics solver returns."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

__all__ = ["StaticsResult"]


@dataclass(frozen=True, eq=False)
class StaticsResult:
    """Outcome of :func:`~mc_gym.planning.solve_ik_statics`.

    Attributes:
        success: every constraint holds within the configured tolerances.
        q: the last configuration (the solution on success).
        forces: world-frame vertex forces [N] per force-bearing robot surface, (N, 3).
        cost: objective value at ``q``.
        iterations: SQP iterations taken.
        solve_time: wall time [s].
        reason: on failure, which constraint could not be met; "" on success.
        violations: the largest violation of each constraint family at ``q``.
    """

    success: bool
    q: np.ndarray
    forces: dict[str, np.ndarray]
    cost: float
    iterations: int
    solve_time: float
    reason: str = ""
    violations: dict[str, float] = field(default_factory=dict)
