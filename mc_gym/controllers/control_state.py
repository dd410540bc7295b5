"""The robot's kinematic and dynamic quantities at one control tick, computed once."""

from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
import pinocchio as pin

from mc_gym.contact.spatial import skew_matrices
from mc_gym.robots import Robot

__all__ = ["ControlState", "Objective"]


class Objective(NamedTuple):
    r"""A quadratic cost :math:`\tfrac12 x^\top H x + c^\top x` over the QP variables."""

    H: np.ndarray
    c: np.ndarray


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
        model = robot.model
        pin.computeAllTerms(model, data, q, v)  # M, nle, J, com, Jcom
        pin.computeCentroidalMapTimeVariation(model, data, q, v)  # Ag, dAg
        momentum_drift = data.dAg @ v
        pin.forwardKinematics(model, data, q, v, np.zeros(model.nv))  # drift accelerations
        pin.centerOfMass(model, data, q, v, np.zeros(model.nv))
        return cls(robot, q, v, data, data.acom[0].copy(), momentum_drift)

    @property
    def nv(self) -> int:
        return self.robot.model.nv

    def joint_jacobian(self, joint: int) -> np.ndarray:
        """World-aligned 6D Jacobian of a joint frame (origin at the joint)."""
        frame = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
        return pin.getJointJacobian(self.robot.model, self.data, joint, frame)

    def point_jacobians(self, joint: int, points: np.ndarray) -> np.ndarray:
        r"""Translation Jacobians (K, 3, nv) of points (K, 3) fixed on a joint's body,
        world frame: :math:`J_v - [p - o]_\times J_\omega`."""
        J = self.joint_jacobian(joint)
        r = points - self.data.oMi[joint].translation
        return J[None, :3] - np.einsum("kij,jn->kin", skew_matrices(r), J[3:])
