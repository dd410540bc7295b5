"""Centroidal angular momentum damping task."""

from __future__ import annotations

import numpy as np

from mc_gym.controllers.control_state import ControlState
from mc_gym.controllers.tasks.task import Task, TaskRows

__all__ = ["AngularMomentumTask"]


class AngularMomentumTask(Task):
    r"""Angular momentum about the COM towards zero: the rate task

    .. math::

        A_{g,\omega} \ddot q + \dot A_{g,\omega} \dot q = -k_d\, L_G,

    with :math:`A_{g,\omega}` the angular rows of the centroidal momentum matrix. It
    is a first-order task: the error is :math:`L_G` itself and ``stiffness`` plays
    the damping :math:`k_d` [1/s] (:meth:`least_squares` is specialised).

    Args:
        weight: task weight.
        damping: :math:`k_d` [1/s].
    """

    def __init__(self, weight: float = 1.0, damping: float = 10.0) -> None:
        super().__init__(weight, damping)

    def rows(self, state: ControlState) -> TaskRows:
        A = state.data.Ag[3:]
        momentum = A @ state.v
        return TaskRows(A, state.momentum_drift[3:], np.zeros(3), momentum)

    def least_squares(self, state: ControlState) -> tuple[np.ndarray, np.ndarray]:
        A, drift, _, momentum = self.rows(state)
        return A, -drift - self.stiffness * momentum
