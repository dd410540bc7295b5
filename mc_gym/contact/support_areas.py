r"""Support areas encoded in the multi-contact wrench cone (§2.2.3, Fig. 7).

Both modes keep the angular momentum constant, :math:`\dot L_G = 0`, so the
contact wrench taken at the COM G is a pure force :math:`w_G = [f; 0]` with
:math:`f = m (\ddot p_G - g)` (eq. 15). With :math:`A_G` the multi-contact wrench
cone at G (Prop. 5) split as :math:`A_G = [A_f \; A_\tau]`, contact stability reads
:math:`A_f f \leq 0`.

* **COM acceleration cone** (pendulum mode, [21]): :math:`A_f \ddot p_G \leq A_f g`.
* **ZMP support area** (LIPM, [25]): the force line passes through G and the ZMP Z
  of the plane :math:`z = h` (eq. 23, :math:`n = e_z`), so
  :math:`f \propto \overrightarrow{ZG}` with :math:`f_z = m g > 0` once
  :math:`\ddot z_G = 0`; by homogeneity of the cone the area is the polygon
  :math:`\{Z : A_f (p_G - Z) \leq 0\} = \{(x, y) : -A_{f,xy} (x, y) \leq -A_f p_G + A_{f,z} h\}`.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numpy.typing import ArrayLike

from mc_gym.contact.contact_patch import ContactPatch
from mc_gym.contact.contact_wrench_cone import contact_wrench_cone
from mc_gym.contact.polyhedra import polygon_from_halfplanes
from mc_gym.contact.validation import point as check_point
from mc_gym.exceptions import InvalidPatchError

__all__ = ["GRAVITY", "com_acceleration_cone", "zmp_support_area"]

GRAVITY = np.array([0.0, 0.0, -9.81])  # [m/s²]


def _force_faces(patches: Sequence[ContactPatch], com: np.ndarray) -> np.ndarray:
    """Rows :math:`A_f` of the wrench cone at the COM that constrain a pure force."""
    A_f = contact_wrench_cone(patches, com)[:, :3]
    norms = np.linalg.norm(A_f, axis=1)
    return A_f[norms > 1e-9] / norms[norms > 1e-9, None]


def com_acceleration_cone(
    patches: Sequence[ContactPatch], com: ArrayLike
) -> tuple[np.ndarray, np.ndarray]:
    r"""Feasible COM accelerations with :math:`\dot L_G = 0` (pendulum mode, [21]).

    Args:
        patches: contact patches.
        com: COM position G [m].

    Returns:
        (A, b) with unit rows: :math:`\ddot p_G` [m/s²] is feasible if and only if
        ``A @ com_acc <= b``; the cone's apex is gravity, ``b = A @ GRAVITY``.
    """
    A = _force_faces(patches, check_point(com, "com"))
    return A, A @ GRAVITY


def zmp_support_area(patches: Sequence[ContactPatch], com: ArrayLike, height: float) -> np.ndarray:
    """ZMP support area in the horizontal plane :math:`z = h` for a COM at ``com`` (LIPM).

    Args:
        patches: contact patches.
        com: COM position G [m], above the plane.
        height: h, height of the ZMP plane [m].

    Returns:
        (K, 2) CCW vertices of the ZMPs (x, y) that keep every contact stable; (0, 2)
        when none does.

    Raises:
        InvalidPatchError: when the COM is not above the plane.
        UnboundedRegionError: when the area is unbounded.
    """
    c = check_point(com, "com")
    if not np.isfinite(height) or c[2] <= height:
        raise InvalidPatchError(
            f"height must be finite and below the COM (com z = {c[2]:.4f} m), got {height}"
        )
    A_f = _force_faces(patches, c)
    return polygon_from_halfplanes(-A_f[:, :2], -A_f @ c + A_f[:, 2] * height)
