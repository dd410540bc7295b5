r"""The contact wrench cone of a phase's contacts, at a point (§2.2.2, Prop. 3 and 5).

Generic stances: facet enumeration of the span of their vertex forces
(:func:`~mc_gym.contact.contact_wrench_cone`). Unilateral patches in one plane, with
one friction pyramid (:meth:`~mc_gym.contact.ContactPatch.shares_friction_plane`),
whose vertices' convex hull is a rectangle of that pyramid's frame (a sole; two soles
side by side): a force at a point of the hull is the same convex combination
of forces at its corners, :math:`[u; \overrightarrow{OP} \times u] = \sum_c \alpha_c
[u; \overrightarrow{OV_c} \times u]` (eq. 21), so the stance has the cone of that
rectangle, Prop. 3's sixteen rows in closed form, in the rectangle frame at its center
C, with the inner square pyramid :math:`|f_t|, |f_b| \leq \tfrac{\mu}{\sqrt 2} f_n`
of the vertex rays; moved to the world frame and to the point O with
:math:`\tau_C = \tau_O - \overrightarrow{OC} \times f`,

.. math::

    A_O = A_C \begin{bmatrix} R^\top & 0 \\ 0 & R^\top \end{bmatrix}
    \begin{bmatrix} I & 0 \\ -[\overrightarrow{OC}]_\times & I \end{bmatrix}.

Both describe the same cone (the enumeration finds the same sixteen facets); the
closed form skips a 6-D convex hull.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from mc_gym.contact import ContactPatch, contact_wrench_cone
from mc_gym.contact.rectangle_wrench_cone import rectangle_wrench_cone
from mc_gym.contact.spatial import skew

__all__ = ["phase_wrench_cone"]

_SQRT2 = float(np.sqrt(2.0))
_TOL = 1e-12  # [m], [-]: same plane, frame and corners
_CORNERS = np.array([[0, 0], [1, 0], [1, 1], [0, 1]], dtype=bool)


def phase_wrench_cone(patches: Sequence[ContactPatch], point: np.ndarray) -> np.ndarray:
    """(L, 6) matrix :math:`A_O` with unit rows: :math:`[f; \\tau_O]` is feasible iff ``A_O w <= 0``.

    Args:
        patches: the phase's contact patches.
        point: O [m].
    """
    hull = _rectangle_hull(patches)
    if hull is None:
        return contact_wrench_cone(patches, point)
    center, R, X, Y = hull
    local = rectangle_wrench_cone(X, Y, patches[0].mu / _SQRT2)
    to_local = np.zeros((6, 6))
    to_local[:3, :3] = to_local[3:, 3:] = R.T
    shift = np.eye(6)
    shift[3:, :3] = -skew(center - point)
    A = local @ to_local @ shift
    return A / np.linalg.norm(A, axis=1, keepdims=True)


def _rectangle_hull(
    patches: Sequence[ContactPatch],
) -> tuple[np.ndarray, np.ndarray, float, float] | None:
    """(center C, frame R, X, Y) of the rectangle spanned by coplanar patches with one
    friction pyramid, when their vertices' hull is that rectangle; else None."""
    first = patches[0]
    if first.bilateral or not all(first.shares_friction_plane(patch) for patch in patches[1:]):
        return None
    R = first.rotation
    local = np.vstack([patch.vertices for patch in patches]) @ R  # (t, b, n) coordinates
    if np.ptp(local[:, 2]) > _TOL:
        return None
    low, high = local[:, :2].min(axis=0), local[:, :2].max(axis=0)
    # every vertex lies in the bounding box: the hull is the box iff its corners are vertices
    corners = np.where(_CORNERS, high, low)
    if np.abs(local[None, :, :2] - corners[:, None]).max(axis=2).min(axis=1).max() > _TOL:
        return None
    X, Y = 0.5 * (high - low)
    center = R @ np.append(0.5 * (low + high), local[0, 2])
    return center, R, float(X), float(Y)
