r"""Contact constraints of the IK-and-statics problem (§3.2, Fig. 9); the compiled core
(``src/ik_core/statics_problem.cpp``) evaluates them and their Jacobians.

For a robot surface with world pose :math:`T_r(q)` (frame at the polygon's centroid,
:math:`z_r` its outward normal) on an environment surface with frame
:math:`(c_e; t_e, b_e, n_e)`:

* a placed contact (``fixed`` c, ``zero_force`` ĉ) at target pose :math:`T^*` has the
  6D residual :math:`e = \log_6(T^{*-1} T_r(q))`, with Jacobian
  :math:`J_{\log_6}(T^{*-1} T_r) \, J_r(q)` (:math:`J_r` the surface frame's local Jacobian);
* a rolling pad (``RobotSurface.rolling``: a knee's, a forearm's) keeps only its centre
  :math:`p_r` there, :math:`R^{*\top} (p_r - p^*) = 0` placed, :math:`n_e^\top (p_r - c_e)
  = 0` and :math:`p_r` inside the polygon free, and may pivot about it up to the tilt
  :math:`\theta`: :math:`n_e^\top z_r + \cos\theta \leq 0`; its forces act at its centre
  (a point contact, as the whole-body controller holds it: it may turn about its
  normal too — held to its yaw, the crawl's search stalled 2.2 m from its goal on every
  seed tried, where it reached 0.24–0.3 m on four of six);
* a ``free`` contact c̄ keeps the surfaces coplanar and facing,
  :math:`n_e^\top (p_r - c_e) = 0`, :math:`t_e^\top z_r = b_e^\top z_r = 0`, with the
  robot polygon inside the environment polygon, :math:`A_e E^\top (v_i - c_e) \leq b_e`
  (only its centre for a bilateral grasp, whose polygons need not nest), and facing
  it, :math:`n_e^\top z_r \leq 0`, which rules out the back-to-back solution.

Forces act at the robot polygon's vertices (shrunk towards their mean by the support
scale, a margin for the controller; reported at the true vertices), expressed in the contact frame
:math:`C = T_r \operatorname{diag}(1, -1, -1)`, whose z axis is the environment
normal once the contact is made: the friction pyramid is then fixed in C.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property, lru_cache
from typing import NamedTuple

import numpy as np
import pinocchio as pin

from mc_gym.contact.spatial import skew_matrices
from mc_gym.robots import Robot
from mc_gym.scenes import EnvSurface
from mc_gym.stance import Contact, ContactKind

__all__ = ["FLIP", "ContactTerm", "RobotSide", "bears_force", "robot_side"]

FLIP = np.diag([1.0, -1.0, -1.0])  # robot surface frame -> contact frame


def bears_force(contact: Contact, statics: bool) -> bool:
    """Whether the contact carries force: a fixed one, in a problem with statics (c̄,
    free, and ĉ, zero_force, are placed without force; §3.2, Fig. 9)."""
    return statics and contact.kind is ContactKind.FIXED


@dataclass
class ContactTerm:
    """One contact of the problem: fixed geometry, force slice, Jacobian helpers."""

    contact: Contact
    surface: EnvSurface
    joint_id: int
    surface_in_joint: pin.SE3  # robot surface frame in its parent joint frame
    vertices: np.ndarray  # (N, 3) robot polygon in the surface frame (z = 0)
    bilateral: bool
    target: pin.SE3 | None  # placed contacts: the surface frame's world pose
    joint_to_surface: np.ndarray  # (6, 6) twist transform, joint frame to surface frame
    wrench_map: np.ndarray  # (6, 3N) vertex forces to their joint wrench (robot_side)
    force_start: int = 0  # first index of this contact's forces in the force vector
    statics: bool = True  # False: pure kinematics, no contact forces at all
    support_scale: float = 1.0  # force points: the polygon shrunk about its vertex mean
    rolling: bool = False  # a pad that pivots about its centre (RobotSurface.rolling)

    @classmethod
    def build(
        cls,
        robot: Robot,
        surface: EnvSurface,
        contact: Contact,
        statics: bool = True,
        support_scale: float = 1.0,
    ) -> ContactTerm:
        bilateral = robot.surfaces[contact.robot_surface].bilateral and surface.graspable
        rolling = robot.surfaces[contact.robot_surface].rolling and not bilateral
        if rolling:
            support_scale = 0.0  # every force point at the centre: a point contact
        side = robot_side(robot, contact.robot_surface, support_scale)
        target = None
        if contact.kind is not ContactKind.FREE:
            assert contact.pose is not None
            position, rotation = surface.to_world(contact.pose)
            target = pin.SE3(rotation, position)
        return cls(
            contact,
            surface,
            side.joint_id,
            side.surface_in_joint,
            side.vertices,
            bilateral,
            target,
            side.joint_to_surface,
            side.wrench_map,
            statics=statics,
            support_scale=support_scale,
            rolling=rolling,
        )

    @cached_property
    def target_inverse(self) -> pin.SE3:
        assert self.target is not None
        return self.target.inverse()

    @property
    def bears_force(self) -> bool:
        return bears_force(self.contact, self.statics)

    @property
    def force_size(self) -> int:
        return 3 * len(self.vertices) if self.bears_force else 0

    def pose(self, data: pin.Data) -> pin.SE3:
        """World pose of the robot surface frame."""
        return data.oMi[self.joint_id] * self.surface_in_joint

    @cached_property
    def placed_area_violation(self) -> float:
        """For a placed unilateral contact: how far [m] its polygon at the target pose
        leaves the environment polygon (0 when inside). A constant of the request."""
        if self.target is None or self.bilateral:
            return 0.0
        e = self.surface
        world = self.vertices @ self.target.rotation.T + self.target.translation
        outward, offsets = e.halfplanes
        local = (world - e.center) @ e.rotation[:, :2]
        return float(np.maximum(local @ outward.T - offsets, 0.0).max(initial=0.0))

    # --- forces -------------------------------------------------------------------------

    def world_forces(self, data: pin.Data, forces: np.ndarray) -> np.ndarray:
        r"""Vertex forces (N, 3) in the world frame from the contact-frame forces at the
        force points. A force at :math:`v'_i` is the same wrench as the forces
        :math:`\lambda f_i` at :math:`v_i` and :math:`(1 - \lambda) f_i / N` at every vertex
        (convex weights, same direction: the friction cones hold too)."""
        rotation = self.pose(data).rotation @ FLIP
        local = forces.reshape(-1, 3)
        spread = (1.0 - self.support_scale) * local.mean(axis=0)
        return (self.support_scale * local + spread) @ rotation.T


class RobotSide(NamedTuple):
    """What a contact term takes from its robot surface alone (:func:`robot_side`)."""

    joint_id: int
    surface_in_joint: pin.SE3
    vertices: np.ndarray
    joint_to_surface: np.ndarray
    wrench_map: np.ndarray


@lru_cache(maxsize=256)
def robot_side(robot: Robot, name: str, support_scale: float) -> RobotSide:
    r"""A robot surface's parent joint, its frame in that joint's frame, its polygon in
    its own frame (z = 0), the twist transform from the joint frame to the surface
    frame, and the wrench map: (6, 3N), the vertex forces (contact frame) to their
    wrench on the joint, in the joint frame, about its origin,
    :math:`\sum_i [R_c;\ [p_i]_\times R_c] f_i`, with :math:`R_c` the contact frame's
    rotation in the joint frame and :math:`p_i` the force points there:
    :math:`v'_i = \lambda v_i + (1 - \lambda)\bar v` (:math:`\lambda` the support scale,
    :math:`\bar v` the vertex mean), so that the centre of pressure keeps away from the
    polygon's edges. Read-only arrays, shared by every term of that surface."""
    rs = robot.surfaces[name]
    frame = robot.model.frames[robot.model.getFrameId(rs.frame)]
    placement = frame.placement * rs.placement
    vertices = np.column_stack([rs.local_polygon(), np.zeros(len(rs.vertices))])
    mean = vertices.mean(axis=0)
    points = support_scale * vertices + (1.0 - support_scale) * mean
    in_joint = points @ placement.rotation.T + placement.translation
    R = placement.rotation @ FLIP
    blocks = [np.vstack([R, skew @ R]) for skew in skew_matrices(in_joint)]
    wrench_map = np.hstack(blocks) if blocks else np.zeros((6, 0))
    twist = placement.inverse().action
    for array in (vertices, twist, wrench_map):
        array.setflags(write=False)
    return RobotSide(frame.parentJoint, placement, vertices, twist, wrench_map)
