r"""How high a swing must go, and where it comes down: the scene's surfaces under the
path of a contact body, and the bodies longer than their target.

A step from one stone to the next-but-one passes over the stone between; a foot whose
waypoint clears only its start and target hits that stone's side, and the collision
damper then holds it there. Along the segment from the start :math:`p_0` to the target
:math:`p_1`, sampled every ``spacing``, each environment surface that faces the same way
as the target's (:math:`n_s^\top n > 0.5`) and lies under a sample (its polygon grown by
``width``, the body's half-length) lifts the path to the surface's height there,
measured along :math:`n` from the start:

.. math::

    h = \max_{k,\ s} \ n^\top (x_{k,s} - p_0), \qquad
    x_{k,s}: \text{sample } k \text{ projected along } n \text{ on surface } s\text{'s plane}.

A surface whose slab (its ``thickness`` under the polygon) lies wholly above a sample,
by more than ``width``, passes over the path, not under it, and does not count: a hand
reaching up a ladder to a rung goes under the rungs above it (counted, they sent the
waypoint over the ladder's top, 0.6–0.7 m above the rung, and the grasp timed out).

A body longer than its target surface along the swing's direction across it (a sole
onto a 4 cm ladder rung: :func:`overhangs`) comes down over its target, not as it moves
across: coming down midway, the sole pressed the rung's front face with its toe, or
landed with the rung under its forefoot instead of its arch.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from mc_gym.robots import Robot
from mc_gym.scenes import EnvSurface, Scene

__all__ = ["overhangs", "swing_clearance"]


def swing_clearance(
    scene: Scene,
    start: np.ndarray,
    target: np.ndarray,
    normal: np.ndarray,
    width: float,
    spacing: float = 0.02,
) -> float:
    """The highest surface point [m] under the swing, along ``normal`` from ``start``
    (``-inf`` when no surface lies under it).

    Args:
        scene: the scene.
        start: the body's start position [m].
        target: its target position [m].
        normal: the target surface's normal (the lift direction).
        width: how far [m] beside the path a surface still counts (the body's reach
            beyond its frame).
        spacing: distance [m] between two samples of the path.
    """
    count = max(2, int(np.ceil(np.linalg.norm(target - start) / spacing)) + 1)
    samples = np.linspace(start, target, count)
    highest = -np.inf
    for surface in scene.surfaces.values():
        facing = float(surface.normal @ normal)
        if facing < 0.5:
            continue
        # Each sample moved along the lift direction onto the surface's plane.
        offsets = (surface.center - samples) @ surface.normal / facing
        on_plane = samples + offsets[:, None] * normal
        local = (on_plane - surface.center) @ surface.rotation[:, :2]
        outward, limits = surface.halfplanes
        under = np.all(local @ outward.T <= limits + width, axis=1)
        under &= offsets * facing <= surface.thickness + width  # not wholly above it
        if np.any(under):
            highest = max(highest, float(np.max((on_plane[under] - start) @ normal)))
    return highest


def overhangs(
    robot: Robot, robot_surface: str, surface: EnvSurface, target: pin.SE3, start: np.ndarray
) -> bool:
    """Whether the body of ``robot_surface``, landing at ``target`` (that surface's
    pose), is longer than ``surface`` along the swing's direction across the surface
    from ``start`` [m]: every robot surface of the body's link counts (an arch's sole).
    False for a swing along the surface's normal only."""
    across = target.translation - start
    across -= float(across @ surface.normal) * surface.normal
    norm = float(np.linalg.norm(across))
    if norm < 1e-6:
        return False
    direction = across / norm
    body = robot.surfaces[robot_surface]
    to_world = target.rotation @ body.placement.rotation.T  # the link's frame at the landing
    link = np.vstack([s.vertices for s in robot.surfaces.values() if s.frame == body.frame])
    return bool(np.ptp(link @ to_world.T @ direction) > np.ptp(surface.vertices @ direction))
