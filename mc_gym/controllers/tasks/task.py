r"""The task interface of the weighted whole-body QP (eq. 26).

A task with error :math:`e(q) = x(q) - x^*(t)`, Jacobian :math:`J` and drift
:math:`\dot J \dot q` asks for the critically damped error dynamics

.. math::

    \ddot e + 2\sqrt{k}\,\dot e + k\,e = 0
    \iff J \ddot q = \ddot x^* - \dot J \dot q - 2\sqrt{k}\,(J \dot q - \dot x^*) - k\,e,

and costs :math:`w \|J \ddot q - b\|^2` with :math:`b` the right-hand side.
"""

from __future__ import annotations

import math
from abc import ABC, abstractmethod
from typing import NamedTuple

import numpy as np

from mc_gym.controllers.control_state import ControlState
from mc_gym.exceptions import McGymError

__all__ = ["Task", "TaskRows"]


class TaskRows(NamedTuple):
    r"""Rows :math:`J \ddot q + \text{drift}` of a task: ``jacobian`` (m, nv), ``drift`` (m,),
    ``error`` :math:`e` (m,), ``velocity`` :math:`J \dot q` (m,)."""

    jacobian: np.ndarray
    drift: np.ndarray
    error: np.ndarray
    velocity: np.ndarray


class Task(ABC):
    """A weighted task on the joint accelerations.

    Args:
        weight: :math:`w`.
        stiffness: :math:`k` [1/s²]; the damping is :math:`2\\sqrt{k}` (critical).
    """

    def __init__(self, weight: float, stiffness: float) -> None:
        if not (weight >= 0 and stiffness >= 0):
            raise McGymError(
                f"task weight and stiffness must be non-negative, got {weight}, {stiffness}"
            )
        self.weight, self.stiffness = float(weight), float(stiffness)
        self.target_velocity: np.ndarray | None = None
        self.target_acceleration: np.ndarray | None = None

    @abstractmethod
    def rows(self, state: ControlState) -> TaskRows:
        """The task's Jacobian, drift, error and velocity at the state."""

    def least_squares(self, state: ControlState) -> tuple[np.ndarray, np.ndarray]:
        r"""(J, b) with the cost :math:`\|J \ddot q - b\|^2` (unweighted)."""
        J, drift, error, velocity = self.rows(state)
        k, damping = self.stiffness, 2.0 * math.sqrt(self.stiffness)
        if self.target_velocity is not None:
            velocity = velocity - self.target_velocity
        b = -(drift + k * error + damping * velocity)
        if self.target_acceleration is not None:
            b += self.target_acceleration
        return J, b
