"""The robot's kinematic and dynamic quantities at one control tick, computed once."""

from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
import pinocchio as pin

from mc_gym.robots import Robot

__all__ = ["Constraint", "ControlState", "Objective"]


class Objective(NamedTuple):
    r"""A quadratic cost :math:`\tfrac12 x^\top H x + c^\top x` over the QP variables."""

    H: np.ndarray
    c: np.ndarray


class Constraint(NamedTuple):
    r"""Linear inequalities :math:`G x \leq h` (or equalities :math:`G x = h`)."""

    G: np.ndarray
    h: np.ndarray


@dataclass(frozen=True, eq=False)
class ControlState:
    """Pinocchio quantities at (q, v), with the drift terms for :math:`\\ddot q = 0`.

    Attributes:
        robot: the robot.
        q: configuration.
        v: velocity (free-flyer twist in the base frame).
        data: pinocchio data: mass matrix ``M``, nonlinear effects ``nle``, joint
            Jacobians, COM and its Jacobian ``Jcom``, centroidal map ``Ag``; joint
            velocities ``v`` and accelerations ``a`` at zero joint acceleration (the
            drift terms :math:`\\dot J \\dot q`).
        com_drift: COM acceleration at zero joint acceleration [m/s²].
        momentum_drift: :math:`\\dot A_g \\dot q`, centroidal momentum rate at zero
            joint acceleration.
    """

    robot: Robot
    q: np.ndarray
    v: np.ndarray
    data: pin.Data
    com_drift: np.ndarray
    momentum_drift: np.ndarray

    @classmethod
    def compute(cls, robot: Robot, data: pin.Data, q: np.ndarray, v: np.ndarray) -> ControlState:
        r"""One pass of each: all terms, then the centroidal momentum rate at
        :math:`\ddot q = 0`, :math:`\dot h_G = \dot A_g \dot q` (its kinematics leave
        the drift accelerations in ``data.a``; :math:`\ddot c = \dot h_{G,lin} / m`)."""
        model = robot.model
        pin.computeAllTerms(model, data, q, v)  # M, nle, J, com, Jcom, Ag
        pin.computeCentroidalMomentumTimeVariation(model, data, q, v, np.zeros(model.nv))
        momentum_drift = data.dhg.vector.copy()
        return cls(robot, q, v, data, momentum_drift[:3] / data.mass[0], momentum_drift)

    @property
    def nv(self) -> int:
        return self.robot.model.nv
