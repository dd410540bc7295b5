"""COM references at contact switches, around which §5.5 bounds the COM (eq. 58).

The polytope of phase p holds the segment between the COM references at its start
and its end. The first is the current COM and the last the target; at a switch the
reference is the straight COM-to-target line, evaluated at the switch time, projected
on the static-equilibrium polygon of the contacts both phases share (scaled about its
centroid, so that the polytope fits inside with its margin): the COM can rest there
whichever phase holds it. Walking thus sways the COM over each stance foot. The
polygon is cut from the shared contacts' wrench cone (Prop. 5), which the phases
compute anyway, rather than by Bretl-Lall's LPs.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from mc_gym.contact import static_equilibrium_halfplanes
from mc_gym.contact.polyhedra import polygon_from_halfplanes
from mc_gym.exceptions import McGymError, UnboundedRegionError

__all__ = ["project_on_polygon", "static_region"]


def static_region(
    wrench_cone: np.ndarray,
    origin: np.ndarray,
    shrink: float,
    interior: Sequence[np.ndarray] = (),
) -> np.ndarray | None:
    """Static-equilibrium polygon (K, 2) of a cone scaled by ``shrink`` about its centroid.

    Args:
        wrench_cone: (L, 6) :math:`A_O` of the contacts.
        origin: O [m], the point of ``wrench_cone``: the patch centers' mean.
        shrink: scale of the polygon about its centroid.
        interior: (x, y) points likely inside the polygon (patch centers), which
            spare cddlib (:func:`~mc_gym.contact.polyhedra.polygon_from_halfplanes`).

    Returns:
        None when the region is unbounded (a grasp holds the robot anywhere); O when it
        is empty or degenerate.
    """
    try:
        A, b = static_equilibrium_halfplanes(wrench_cone, origin)
        polygon = polygon_from_halfplanes(A, b, interior)
    except UnboundedRegionError:
        return None
    except McGymError:
        polygon = np.zeros((0, 2))
    if len(polygon) == 0:
        return origin[None, :2].copy()
    centroid = polygon.mean(axis=0)
    return np.asarray(centroid + shrink * (polygon - centroid))


def project_on_polygon(point: np.ndarray, polygon: np.ndarray) -> np.ndarray:
    """The point of the convex polygon (K, 2), CCW, nearest to ``point`` (2,).

    Inside (left of every edge, K >= 3) the point itself; else the nearest of the
    edges' nearest points. On Python floats: polygons have a handful of vertices, and
    numpy's per-call cost exceeds the arithmetic.
    """
    x, y = float(point[0]), float(point[1])
    corners = polygon.tolist()
    if len(corners) == 1:
        return np.array(corners[0])
    edges = list(zip(corners, corners[1:] + corners[:1], strict=True))
    if len(corners) >= 3 and all(
        (bx - ax) * (y - ay) - (by - ay) * (x - ax) >= 0.0 for (ax, ay), (bx, by) in edges
    ):
        return np.array([x, y])
    best, nearest = np.inf, (x, y)
    for (ax, ay), (bx, by) in edges:
        ex, ey = bx - ax, by - ay
        length = ex * ex + ey * ey
        s = min(max(((x - ax) * ex + (y - ay) * ey) / length, 0.0), 1.0) if length > 0 else 0.0
        cx, cy = ax + s * ex, ay + s * ey
        distance = (cx - x) ** 2 + (cy - y) ** 2
        if distance < best:
            best, nearest = distance, (cx, cy)
    return np.array(nearest)
