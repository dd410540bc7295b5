r"""A contact held by the whole-body controller: a robot polygon fixed on an environment surface.

Forces act at the robot polygon's vertices (Prop. 2), shrunk about their mean by a
support scale. In the environment surface's
frame :math:`R_e = (t, b, n)` they are :math:`z_i`, world forces :math:`f_i = R_e z_i`.
Friction (unilateral contacts) has two equivalent forms:

* H-form (eq. 31): :math:`F z_i \leq 0`, the faces of the linearized pyramid;
* V-form (eq. 30): :math:`z_i = K \lambda_i`, :math:`\lambda_i \geq 0`, its edges;

a bilateral grasp drops the cone (§4.2.3). The contact is fixed (eq. 28) through the
6D acceleration of the robot surface frame, :math:`J_s \ddot q + \dot J_s \dot q = -k_v J_s \dot q`
(a damping :math:`k_v` on any residual slip velocity).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import pinocchio as pin

from mc_gym.contact import friction_cone_face, friction_cone_span
from mc_gym.controllers.control_state import ControlState
from mc_gym.robots import Robot
from mc_gym.scenes import EnvSurface

__all__ = ["ControlContact"]


@dataclass(eq=False)
class ControlContact:
    """One contact of the controller.

    Attributes:
        robot_surface: robot surface name.
        surface: the environment surface it lies on.
        bilateral: a gripper holding a graspable surface (no friction cone).
        max_normal_force: upper bound on the summed normal force [N] (lowered to
            unload a contact before removing it).
    """

    robot_surface: str
    surface: EnvSurface
    bilateral: bool = False
    max_normal_force: float = float("inf")
    joint: int = field(init=False)
    force_map: np.ndarray = field(init=False)  # T (3N, nz): world vertex forces from z
    friction: np.ndarray = field(init=False)  # F with F z <= 0 (H-form, unilateral)
    normal_row: np.ndarray = field(init=False)  # s with s z the summed normal force [N]
    in_joint: pin.SE3 = field(init=False)
    vertices: np.ndarray = field(init=False)  # (N, 3) in the joint frame

    def bind(
        self, robot: Robot, form: str, edges: int, support_scale: float = 1.0
    ) -> ControlContact:
        """Attach to the robot and fix the friction form: caches the force maps. Forces
        act at the vertices shrunk by ``support_scale`` about their mean, which keeps the
        centre of pressure off the edges the foot would roll about."""
        rs = robot.surfaces[self.robot_surface]
        frame = robot.model.frames[robot.model.getFrameId(rs.frame)]
        self.joint = frame.parentJoint
        self.in_joint = frame.placement * rs.placement
        vertices = rs.vertices @ frame.placement.rotation.T + frame.placement.translation
        mean = vertices.mean(axis=0)
        self.vertices = support_scale * vertices + (1.0 - support_scale) * mean
        self.to_surface = self.in_joint.inverse().action
        self.form, self.edges = form, edges
        self.force_map = self._force_map()
        self.friction = self._friction()
        normal = self.surface.rotation[:, 2] @ self.force_map.reshape(self.vertex_count, 3, -1)
        self.normal_row = normal.sum(axis=0)
        return self

    @property
    def vertex_count(self) -> int:
        return len(self.vertices)

    def world_vertices(self, state: ControlState) -> np.ndarray:
        oMi = state.data.oMi[self.joint]
        return self.vertices @ oMi.rotation.T + oMi.translation

    def vertex_jacobians(self, state: ControlState) -> np.ndarray:
        """Stacked translation Jacobians (3N, nv) of the vertices, world frame."""
        return state.point_jacobians(self.joint, self.world_vertices(state)).reshape(-1, state.nv)

    def acceleration_rows(
        self, state: ControlState, damping: float
    ) -> tuple[np.ndarray, np.ndarray]:
        """(A, b) of the fixed-contact condition :math:`A \\ddot q = b` (6 rows, eq. 28)."""
        J_local = pin.getJointJacobian(
            state.robot.model, state.data, self.joint, pin.ReferenceFrame.LOCAL
        )
        J = self.to_surface @ J_local
        drift = self.to_surface @ state.data.a[self.joint].vector
        return J, -drift - damping * (J @ state.v)

    def _force_map(self) -> np.ndarray:
        """T (3N, nz): world vertex forces from this contact's variables z."""
        R = self.surface.rotation
        if self.form == "V" and not self.bilateral:
            K = friction_cone_span([0.0, 0.0, 1.0], self.surface.mu, self.edges, inner=True)
            block = R @ K
        else:
            block = R
        return np.kron(np.eye(self.vertex_count), block)

    def _friction(self) -> np.ndarray:
        """Rows F with :math:`F z \\leq 0` (H-form, unilateral); empty otherwise."""
        if self.form == "V" or self.bilateral:
            return np.zeros((0, self.variable_count))
        F = friction_cone_face([0.0, 0.0, 1.0], self.surface.mu, self.edges, inner=True)
        return np.kron(np.eye(self.vertex_count), F)

    @property
    def variable_count(self) -> int:
        """Size of z: 3 per vertex, or one λ per pyramid edge (V-form, unilateral)."""
        per_vertex = self.edges if self.form == "V" and not self.bilateral else 3
        return per_vertex * self.vertex_count
