r"""The feet never cross: an inequality row of the IK-and-statics problem.

With :math:`c_l, c_r` the centres of the left and right soles and :math:`y_l, y_r` the
lateral (y) axes of their links (REP 103: x forward, y to the left), a request with a
foot among its contacts keeps, for a separation :math:`w`
(:attr:`IKStaticsConfig.foot_separation`),

.. math::

    g(q) = w - (c_l - c_r)^\top \bar y \leq 0, \qquad
    \bar y = \frac{s}{\|s\|}, \quad s = y_l + y_r,

the left sole on the left of the right one across the feet's mean heading (a sole's
own axis would forbid a turn: a left foot set ahead and turned 45° left has the right
sole behind its own lateral axis). With the joint Jacobians :math:`J_k = [J_{v,k};
J_{\omega,k}]` (world-aligned, at the joint origin :math:`o_k`), a point :math:`c` of
link k moves by :math:`J_{v,k} - [c - o_k]_\times J_{\omega,k}` and its axis by
:math:`\dot y_k = \omega_k \times y_k`, so with :math:`d = c_l - c_r` and
:math:`u = (I - \bar y \bar y^\top) d / \|s\|`

.. math::

    \frac{\partial g}{\partial q} = -\bar y^\top (J_{c_l} - J_{c_r})
        - (y_l \times u)^\top J_{\omega,l} - (y_r \times u)^\top J_{\omega,r}.

A swing from a crossed stance runs its sole into the stance leg, where the collision
dampers stop it short of its target (no touchdown), and the solver slid free soles across
the other foot (a sole 40 cm off its target, on the far side of the stance foot). A foot
in the air counts too: a transition on one foot that left the other hanging behind the
stance leg had the controller carry it there, and the next swing met the leg.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from mc_gym.contact.spatial import skew_matrices
from mc_gym.robots import Robot

__all__ = ["FEET", "FootSeparation"]

FEET = ("left_foot", "right_foot")


class FootSeparation:
    """The row :math:`g` for a robot's two feet.

    Args:
        robot: the robot (surfaces ``left_foot`` and ``right_foot``).
        separation: :math:`w` [m].
    """

    def __init__(self, robot: Robot, separation: float) -> None:
        self.model, self.separation = robot.model, float(separation)
        self.joints, self.centres, self.axes = [], [], []
        for name in FEET:
            frame = robot.model.frames[robot.model.getFrameId(robot.surfaces[name].frame)]
            self.joints.append(frame.parentJoint)
            self.centres.append(frame.placement.act(robot.surfaces[name].vertices.mean(axis=0)))
            self.axes.append(frame.placement.rotation[:, 1].copy())

    def rows(self, data: pin.Data, with_jacobian: bool) -> tuple[np.ndarray, np.ndarray | None]:
        """:math:`g` (1,) at the kinematics in ``data``, and its Jacobian (1, nv) from
        the joint Jacobians there (None without ``with_jacobian``)."""
        placements = [data.oMi[j] for j in self.joints]
        centres = [m.act(c) for m, c in zip(placements, self.centres, strict=True)]
        axes = np.array([m.rotation @ a for m, a in zip(placements, self.axes, strict=True)])
        offset = centres[0] - centres[1]
        total = axes.sum(axis=0)
        norm = max(float(np.linalg.norm(total)), 1e-9)  # 0: soles facing opposite ways
        mean = total / norm
        g = np.array([self.separation - float(mean @ offset)])
        if not with_jacobian:
            return g, None
        world = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
        J = np.array([pin.getJointJacobian(self.model, data, j, world) for j in self.joints])
        arms = skew_matrices(
            np.array([c - m.translation for c, m in zip(centres, placements, strict=True)])
        )
        moving = J[:, :3] - arms @ J[:, 3:]  # (2, 3, nv): the sole centres' rows
        u = (offset - mean * float(mean @ offset)) / norm
        turning = np.einsum("ki,kin->n", np.cross(axes, u), J[:, 3:])
        return g, (-mean @ (moving[0] - moving[1]) - turning)[None, :]
