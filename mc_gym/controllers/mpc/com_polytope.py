r"""A COM polytope and the COM acceleration cone valid over all of it (§5.5, eq. 57-58).

With :math:`\dot L_G = 0` the contact wrench at a fixed point O is
:math:`w_O = [f; \overrightarrow{OG} \times f]` with :math:`f = m(\ddot p_G - g)`
(eq. 15), and contact stability (Prop. 5) reads

.. math::

    A_O w_O = (A_f + A_\tau [\overrightarrow{OG}]_\times) (\ddot p_G - g) \leq 0,

bilinear in :math:`(p_G, \ddot p_G)` (eq. 53). For a fixed acceleration the
left-hand side is *affine in* :math:`p_G`, so if it holds at every vertex
:math:`v_j` of a polytope :math:`\mathcal{T}` it holds at every point of
:math:`\mathcal{T}` (a convex combination of the vertices). Stacking the cones of
the vertices gives the linear dual constraint :math:`C \ddot p_G \leq C g` of
eq. 57, valid while the COM stays in :math:`\mathcal{T}`, :math:`P p_G \leq 1`
(eq. 58). Here :math:`\mathcal{T}` is a box oriented along the horizontal motion
it must contain; its 8 vertex cones are intersected and reduced to their facets.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from scipy.optimize import linprog
from scipy.spatial import ConvexHull, QhullError

from mc_gym.contact import GRAVITY
from mc_gym.contact.spatial import cross_rows, skew_matrices

__all__ = ["ComPolytope"]

_EZ = np.array([0.0, 0.0, 1.0])
_XY = np.eye(3)[:2]
_SIGNS = np.array(np.meshgrid([-1, 1], [-1, 1], [-1, 1])).reshape(3, -1).T  # box corners


class ComPolytope(NamedTuple):
    r"""The box :math:`\{c + R s : |s| \leq e\}`.

    Attributes:
        center: (3,) c [m].
        rotation: (3, 3) R, columns: the horizontal motion axis, its horizontal normal, z.
        half_extents: (3,) e [m].
    """

    center: np.ndarray
    rotation: np.ndarray
    half_extents: np.ndarray

    @classmethod
    def around_segment(
        cls, start: np.ndarray, end: np.ndarray, margin: float, height_margin: float
    ) -> ComPolytope:
        """The box holding the segment [start, end] with ``margin`` [m] all round."""
        delta = end - start
        length = float(np.hypot(delta[0], delta[1]))
        ux, uy = (delta[0] / length, delta[1] / length) if length > 1e-9 else (1.0, 0.0)
        rotation = np.array([[ux, -uy, 0.0], [uy, ux, 0.0], [0.0, 0.0, 1.0]])  # z x u second
        extents = np.array([0.5 * length + margin, margin, 0.5 * abs(delta[2]) + height_margin])
        return cls(0.5 * (start + end), rotation, extents)

    def vertices(self) -> np.ndarray:
        """(8, 3) corners [m]."""
        return self.center + (_SIGNS * self.half_extents) @ self.rotation.T

    def contains(self, point: np.ndarray, tol: float = 1e-9) -> bool:
        """Whether ``point`` lies in the box."""
        local = self.rotation.T @ (np.asarray(point) - self.center)
        return bool(np.all(np.abs(local) <= self.half_extents + tol))

    def acceleration_cone(
        self, wrench_cone: np.ndarray, origin: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray] | None:
        r"""Facets of the COM accelerations feasible with the COM anywhere in the box.

        Args:
            wrench_cone: (L, 6) :math:`A_O` of the phase's contacts (Prop. 5).
            origin: O [m], the point :math:`A_O` is taken at.

        Returns:
            (C, C @ g) with unit rows, :math:`C \ddot p_G \leq C g` (eq. 57); None when the
            cone has an empty interior (no acceleration is robustly feasible).
        """
        arms = skew_matrices(self.vertices() - origin)
        rows = (wrench_cone[None, :, :3] + wrench_cone[None, :, 3:] @ arms).reshape(-1, 3)
        norms = np.linalg.norm(rows, axis=1)
        rows = rows[norms > 1e-9] / norms[norms > 1e-9, None]
        if len(rows) == 0:  # a grasp: every acceleration is feasible
            return np.zeros((0, 3)), np.zeros(0)
        facets = _irredundant(rows)
        if facets is None:
            return None
        return facets, facets @ GRAVITY


def _irredundant(rows: np.ndarray) -> np.ndarray | None:
    r"""Facets of the cone :math:`\{y : R y \leq 0\}`, None if its interior is empty.

    With d inside the cone, every row has :math:`r \cdot d < 0`: the facets are the
    extreme rays of the polar cone, the vertices of the 2D hull of the rows scaled to
    :math:`r \cdot d = -1`.
    """
    direction = _EZ
    if np.max(rows @ direction) > -1e-6:
        # the rows' opposite mean is often deep inside (a thin single-support cone)
        guess = -rows.mean(axis=0)
        if np.linalg.norm(guess) > 1e-9:
            guess /= np.linalg.norm(guess)
            if np.max(rows @ guess) < -1e-3:
                direction = guess
    if np.max(rows @ direction) > -1e-6:
        n = len(rows)
        # max s  s.t.  R d + s <= 0, |d_i| <= 1: the deepest interior direction
        result = linprog(
            c=[0.0, 0.0, 0.0, -1.0],
            A_ub=np.column_stack([rows, np.ones(n)]),
            b_ub=np.zeros(n),
            bounds=[(-1, 1), (-1, 1), (-1, 1), (None, 1)],
            method="highs",
        )
        if result.status != 0 or -result.fun < 1e-7:
            return None
        direction = result.x[:3] / np.linalg.norm(result.x[:3])
    scaled = rows / -(rows @ direction)[:, None]
    # an orthonormal basis of the plane normal to the direction (the hull's vertices,
    # kept in row order, do not depend on which one)
    basis = _XY if direction is _EZ else _normal_plane(direction)
    try:
        hull = ConvexHull(scaled @ basis.T)
    except QhullError:
        return rows
    return rows[np.sort(hull.vertices)]


def _normal_plane(direction: np.ndarray) -> np.ndarray:
    """(2, 3) orthonormal rows normal to the unit ``direction``."""
    axis = np.eye(3)[np.argmin(np.abs(direction))]
    u = axis - (axis @ direction) * direction
    u /= np.linalg.norm(u)
    return np.vstack([u, cross_rows(direction[None], u[None])])
