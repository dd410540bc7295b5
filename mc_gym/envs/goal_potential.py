"""The potential whose decrease is the ``progress`` reward (potential-based shaping)."""

from __future__ import annotations

import numpy as np

from mc_gym.planning.stance_search import goal_point
from mc_gym.robots import Robot
from mc_gym.scenes import Scene
from mc_gym.stance import Stance

__all__ = ["goal_potential"]


def goal_potential(
    robot: Robot, scene: Scene, stance: Stance, com: np.ndarray, positions: dict[str, np.ndarray]
) -> float:
    r"""How far [m] a stance is from the goal.

    .. math::

        \Phi = \lVert c_{xy} - g \rVert
            + \sum_{r \in \mathcal{G} \setminus \sigma_{\mathcal{G}}} d(p_r, \mathcal{S}_\mathcal{G})
            + \max(0, z_{\min} - c_z)
            + \tfrac12 \lvert \sigma \setminus \mathcal{G} \rvert_{\text{exclusive}}

    with c the COM, g the goal point, :math:`\mathcal{G}` the goal's robot surfaces,
    :math:`d(p_r, \mathcal{S}_\mathcal{G})` the distance from robot surface r to the
    nearest goal surface polygon (zero once it is on one), and the last term, for an
    exclusive goal, half a metre per extra contact. Rewarding
    :math:`\Phi_{t} - \Phi_{t+1}` leaves the optimal policies unchanged (Ng et al., 1999).

    Args:
        robot: the robot.
        scene: the scene.
        stance: the stance.
        com: the COM [m].
        positions: world position [m] of each robot surface.
    """
    goal = scene.goal
    potential = float(np.linalg.norm(com[:2] - goal_point(scene)))
    on_goal = {c.robot_surface for c in stance if c.env_surface in goal.surfaces}
    for name in goal.robot_surfaces:
        if name not in on_goal:
            potential += min(scene.surfaces[s].distance(positions[name]) for s in goal.surfaces)
    if goal.com_min_height is not None:
        potential += max(0.0, goal.com_min_height - float(com[2]))
    if goal.exclusive:
        potential += 0.5 * len(set(stance.robot_surfaces) - set(goal.robot_surfaces))
    return potential
