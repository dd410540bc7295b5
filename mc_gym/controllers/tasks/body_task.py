"""6D pose task of a robot surface frame (a foot, a hand going to make contact)."""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from mc_gym.controllers.control_state import ControlState
from mc_gym.controllers.tasks.task import Task, TaskRows
from mc_gym.robots import Robot

__all__ = ["BodyTask"]


class BodyTask(Task):
    r"""A robot surface frame at a target pose :math:`T^*`, in the frame's local axes:

    .. math::

        e = \log_6(T^{*-1} T(q)), \qquad J = J_{\log_6} \, {}^{s}X_{j} J_j^{\text{local}}, \qquad
        \text{drift} \approx J_{\log_6} \, {}^{s}X_{j}\, a_j|_{\ddot q = 0},

    with :math:`{}^{s}X_{j}` the twist transform from the link's joint frame to the
    surface frame; the drift omits :math:`\dot J_{\log_6}`, second order in the
    error, zero at the target.

    Args:
        robot: the robot.
        surface: robot surface name.
        target: :math:`T^*`.
        weight: task weight.
        stiffness: task stiffness [1/s²].
    """

    def __init__(
        self,
        robot: Robot,
        surface: str,
        target: pin.SE3,
        weight: float = 300.0,
        stiffness: float = 200.0,
    ) -> None:
        super().__init__(weight, stiffness)
        rs = robot.surfaces[surface]
        frame = robot.model.frames[robot.model.getFrameId(rs.frame)]
        self.surface, self.joint = surface, frame.parentJoint
        self.in_joint = frame.placement * rs.placement
        self.to_surface = self.in_joint.inverse().action
        self.target = target

    def set_reference(
        self,
        target: pin.SE3,
        velocity: np.ndarray | None = None,
        acceleration: np.ndarray | None = None,
    ) -> None:
        """Target pose with optional world-frame feed-forward twist and acceleration
        (linear, angular), expressed in the target frame's axes."""
        self.target = target
        rotation = target.rotation  # rows v R: R^T v for the linear and angular halves
        self.target_velocity = (
            None if velocity is None else (np.reshape(velocity, (2, 3)) @ rotation).ravel()
        )
        self.target_acceleration = (
            None if acceleration is None else (np.reshape(acceleration, (2, 3)) @ rotation).ravel()
        )

    def pose(self, state: ControlState) -> pin.SE3:
        """World pose of the surface frame."""
        return state.data.oMi[self.joint] * self.in_joint

    def rows(self, state: ControlState) -> TaskRows:
        data = state.data
        J_local = pin.getJointJacobian(
            state.robot.model, data, self.joint, pin.ReferenceFrame.LOCAL
        )
        offset = self.target.inverse() * self.pose(state)
        J_log = pin.Jlog6(offset)
        to_log = J_log @ self.to_surface
        error = pin.log6(offset).vector
        drift = to_log @ data.a[self.joint].vector
        return TaskRows(to_log @ J_local, drift, error, to_log @ data.v[self.joint].vector)

    def distance(self, state: ControlState, target: pin.SE3 | None = None) -> tuple[float, float]:
        """Position [m] and orientation [rad] errors to ``target`` (default: the task's
        current target, which moves along a swing)."""
        goal = self.target if target is None else target
        error = pin.log6(goal.inverse() * self.pose(state)).vector
        return float(np.linalg.norm(error[:3])), float(np.linalg.norm(error[3:]))
