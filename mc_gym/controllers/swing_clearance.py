r"""How high a swing must go: the scene's surfaces under the path of a contact body.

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
"""

from __future__ import annotations

import numpy as np

from mc_gym.scenes import Scene

__all__ = ["swing_clearance"]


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
