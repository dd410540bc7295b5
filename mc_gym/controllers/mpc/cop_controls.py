r"""Contact forces at centers of pressure as linear controls (§5.3, eq. 46-48, Prop. 4).

A contact's control is its wrench at the patch center O, :math:`[f; \tau]`. A force
f applied at the COP :math:`C = O + x t + y b` gives, in the patch frame,
:math:`\tau = (y f_n, -x f_n, \tau_n)`: the COP of eq. 46 enters linearly through
its moments :math:`f_n (x, y)`. Eq. 47 is Coulomb friction on f (inner pyramid,
eq. 10), eq. 48 the COP in the contact polygon (eq. 11), :math:`a \cdot (x, y) \leq c`
per edge, i.e. :math:`a_x (-\tau_y) + a_y \tau_x \leq c f_n`. The yaw moment
:math:`\tau_n` is unconstrained: eq. 12 is missing, so yaw slippage is not considered.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from scipy.linalg import block_diag

from mc_gym.contact import ContactPatch
from mc_gym.contact.spatial import skew

__all__ = ["contact_rows", "cop_controls"]


def contact_rows(patch: ContactPatch) -> np.ndarray:
    """(m, 6) rows G with ``G @ [f; tau] <= 0``: friction (eq. 47) and COP (eq. 48).

    ``[f; tau]`` is the contact wrench at the patch center, world frame; empty for a
    bilateral patch (any wrench).
    """
    if patch.bilateral:
        return np.zeros((0, 6))
    R = patch.rotation
    friction = np.hstack([patch.force_face(), np.zeros((4, 3))])
    local = patch.local_vertices()
    edges = np.roll(local, -1, axis=0) - local
    normals = np.column_stack([edges[:, 1], -edges[:, 0]])  # outward: vertices are CCW
    offsets = np.einsum("ij,ij->i", normals, local)
    # a . (x, y) <= c f_n with x = -tau_y / f_n, y = tau_x / f_n (local frame)
    cop_local = np.column_stack(
        [np.zeros((len(local), 2)), -offsets, normals[:, 1], -normals[:, 0], np.zeros(len(local))]
    )
    cop = np.hstack([cop_local[:, :3] @ R.T, cop_local[:, 3:] @ R.T])
    rows = np.vstack([friction, cop])
    return rows / np.linalg.norm(rows, axis=1, keepdims=True)


def cop_controls(patches: Sequence[ContactPatch]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    r"""Stacked controls u of a contact phase and what they give.

    For a horizontal patch the yaw moment (about z) is dropped from u: it would only
    enter :math:`L_z`, which §5.3 does not model; a tilted patch (a hand on a wall)
    keeps it, as it turns about a horizontal axis there.

    Returns:
        (W, G, E): W (6, n_u) maps u to the resultant :math:`(F, T)` at the world
        origin, :math:`T = \sum_i O_i \times f_i + \tau_i`; G (m, n_u) the rows of
        eq. 47-48, ``G @ u <= 0``; E (6 n_contacts, n_u) maps u to the stacked wrenches.
    """
    resultants, rows, embeds = [], [], []
    for patch in patches:
        keep = [0, 1, 2, 3, 4] if abs(patch.normal[2]) > 1 - 1e-9 else list(range(6))
        E = np.eye(6)[:, keep]
        to_origin = np.eye(6)
        to_origin[3:, :3] = skew(patch.center)
        resultants.append(to_origin @ E)
        rows.append(contact_rows(patch) @ E)
        embeds.append(E)
    return np.hstack(resultants), block_diag(*rows), block_diag(*embeds)
