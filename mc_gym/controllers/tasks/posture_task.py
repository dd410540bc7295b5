"""Configuration task: the whole configuration, free flyer included, towards a reference."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike

from mc_gym.controllers.control_state import ControlState
from mc_gym.controllers.tasks.task import Task, TaskRows

__all__ = ["PostureTask"]


class PostureTask(Task):
    r"""The configuration at a reference q* (§4.1: "a configuration task to track q_i"):

    .. math::

        e = q^* \ominus q \ (\text{pinocchio's difference, in the tangent space}), \qquad
        J = \frac{\partial e}{\partial q}, \qquad \dot J \dot q \approx 0,

    the drift neglected: it is second order in the error and vanishes with it. The
    free-flyer rows keep the base's orientation, which the joint rows alone leave to
    the other tasks.

    Args:
        target: reference configuration q*.
        weight: task weight.
        stiffness: task stiffness [1/s²].
    """

    def __init__(self, target: ArrayLike, weight: float = 10.0, stiffness: float = 30.0) -> None:
        super().__init__(weight, stiffness)
        self.target = np.asarray(target, dtype=float).copy()

    def rows(self, state: ControlState) -> TaskRows:
        model = state.robot.model
        error = pin.difference(model, self.target, state.q)
        J = pin.dDifference(model, self.target, state.q, pin.ArgumentPosition.ARG1)
        return TaskRows(J, np.zeros(state.nv), error, J @ state.v)
