r"""The α term's guide when the caller gives none: free arms at rest (eq. 24-25, §3.2).

Without a guide path, :math:`\alpha \| q \ominus q_{\text{guide}} \|_W^2` pulls each
transition towards its start :math:`q_{\text{init}}`, which holds a limb wherever the
last transitions left it: on the tilted spiral the arms, free of any contact, drift
transition after transition (a shoulder from 0° to −87° over 18 steps). With
``IKStaticsConfig.free_limbs_at_rest`` the guide is :math:`q_{\text{init}}` with every
joint that carries no contact of the request and lies on neither leg at the robot's
standing posture: the waist and the arms come back to rest while no hand holds
anything; the legs, whose swing the next move sets, and every chain that holds a
contact keep :math:`q_{\text{init}}`.
"""

from __future__ import annotations

from collections.abc import Iterable
from functools import lru_cache

import numpy as np

from mc_gym.planning.foot_separation import FEET
from mc_gym.robots import Robot
from mc_gym.stance import Contact

__all__ = ["rest_guide"]


@lru_cache(maxsize=16)
def _leg_joints(robot: Robot) -> frozenset[int]:
    joints = robot.surface_joints
    return frozenset(j for foot in FEET for j in robot.model.supports[joints[foot]])


def rest_guide(robot: Robot, contacts: Iterable[Contact], q: np.ndarray) -> np.ndarray:
    """``q`` with the joints that carry none of ``contacts`` (the chain from the base to
    each contact's link) and lie on no leg at the standing posture (``robot.q_home``)."""
    model, joints = robot.model, robot.surface_joints
    carrying = {j for c in contacts for j in model.supports[joints[c.robot_surface]]}
    guide, home, legs = q.copy(), robot.q_home, _leg_joints(robot)
    for joint in range(2, model.njoints):  # 0: the universe, 1: the free flyer
        if joint not in carrying and joint not in legs:
            first, count = model.idx_qs[joint], model.nqs[joint]
            guide[first : first + count] = home[first : first + count]
    return guide
