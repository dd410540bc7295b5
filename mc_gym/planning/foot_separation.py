r"""The feet never cross: an inequality row of the IK-and-statics problem.

With :math:`c_l, c_r` the centres of the left and right soles and :math:`y_b` the
lateral (y) axis of the base (the pelvis; REP 103: x forward, y to the left), a request
with both feet among its contacts keeps, for a separation :math:`w`
(:attr:`IKStaticsConfig.foot_separation`),

.. math::

    g(q) = w - (c_l - c_r)^\top y_b \leq 0,

the left sole on the left of the right one as the pelvis sees it. With the joint Jacobians :math:`J_k = [J_{v,k}; J_{\omega,k}]`
(world-aligned, at the joint origin :math:`o_k`), a point :math:`c` of link k moves by
:math:`J_{v,k} - [c - o_k]_\times J_{\omega,k}` and the base's axis by
:math:`\dot y_b = \omega_b \times y_b`, so with :math:`d = c_l - c_r`

.. math::

    \frac{\partial g}{\partial q} = -y_b^\top (J_{c_l} - J_{c_r}) - (y_b \times d)^\top J_{\omega,b}.

The compiled core (``src/ik_core/statics_problem.cpp``) evaluates it, the last of the
inequality rows. Why: a swing from a crossed stance runs its sole into the stance leg,
where the collision dampers stop it short of its target (no touchdown); the solver had
slid free soles across the other foot (one 40 cm off its target, on the far side of the
stance foot), and with the soles in line (w = 0) a swing along a row of stones passed
the stance ankle and stopped against it. Measured against the alternatives in the
README (the soles' own axes, their mean heading, a foot in the air held to its side
too, a check of each swing's path after the solve, w = 0.15).
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np

from mc_gym._ik_core import StaticsProblem
from mc_gym.robots import Robot

__all__ = ["FEET", "use_foot_separation"]

FEET = ("left_foot", "right_foot")
_BASE = 1  # pinocchio's joint 1: the floating base


@lru_cache(maxsize=16)
def _soles(robot: Robot) -> tuple[tuple[int, np.ndarray], ...]:
    """Each sole's joint and centre in that joint's frame (left, right), once per robot."""
    soles = []
    for name in FEET:
        surface = robot.surfaces[name]
        frame = robot.model.frames[robot.model.getFrameId(surface.frame)]
        soles.append((frame.parentJoint, frame.placement.act(surface.vertices.mean(axis=0))))
    return tuple(soles)


def use_foot_separation(core: StaticsProblem, robot: Robot, separation: float) -> None:
    """Add the row to a compiled problem: each sole's joint and centre (in that joint's
    frame), the base joint and :math:`w`."""
    (left, left_centre), (right, right_centre) = _soles(robot)
    core.use_foot_separation(left, left_centre, right, right_centre, _BASE, separation)
