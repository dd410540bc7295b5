r"""Multi-contact wrench cone (chapter §2.2.2, eq. 16, 20-22, Prop. 5).

The resultant contact wrench taken at a point O,

.. math::

    w_O = \sum_{i} \begin{bmatrix} f_i \\ \overrightarrow{O C_i} \times f_i \end{bmatrix}
    = \sum_{i, j} \lambda_{ij} \begin{bmatrix} u_{ij} \\
      \overrightarrow{O C_i} \times u_{ij} \end{bmatrix}, \quad \lambda_{ij} \geq 0
    \qquad \text{(eq. 21)}

sums vertex forces in their friction cones (rays :math:`u_{ij}`, eq. 20). Facet
enumeration of these generators gives the matrix :math:`A_O` of Prop. 5 with
:math:`A_O w_O \leq 0` (eq. 22). Patches in one plane with one friction cone
(:meth:`ContactPatch.shares_friction_plane`, two soles on a floor) enter by the
vertices of their joint convex hull only: a force at any other of their vertices is a
convex combination of forces at those, the same cone from fewer generators.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numpy.typing import ArrayLike
from scipy.spatial import ConvexHull

from mc_gym.contact.contact_patch import ContactPatch
from mc_gym.contact.polyhedra import cone_face_from_span
from mc_gym.contact.spatial import skew, skew_matrices
from mc_gym.contact.validation import patch_list
from mc_gym.contact.validation import point as check_point

__all__ = ["contact_wrench_cone", "wrench_span"]


def wrench_span(
    patches: Sequence[ContactPatch], point: ArrayLike, edges: int = 4, inner: bool = True
) -> np.ndarray:
    r"""Generators of the multi-contact wrench cone at ``point`` (eq. 21).

    Args:
        patches: contact patches; forces act at their vertices.
        point: reference point O of the wrench [m].
        edges: sides of each linearized friction cone.
        inner: inner (True) or outer friction pyramid.

    Returns:
        (6, R) columns :math:`[u_{ij}; \overrightarrow{OC_i} \times u_{ij}]`, rays of every
        vertex of every patch (R = sum of vertices times rays per vertex).
    """
    patches = patch_list(patches)
    origin = check_point(point)
    blocks = []
    for patch in patches:
        rays = patch.force_span(edges, inner)
        arms = patch.vertices - origin
        # (OC_i x u_j) for every vertex i and ray j, as [arm]_x @ rays
        torques = np.einsum("nab,bk->nak", skew_matrices(arms), rays)
        forces = np.broadcast_to(rays, torques.shape)
        blocks.append(np.concatenate([forces, torques], axis=1).transpose(1, 0, 2).reshape(6, -1))
    return np.hstack(blocks)


def contact_wrench_cone(
    patches: Sequence[ContactPatch], point: ArrayLike, edges: int = 4, inner: bool = True
) -> np.ndarray:
    r"""H-representation of the multi-contact wrench cone at ``point`` (Prop. 5, eq. 22).

    Args:
        patches: contact patches.
        point: reference point O [m].
        edges: sides of each linearized friction cone.
        inner: inner (True) or outer friction pyramid.

    Returns:
        (L, 6) matrix :math:`A_O` with unit rows such that the resultant wrench
        :math:`w_O = [f; \tau_O]` is feasible if and only if :math:`A_O w_O \leq 0`.
    """
    patches = patch_list(patches)
    origin = check_point(point)
    # Enumerate where the problem is well conditioned: at the centroid C of the
    # vertices, torques scaled by the stance's size L. Then move to O exactly:
    # w_C = M w_O with tau_C = tau_O - CO x f, so A_O = A_C M.
    vertices = np.vstack([patch.vertices for patch in patches])
    centroid = vertices.mean(axis=0)
    size = max(float(np.linalg.norm(vertices - centroid, axis=1).max()), 1e-3)
    scaled = wrench_span(patches, centroid, edges, inner)[:, _hull_columns(patches, edges, inner)]
    scaled[3:] /= size
    A_C = cone_face_from_span(scaled)
    A_C[:, 3:] /= size
    M = np.eye(6)
    M[3:, :3] = -skew(centroid - origin)
    A_O = A_C @ M
    return A_O / np.linalg.norm(A_O, axis=1, keepdims=True)


def _hull_columns(patches: list[ContactPatch], edges: int, inner: bool) -> np.ndarray:
    """Mask of the :func:`wrench_span` columns to keep: all, but for vertices inside the
    joint hull of patches that share their friction plane."""
    keep = [np.ones(len(patch.vertices), dtype=bool) for patch in patches]
    grouped = np.zeros(len(patches), dtype=bool)
    for i, patch in enumerate(patches):
        if grouped[i]:
            continue
        group = [i] + [
            j
            for j in range(i + 1, len(patches))
            if not grouped[j] and patch.shares_friction_plane(patches[j], edges, inner)
        ]
        grouped[group] = True
        if len(group) > 1:
            points = np.vstack([patches[j].vertices for j in group]) @ patch.rotation[:, :2]
            on_hull = np.zeros(len(points), dtype=bool)
            on_hull[ConvexHull(points).vertices] = True
            for j, part in zip(
                group, np.split(on_hull, np.cumsum([len(keep[j]) for j in group])[:-1]), strict=True
            ):
                keep[j] = part
    rays = [patch.force_span(edges, inner).shape[1] for patch in patches]
    return np.concatenate([np.repeat(mask, count) for mask, count in zip(keep, rays, strict=True)])
