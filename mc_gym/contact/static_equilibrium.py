r"""Static-equilibrium polygon by Bretl-Lall recursive projection (§2.2.3, [18]).

With gravity :math:`g = -9.81 e_z` and the weight normalised to :math:`m g = 1`,
the robot is in static equilibrium with its COM at :math:`c` if and only if vertex
forces :math:`f = U \lambda`, :math:`\lambda \geq 0` (eq. 20-21, wrench taken at a
reference point O) satisfy the Newton-Euler equations (15) at rest:

.. math::

    \sum_i f_i = e_z, \qquad
    \sum_i \overrightarrow{O C_i} \times f_i = (c - O) \times e_z
    = (c_y - O_y, \; O_x - c_x, \; 0).

This does not involve the COM height, so the feasible COMs form a vertical prism
over a polygon P, the projection on :math:`(c_x, c_y)` of the polytope of
:math:`\lambda`. Eliminating :math:`c` gives one LP per direction :math:`d`:

.. math::

    \max_{\lambda \geq 0} \; d_x (O_x - \tau_y(\lambda)) + d_y (O_y + \tau_x(\lambda))
    \quad \text{s.t.} \quad f(\lambda) = e_z, \; \tau_z(\lambda) = 0.

Bretl-Lall grows an inner polygon from three directions and, for each of its edges,
maximises along the outer edge normal: a point beyond the edge is a new vertex; no
such point confirms the edge as one of P. The loop ends with the exact polygon.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numpy.typing import ArrayLike

from mc_gym.contact.contact_patch import ContactPatch
from mc_gym.contact.contact_wrench_cone import wrench_span
from mc_gym.contact.linear_program import EqualityLP
from mc_gym.contact.validation import patch_list
from mc_gym.contact.validation import point as check_point
from mc_gym.exceptions import InvalidPatchError, SolverError, UnboundedRegionError

__all__ = [
    "StaticEquilibriumRegion",
    "in_static_equilibrium",
    "static_equilibrium_halfplanes",
    "static_equilibrium_polygon",
]

_EDGE_TOL = 1e-7  # [m] distance beyond an edge that makes a new vertex
_MAX_LPS = 1000


def _reference_point(patches: Sequence[ContactPatch]) -> np.ndarray:
    return np.mean([patch.center for patch in patches], axis=0)


def _check_com(com: ArrayLike) -> np.ndarray:
    c = np.asarray(com, dtype=float)
    if c.shape not in ((2,), (3,)) or not np.all(np.isfinite(c)):
        raise InvalidPatchError(f"com must be a finite (2,) or (3,) vector, got {c}")
    return c[:2]


class _Projection:
    """The LP family of the module docstring for one set of patches."""

    def __init__(self, patches: Sequence[ContactPatch], edges: int, inner: bool) -> None:
        patches = patch_list(patches)
        self.origin = _reference_point(patches)
        span = wrench_span(patches, self.origin, edges, inner)
        self.span = span
        self.lp = EqualityLP(span[[0, 1, 2, 5]], np.array([0.0, 0.0, 1.0, 0.0]))
        self.lp_calls = 0

    def com_of(self, x: np.ndarray) -> np.ndarray:
        tau = self.span[3:5] @ x
        return self.origin[:2] + np.array([-tau[1], tau[0]])

    def support(self, direction: np.ndarray) -> tuple[str, np.ndarray]:
        """Maximise ``direction @ com``: (status, com)."""
        self.lp_calls += 1
        if self.lp_calls > _MAX_LPS:
            raise SolverError(f"Bretl-Lall projection did not converge in {_MAX_LPS} LPs")
        cost = -direction[0] * self.span[4] + direction[1] * self.span[3]
        result = self.lp.maximize(cost)
        if result.status != "optimal":
            return result.status, np.zeros(2)
        return "optimal", self.com_of(result.x)


def _expand(projection: _Projection) -> np.ndarray:
    """Bretl-Lall: CCW vertices of the projected polygon, (0, 2) when empty."""
    angles = np.pi / 2 + 2 * np.pi * np.arange(3) / 3
    vertices: list[np.ndarray] = []
    for angle in angles:
        direction = np.array([np.cos(angle), np.sin(angle)])
        status, point = projection.support(direction)
        if status == "infeasible":
            return np.zeros((0, 2))
        if status == "unbounded":
            raise UnboundedRegionError(
                "the static-equilibrium region of these contacts is unbounded "
                f"(no bound in direction {np.round(direction, 3)})"
            )
        if not any(np.linalg.norm(point - v) < _EDGE_TOL for v in vertices):
            vertices.append(point)
    if len(vertices) == 1:
        return np.array(vertices)
    # Vertices found along CCW directions are in CCW order; each edge is open until checked.
    polygon = vertices
    confirmed = [False] * len(polygon)
    i = 0
    while i < len(polygon):
        if confirmed[i]:
            i += 1
            continue
        a, b = polygon[i], polygon[(i + 1) % len(polygon)]
        edge = b - a
        normal = np.array([edge[1], -edge[0]]) / np.linalg.norm(edge)
        _, point = projection.support(normal)
        if normal @ (point - a) > _EDGE_TOL:
            polygon.insert(i + 1, point)
            confirmed.insert(i + 1, False)
        else:
            confirmed[i] = True
            i += 1
    return _drop_collinear(np.array(polygon))


def _drop_collinear(polygon: np.ndarray) -> np.ndarray:
    if len(polygon) < 3:
        return polygon
    prev = np.roll(polygon, 1, axis=0)
    nxt = np.roll(polygon, -1, axis=0)
    d1, d2 = polygon - prev, nxt - polygon
    turn = d1[:, 0] * d2[:, 1] - d1[:, 1] * d2[:, 0]
    scale = np.linalg.norm(d1, axis=1) * np.linalg.norm(d2, axis=1)
    return polygon[turn > 1e-9 * np.maximum(scale, 1e-12)]


def static_equilibrium_polygon(
    patches: Sequence[ContactPatch], edges: int = 4, inner: bool = True
) -> np.ndarray:
    """Polygon of COM positions (x, y) in static equilibrium on ``patches``.

    Args:
        patches: contact patches (vertex forces in friction cones, Prop. 2).
        edges: sides of each linearized friction cone.
        inner: inner (True) or outer friction pyramid.

    Returns:
        (K, 2) vertices counter-clockwise [m]; (0, 2) when no COM is in equilibrium;
        one or two rows when the region degenerates to a point or a segment.

    Raises:
        UnboundedRegionError: when the region is unbounded (e.g. a grasp can carry
            the robot from anywhere).
    """
    return _expand(_Projection(patches, edges, inner))


def in_static_equilibrium(
    patches: Sequence[ContactPatch], com: ArrayLike, edges: int = 4, inner: bool = True
) -> bool:
    """Whether a COM position is in static equilibrium on ``patches`` (one LP).

    Args:
        patches: contact patches.
        com: COM position, (3,) or (x, y) [m]; its height plays no role.
        edges: sides of each linearized friction cone.
        inner: inner (True) or outer friction pyramid.
    """
    c = _check_com(com)
    patches = patch_list(patches)
    origin = _reference_point(patches)
    span = wrench_span(patches, origin, edges, inner)
    rhs = np.array([0.0, 0.0, 1.0, c[1] - origin[1], origin[0] - c[0], 0.0])
    return EqualityLP(span, rhs).maximize(np.zeros(span.shape[1])).status == "optimal"


def static_equilibrium_halfplanes(
    wrench_cone: np.ndarray, point: ArrayLike
) -> tuple[np.ndarray, np.ndarray]:
    r"""Static equilibrium read on the multi-contact wrench cone (Prop. 5): no LP.

    At rest the contact wrench at O balances the weight (eq. 15, :math:`m g = 1`),
    :math:`w_O = [e_z; (c_y - O_y, O_x - c_x, 0)]`, so :math:`A_O w_O \leq 0` is, row
    by row, the half-plane

    .. math::

        (-A_{\tau_y}, A_{\tau_x}) \cdot (c - O) \leq -A_{f_z},

    whose intersection is the polygon of the module docstring, exactly.

    Args:
        wrench_cone: (L, 6) :math:`A_O` (:func:`~mc_gym.contact.contact_wrench_cone`).
        point: O [m], the point ``wrench_cone`` is taken at.

    Returns:
        (A, b), (L, 2) and (L,): the COM (x, y) is in equilibrium iff ``A @ c <= b``;
        each row's value ``A @ c - b`` is :math:`A_O w_O`.
    """
    A_O = np.asarray(wrench_cone, dtype=float)
    origin = check_point(point)
    A = np.column_stack([-A_O[:, 4], A_O[:, 3]])
    return A, A @ origin[:2] - A_O[:, 2]


class StaticEquilibriumRegion:
    """The static-equilibrium polygon, computed once, queried as a point-in-polygon test.

    Args:
        patches: contact patches.
        edges: sides of each linearized friction cone.
        inner: inner (True) or outer friction pyramid.
        tol: distance [m] outside the polygon still counted inside.

    Attributes:
        vertices: (K, 2) CCW vertices, as :func:`static_equilibrium_polygon`.
        normals: (K, 2) outward unit normals of the edges, ``normals @ c <= offsets``.
        offsets: (K,) edge offsets [m].
        lp_calls: number of LPs the projection took.
    """

    def __init__(
        self,
        patches: Sequence[ContactPatch],
        edges: int = 4,
        inner: bool = True,
        tol: float = 1e-7,
    ) -> None:
        projection = _Projection(patches, edges, inner)
        self.vertices = _expand(projection)
        self.lp_calls = projection.lp_calls
        self.tol = float(tol)
        if len(self.vertices) >= 3:
            edge = np.roll(self.vertices, -1, axis=0) - self.vertices
            normals = np.column_stack([edge[:, 1], -edge[:, 0]])
            self.normals = normals / np.linalg.norm(normals, axis=1, keepdims=True)
            self.offsets = np.einsum("ij,ij->i", self.normals, self.vertices)
        else:
            self.normals = np.zeros((0, 2))
            self.offsets = np.zeros(0)
        # Plain tuples: on a handful of edges Python beats numpy's call overhead.
        self._edges = [
            (float(n[0]), float(n[1]), float(o) + self.tol)
            for n, o in zip(self.normals, self.offsets, strict=True)
        ]

    @property
    def area(self) -> float:
        """Area of the polygon [m²]."""
        if len(self.vertices) < 3:
            return 0.0
        x, y = self.vertices.T
        return 0.5 * float(np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1)))

    def contains(self, com: np.ndarray | Sequence[float]) -> bool:
        """Whether the COM (x, y[, z]) lies in the region, within ``tol``."""
        if len(self.vertices) < 3:
            return self._contains_degenerate(_check_com(com))
        x, y = com[0], com[1]
        return all(nx * x + ny * y <= o for nx, ny, o in self._edges)

    def _contains_degenerate(self, c: np.ndarray) -> bool:
        if len(self.vertices) == 0:
            return False
        if len(self.vertices) == 1:
            return bool(np.linalg.norm(c - self.vertices[0]) <= self.tol)
        a, b = self.vertices
        s = np.clip((c - a) @ (b - a) / ((b - a) @ (b - a)), 0.0, 1.0)
        return bool(np.linalg.norm(a + s * (b - a) - c) <= self.tol)
