"""Convex planar contact polygons (chapter §2.1.1, Fig. 5)."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike

from mc_gym.contact.friction_cone import friction_cone_face, friction_cone_span
from mc_gym.contact.validation import positive, unit_normal
from mc_gym.exceptions import InvalidPatchError

__all__ = ["ContactPatch"]

_PLANARITY_TOL = 1e-6  # [m] distance of a vertex to the patch plane
_CONVEXITY_TOL = 1e-12  # [m^2] signed area of a vertex triangle
_SAME_TOL = 1e-12  # [m], [-]: one plane, one friction cone


def _readonly(array: np.ndarray) -> np.ndarray:
    array.setflags(write=False)
    return array


@dataclass(frozen=True, eq=False)
class ContactPatch:
    """A convex planar polygon where the robot may receive contact forces.

    Forces act at the vertices (Prop. 2), each in the friction cone of the patch
    normal, or unconstrained for a ``bilateral`` patch (a gripper on a rung, §3.2).

    Attributes:
        vertices: (N, 3) world coordinates [m], N >= 3, in either winding; stored
            counter-clockwise seen from the side the normal points to.
        normal: unit normal pointing from the environment towards the robot.
        mu: static friction coefficient.
        bilateral: True when the contact can also pull (friction cone dropped).
        rotation: (3, 3) patch frame, columns :math:`(t, b, n)`, :math:`t` along the
            first edge.
        center: centroid of the vertices [m].
    """

    vertices: np.ndarray
    normal: np.ndarray
    mu: float
    bilateral: bool = False
    rotation: np.ndarray = field(init=False, repr=False)
    center: np.ndarray = field(init=False, repr=False)
    _spans: dict[tuple[int, bool], np.ndarray] = field(init=False, repr=False, default_factory=dict)

    def __post_init__(self) -> None:
        vertices = np.array(self.vertices, dtype=float)
        if vertices.ndim != 2 or vertices.shape[1] != 3 or vertices.shape[0] < 3:
            raise InvalidPatchError(
                f"ContactPatch.vertices must have shape (N, 3) with N >= 3, got {vertices.shape}"
            )
        bad = np.flatnonzero(~np.all(np.isfinite(vertices), axis=1))
        if bad.size:
            raise InvalidPatchError(
                f"ContactPatch.vertices must be finite, got {vertices[bad[0]]} at row {bad[0]}"
            )
        normal = unit_normal(self.normal, "ContactPatch.normal")
        mu = positive(self.mu, "ContactPatch.mu")
        center = vertices.mean(axis=0)
        offsets = (vertices - center) @ normal
        worst = int(np.argmax(np.abs(offsets)))
        if abs(offsets[worst]) > _PLANARITY_TOL:
            raise InvalidPatchError(
                "ContactPatch.vertices must be coplanar in the plane orthogonal to the normal, "
                f"vertex {worst} is {offsets[worst]:+.6f} m off it"
            )
        vertices = _counter_clockwise(vertices, normal)
        edge = vertices[1] - vertices[0]
        t = edge - (edge @ normal) * normal
        t /= np.linalg.norm(t)
        rotation = np.column_stack([t, np.cross(normal, t), normal])
        object.__setattr__(self, "vertices", _readonly(vertices))
        object.__setattr__(self, "normal", _readonly(normal))
        object.__setattr__(self, "mu", mu)
        object.__setattr__(self, "bilateral", bool(self.bilateral))
        object.__setattr__(self, "rotation", _readonly(rotation))
        object.__setattr__(self, "center", _readonly(center))

    @classmethod
    def rectangle(
        cls,
        center: ArrayLike,
        rotation: ArrayLike,
        half_length: float,
        half_width: float,
        mu: float,
        bilateral: bool = False,
    ) -> ContactPatch:
        r"""Rectangle of size :math:`2X \times 2Y` (Fig. 5).

        Args:
            center: world position of the center O [m].
            rotation: (3, 3) rotation whose columns are the length axis, the width
                axis and the normal.
            half_length: X [m], along the first column.
            half_width: Y [m], along the second column.
            mu: friction coefficient.
            bilateral: whether the contact can pull.

        Returns:
            The patch, vertices ordered (-X, -Y), (X, -Y), (X, Y), (-X, Y) so that its
            frame equals ``rotation``.
        """
        c = np.asarray(center, dtype=float)
        R = np.asarray(rotation, dtype=float)
        if R.shape != (3, 3) or not np.allclose(R.T @ R, np.eye(3), atol=1e-9):
            raise InvalidPatchError(f"rotation must be a (3, 3) rotation matrix, got {R}")
        if np.linalg.det(R) < 0.0:
            raise InvalidPatchError("rotation must be a direct frame (det = +1), got det = -1")
        half_length, half_width = (
            positive(half_length, "half_length"),
            positive(half_width, "half_width"),
        )
        corners = np.array([[-1, -1], [1, -1], [1, 1], [-1, 1]], dtype=float)
        local = corners * [half_length, half_width]
        vertices = c + local @ R[:, :2].T
        return cls(vertices, R[:, 2], mu, bilateral)

    def force_span(self, edges: int = 4, inner: bool = True) -> np.ndarray:
        """Rays generating the force set at one vertex.

        Returns:
            (3, R) rays: the friction cone of eq. 20 in the patch frame, or the six
            signed axes for a bilateral patch (any force).
        """
        key = (edges, inner)
        if key not in self._spans:  # patches are immutable: compute once
            if self.bilateral:
                span = np.hstack([np.eye(3), -np.eye(3)])
            else:
                span = friction_cone_span(self.normal, self.mu, edges, inner, self.rotation[:, 0])
            self._spans[key] = _readonly(span)
        return self._spans[key]

    def force_face(self, edges: int = 4, inner: bool = True) -> np.ndarray:
        """H-representation F (``F @ f <= 0``) of the force set at one vertex.

        Returns:
            (edges, 3) friction faces, or (0, 3) for a bilateral patch.
        """
        if self.bilateral:
            return np.zeros((0, 3))
        return friction_cone_face(self.normal, self.mu, edges, inner, self.rotation[:, 0])

    def shares_friction_plane(
        self, other: ContactPatch, edges: int = 4, inner: bool = True
    ) -> bool:
        """Whether both patches are unilateral, with the same friction cone at every vertex
        (the same rays of eq. 20), and all their vertices lie in one plane.

        A force at a convex combination of such vertices is then the same combination
        of forces at the vertices (eq. 21): only the vertices of their joint convex hull
        generate the wrench cone.
        """
        if self.bilateral or other.bilateral:
            return False
        mine, theirs = self.force_span(edges, inner), other.force_span(edges, inner)
        if mine.shape != theirs.shape:
            return False
        gaps = np.abs(mine[:, :, None] - theirs[:, None, :]).max(axis=0)
        if gaps.min(axis=0).max() > _SAME_TOL or gaps.min(axis=1).max() > _SAME_TOL:
            return False
        heights = np.vstack([self.vertices, other.vertices]) @ self.normal
        return bool(np.ptp(heights) <= _SAME_TOL)

    def local_vertices(self) -> np.ndarray:
        """Vertices in the patch frame centred at :attr:`center`: (N, 2) [m]."""
        return (self.vertices - self.center) @ self.rotation[:, :2]

    def transformed(self, rotation: ArrayLike, translation: ArrayLike) -> ContactPatch:
        r"""This patch moved by the rigid transform :math:`p \mapsto R p + t`."""
        R = np.asarray(rotation, dtype=float)
        t = np.asarray(translation, dtype=float)
        return ContactPatch(self.vertices @ R.T + t, R @ self.normal, self.mu, self.bilateral)


def _counter_clockwise(vertices: np.ndarray, normal: np.ndarray) -> np.ndarray:
    """Check strict convexity and return the vertices counter-clockwise about ``normal``."""
    n_vertices = len(vertices)
    edges = np.roll(vertices, -1, axis=0) - vertices
    lengths = np.linalg.norm(edges, axis=1)
    short = int(np.argmin(lengths))
    if lengths[short] < _PLANARITY_TOL:
        raise InvalidPatchError(
            f"ContactPatch.vertices must be distinct, vertices {short} and "
            f"{(short + 1) % n_vertices} coincide"
        )
    turns = np.cross(edges, np.roll(edges, -1, axis=0)) @ normal
    winding = 1.0 if turns.sum() >= 0.0 else -1.0
    wrong = np.flatnonzero(winding * turns <= _CONVEXITY_TOL)
    if wrong.size:
        raise InvalidPatchError(
            "ContactPatch.vertices must form a strictly convex polygon, "
            f"the turn at vertex {(int(wrong[0]) + 1) % n_vertices} goes the wrong way"
        )
    return vertices if winding > 0.0 else vertices[::-1].copy()
