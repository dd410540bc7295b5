r"""A contact held by the whole-body controller: a robot polygon fixed on an environment surface.

Forces act at the robot polygon's vertices (Prop. 2), shrunk about their mean by a
support scale. In the environment surface's
frame :math:`R_e = (t, b, n)` they are :math:`z_i`, world forces :math:`f_i = R_e z_i`.
Friction (unilateral contacts) has two equivalent forms:

* H-form (eq. 31): :math:`F z_i \leq 0`, the faces of the linearized pyramid;
* V-form (eq. 30): :math:`z_i = K \lambda_i`, :math:`\lambda_i \geq 0`, its edges;

a bilateral grasp drops the cone (§4.2.3). The contact is fixed (eq. 28) through the
6D acceleration of the robot surface frame, :math:`J_s \ddot q + \dot J_s \dot q = -k_v J_s \dot q`
(a damping :math:`k_v` on any residual slip velocity), and a unilateral one is pressed
into its surface: along the surface normal :math:`n`, with :math:`h` the surface frame's
height over the surface plane, the acceleration also has
:math:`-k_p (h + \delta)\, n`, :math:`k_p = k_v^2 / 4` (critical), :math:`\delta` the
press depth. Eq. 28 alone holds a landed body where it is; a soft contact (MuJoCo's)
carries load only a little inside the surface, and a sole held a tenth of a millimetre
above it never took the forces the QP gave it (stairs: a final foot on the top landing
with no force in MuJoCo, the other foot carrying the weight). The same Jacobian, in the surface
frame :math:`(R_s, o_s)`, gives the generalized forces of the vertex forces: with
:math:`p_i` the vertices in that frame,

.. math::

    \sum_i J_{p_i}^\top f_i = J_s^\top \sum_i \begin{bmatrix} I \\ [p_i]_\times \end{bmatrix}
    R_s^\top f_i, \qquad J_{p_i} = R_s \begin{bmatrix} I & -[p_i]_\times \end{bmatrix} J_s,

a (6, 3) lever per vertex instead of a (3, nv) Jacobian.

A *rolling* contact (a knee's or a forearm's pad, ``RobotSurface.rolling``) is a point
contact, as the IK-and-statics solver plans it: one force at the polygon's centre, in
the friction cone, and only the translation rows of eq. 28 (pressed as above), so that
the pad may pivot about its centre while the centre stays put. (In the surface frame the
linear rows are those of the spatial acceleration, :math:`R_s^\top \ddot o_s - \omega
\times v`, :math:`v` the centre's velocity there, which vanishes while it does not slip.)
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import NamedTuple

import numpy as np
import pinocchio as pin

from mc_gym.contact import friction_cone_face, friction_cone_span
from mc_gym.contact.spatial import skew_matrices
from mc_gym.controllers.control_state import ControlState
from mc_gym.robots import Robot
from mc_gym.scenes import EnvSurface

__all__ = ["ContactRows", "ControlContact"]


class ContactRows(NamedTuple):
    r"""A held contact at one tick: the fixed-contact rows :math:`A \ddot q = b` (6, or 3 for
    a rolling contact; eq. 28)
    and the generalized forces :math:`J_f^\top T` (nv, nz) of its variables z."""

    A: np.ndarray
    b: np.ndarray
    generalized_forces: np.ndarray


@dataclass(eq=False)
class ControlContact:
    """One contact of the controller.

    Attributes:
        robot_surface: robot surface name.
        surface: the environment surface it lies on.
        bilateral: a gripper holding a graspable surface (no friction cone).
        rolling: a point contact at the polygon's centre, free to pivot about it (the
            module docstring); a bilateral grasp does not roll.
        max_normal_force: upper bound on the summed normal force [N] (lowered to
            unload a contact before removing it).
    """

    robot_surface: str
    surface: EnvSurface
    bilateral: bool = False
    rolling: bool = False
    max_normal_force: float = float("inf")
    joint: int = field(init=False)
    force_map: np.ndarray = field(init=False)  # T (3N, nz): world vertex forces from z
    friction: np.ndarray = field(init=False)  # F with F z <= 0 (H-form, unilateral)
    normal_row: np.ndarray = field(init=False)  # s with s z the summed normal force [N]
    in_joint: pin.SE3 = field(init=False)
    vertices: np.ndarray = field(init=False)  # (N, 3) in the joint frame
    support_scale: float = field(init=False)  # the vertices' shrink about their mean
    mu: float = field(init=False)  # the friction coefficient the QP holds it by
    levers: np.ndarray = field(
        init=False
    )  # (6, N, 3): [I; [p_i]x] by row, p_i in the surface frame
    vertex_map: np.ndarray = field(init=False)  # (3, k): world force of a vertex's variables

    def bind(
        self,
        robot: Robot,
        form: str,
        edges: int,
        support_scale: float = 1.0,
        friction_scale: float = 1.0,
    ) -> ControlContact:
        """Attach to the robot and fix the friction form: caches the force maps. Forces
        act at the vertices shrunk by ``support_scale`` about their mean, which keeps the
        centre of pressure off the edges the foot would roll about, in the pyramids of
        ``friction_scale`` times the surface's μ (a margin against slipping)."""
        rs = robot.surfaces[self.robot_surface]
        frame = robot.model.frames[robot.model.getFrameId(rs.frame)]
        self.joint = frame.parentJoint
        self.in_joint = frame.placement * rs.placement
        vertices = rs.vertices @ frame.placement.rotation.T + frame.placement.translation
        mean = vertices.mean(axis=0)
        if self.pivots:
            vertices = mean[None]
        self.vertices = support_scale * vertices + (1.0 - support_scale) * mean
        self.support_scale = support_scale
        self.to_surface = self.in_joint.inverse().action
        in_surface = (self.vertices - self.in_joint.translation) @ self.in_joint.rotation
        identity = np.broadcast_to(np.eye(3), (self.vertex_count, 3, 3))
        levers = np.concatenate([identity, skew_matrices(in_surface)], axis=1)
        self.levers = np.ascontiguousarray(levers.transpose(1, 0, 2))
        self._surface_rotation = self.in_joint.rotation.copy()  # in the joint frame
        self.form, self.edges = form, edges
        self.mu = friction_scale * self.surface.mu
        self.vertex_map = self._vertex_map()
        self.force_map = np.kron(np.eye(self.vertex_count), self.vertex_map)
        self.friction = self._friction()
        normal = self.surface.rotation[:, 2] @ self.force_map.reshape(self.vertex_count, 3, -1)
        self.normal_row = normal.sum(axis=0)
        return self

    @property
    def pivots(self) -> bool:
        """A point contact, free to turn about its centre (rolling, not a grasp)."""
        return self.rolling and not self.bilateral

    @property
    def vertex_count(self) -> int:
        return len(self.vertices)

    def rows(self, state: ControlState, damping: float, press: float = 0.0) -> ContactRows:
        """The fixed-contact rows (eq. 28), pressed ``press`` [m] into the surface when
        unilateral, and the generalized forces of z at the state."""
        data = state.data
        J_local = pin.getJointJacobian(
            state.robot.model, data, self.joint, pin.ReferenceFrame.LOCAL
        )
        J = self.to_surface @ J_local
        # drift and velocity of the surface frame: the joint's, moved (J v = X v_joint)
        motion = data.a[self.joint].vector + damping * data.v[self.joint].vector
        rotation = data.oMi[self.joint].rotation @ self._surface_rotation  # R_s
        wrench_map = (self.levers @ (rotation.T @ self.vertex_map)).reshape(6, -1)  # (6, N k)
        b = -(self.to_surface @ motion)
        if press > 0 and not self.bilateral:
            origin = data.oMi[self.joint].act(self.in_joint.translation)
            normal = self.surface.normal
            height = float((origin - self.surface.center) @ normal)
            b[:3] -= 0.25 * damping**2 * (height + press) * (rotation.T @ normal)
        held = slice(0, 3) if self.pivots else slice(0, 6)
        return ContactRows(J[held], b[held], J.T @ wrench_map)

    def _vertex_map(self) -> np.ndarray:
        """(3, k): world force of one vertex from its variables (one block of T)."""
        R = self.surface.rotation
        if self.form == "V" and not self.bilateral:
            K = friction_cone_span([0.0, 0.0, 1.0], self.mu, self.edges, inner=True)
            return R @ K
        return R

    def _friction(self) -> np.ndarray:
        """Rows F with :math:`F z \\leq 0` (H-form, unilateral); empty otherwise."""
        if self.form == "V" or self.bilateral:
            return np.zeros((0, self.variable_count))
        F = friction_cone_face([0.0, 0.0, 1.0], self.mu, self.edges, inner=True)
        return np.kron(np.eye(self.vertex_count), F)

    @property
    def variable_count(self) -> int:
        """Size of z: 3 per vertex, or one λ per pyramid edge (V-form, unilateral)."""
        per_vertex = self.edges if self.form == "V" and not self.bilateral else 3
        return per_vertex * self.vertex_count
