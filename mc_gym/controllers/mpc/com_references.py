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
    """The point of the convex polygon (K, 2), CCW, nearest to ``point`` (2,)."""
    if len(polygon) == 1:
        return polygon[0].copy()
    a, b = polygon, np.roll(polygon, -1, axis=0)
    edge = b - a
    if len(polygon) >= 3:
        cross = edge[:, 0] * (point[1] - a[:, 1]) - edge[:, 1] * (point[0] - a[:, 0])
        if np.all(cross >= 0.0):
            return point.copy()
    s = np.clip(np.einsum("ij,ij->i", point - a, edge) / np.einsum("ij,ij->i", edge, edge), 0, 1)
    closest = a + s[:, None] * edge
    return np.asarray(closest[np.argmin(np.linalg.norm(closest - point, axis=1))])
