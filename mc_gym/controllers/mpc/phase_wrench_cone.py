r"""The contact wrench cone of a phase's contacts, at a point (§2.2.2, Prop. 3 and 5).

Several patches: facet enumeration of the span of their vertex forces
(:func:`~mc_gym.contact.contact_wrench_cone`). One unilateral rectangle (single
support on a sole): Prop. 3's sixteen rows in closed form, in the patch frame at its
center C, with the inner square pyramid :math:`|f_t|, |f_b| \leq \tfrac{\mu}{\sqrt 2} f_n`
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


def phase_wrench_cone(patches: Sequence[ContactPatch], point: np.ndarray) -> np.ndarray:
    """(L, 6) matrix :math:`A_O` with unit rows: :math:`[f; \\tau_O]` is feasible iff ``A_O w <= 0``.

    Args:
        patches: the phase's contact patches.
        point: O [m].
    """
    if len(patches) == 1 and not patches[0].bilateral:
        extents = _rectangle(patches[0])
        if extents is not None:
            patch = patches[0]
            local = rectangle_wrench_cone(extents[0], extents[1], patch.mu / _SQRT2)
            R = patch.rotation
            to_local = np.zeros((6, 6))
            to_local[:3, :3] = to_local[3:, 3:] = R.T
            shift = np.eye(6)
            shift[3:, :3] = -skew(patch.center - point)
            A = local @ to_local @ shift
            return A / np.linalg.norm(A, axis=1, keepdims=True)
    return contact_wrench_cone(patches, point)


def _rectangle(patch: ContactPatch) -> tuple[float, float] | None:
    """Half-length and half-width (X, Y) when the patch is a rectangle of its frame."""
    local = patch.local_vertices()
    if len(local) != 4:
        return None
    X, Y = np.abs(local).max(axis=0)
    corners = np.array([[-X, -Y], [X, -Y], [X, Y], [-X, Y]])
    if X <= 0 or Y <= 0 or not np.allclose(local, corners, rtol=0, atol=1e-12):
        return None
    return float(X), float(Y)
