"""Joint posture task: the actuated joints towards a reference configuration."""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from mc_gym.controllers.control_state import ControlState
from mc_gym.controllers.tasks.task import Task, TaskRows

__all__ = ["PostureTask"]


class PostureTask(Task):
    r"""Joints at a reference: :math:`e = q_j - q_j^*`, :math:`J = [0\ I]`, no drift.

    Args:
        target: reference configuration (full q; its joint part is used).
        weight: task weight.
        stiffness: task stiffness [1/s²].
    """

    def __init__(self, target: ArrayLike, weight: float = 1.0, stiffness: float = 30.0) -> None:
        super().__init__(weight, stiffness)
        self.target = np.asarray(target, dtype=float).copy()
        self._jacobian: np.ndarray | None = None

    def rows(self, state: ControlState) -> TaskRows:
        nv = state.nv
        if self._jacobian is None or self._jacobian.shape[1] != nv:
            self._jacobian = np.eye(nv)[6:]
        error = state.q[7:] - self.target[7:]
        return TaskRows(self._jacobian, np.zeros(nv - 6), error, state.v[6:])
