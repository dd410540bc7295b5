r"""Coulomb friction cones at a point contact (chapter §2.1, eq. 1-5 and 20).

A contact force :math:`f` with normal :math:`n` (unit, pointing from the environment
to the robot) and friction coefficient :math:`\mu` sticks when it lies in the cone

.. math::

    f \cdot n > 0, \qquad \| f - (f \cdot n) n \|_2 \leq \mu \, (f \cdot n)
    \qquad \text{(eq. 1)}

The linearized cones replace the circular section by a regular polygon
:math:`\mathcal{P}_n` (eq. 2). The *inner* polygon is inscribed in the circle of
radius :math:`\mu`: its vertices at angles :math:`\theta_k = \pi/n + 2\pi k/n` give,
for :math:`n = 4`, the rays :math:`n \pm \frac{\mu}{\sqrt 2} t \pm \frac{\mu}{\sqrt 2} b`
of eq. 20 and the faces :math:`|f \cdot t|, |f \cdot b| \leq \frac{\mu}{\sqrt 2} f \cdot n`
(eq. 4-5 with :math:`\tilde\mu = \mu/\sqrt 2`). The *outer* polygon circumscribes the
circle (vertex radius :math:`\mu / \cos(\pi/n)`, apothem :math:`\mu`): for
:math:`n = 4`, eq. 4-5 with :math:`\tilde\mu = \mu`.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from mc_gym.contact.validation import edge_count, positive, unit_normal
from mc_gym.exceptions import InvalidPatchError

__all__ = [
    "friction_cone_face",
    "friction_cone_span",
    "in_friction_cone",
    "tangent_basis",
]


def tangent_basis(normal: ArrayLike, tangent: ArrayLike | None = None) -> np.ndarray:
    """Direct orthonormal contact frame :math:`(t, b, n)` as the columns of a rotation.

    Args:
        normal: contact normal (normalised here).
        tangent: optional direction for :math:`t`; it is projected onto the contact
            plane. By default :math:`t` is the world axis least aligned with the
            normal, projected.

    Returns:
        (3, 3) rotation matrix with columns t, b, n.
    """
    n = unit_normal(normal)
    if tangent is None:
        axis = np.zeros(3)
        axis[int(np.argmin(np.abs(n)))] = 1.0
    else:
        axis = np.asarray(tangent, dtype=float)
    t = axis - (axis @ n) * n
    norm = float(np.linalg.norm(t))
    if norm < 1e-9:
        raise InvalidPatchError(f"tangent must not be parallel to the normal, got {axis}")
    t /= norm
    return np.column_stack([t, np.cross(n, t), n])


def in_friction_cone(force: ArrayLike, normal: ArrayLike, mu: float, tol: float = 0.0) -> bool:
    r"""Whether a force lies in the circular Coulomb cone (eq. 1).

    Args:
        force: contact force [N] exerted by the environment on the robot.
        normal: contact normal, pointing towards the robot.
        mu: static friction coefficient.
        tol: slack [N] allowed on the tangential inequality.

    Returns:
        True when :math:`f \cdot n > 0` and :math:`\|f_t\| \leq \mu f \cdot n + tol`.
    """
    f = np.asarray(force, dtype=float)
    n = unit_normal(normal)
    mu = positive(mu, "mu")
    pressure = float(f @ n)
    shear = float(np.linalg.norm(f - pressure * n))
    return pressure > 0.0 and shear <= mu * pressure + tol


def _polygon_radius(mu: float, edges: int, inner: bool) -> float:
    return mu if inner else mu / np.cos(np.pi / edges)


def friction_cone_span(
    normal: ArrayLike,
    mu: float,
    edges: int = 4,
    inner: bool = True,
    tangent: ArrayLike | None = None,
) -> np.ndarray:
    r"""Rays of the linearized friction cone (V-representation, eq. 20).

    .. math::

        u_k = n + r \, (\cos\theta_k \, t + \sin\theta_k \, b), \quad
        \theta_k = \frac{\pi}{n_e} + \frac{2\pi k}{n_e}, \quad
        r = \mu \ \text{(inner)} \ \text{or} \ \frac{\mu}{\cos(\pi/n_e)} \ \text{(outer)}

    Args:
        normal: contact normal.
        mu: friction coefficient.
        edges: number of sides :math:`n_e` of the section polygon.
        inner: inscribed (True) or circumscribed (False) polygon.
        tangent: direction of :math:`t` (see :func:`tangent_basis`).

    Returns:
        (3, edges) array whose columns generate the cone.
    """
    mu, edges = positive(mu, "mu"), edge_count(edges)
    t, b, n = tangent_basis(normal, tangent).T
    theta = np.pi / edges + 2.0 * np.pi * np.arange(edges) / edges
    r = _polygon_radius(mu, edges, inner)
    return n[:, None] + r * (np.outer(t, np.cos(theta)) + np.outer(b, np.sin(theta)))


def friction_cone_face(
    normal: ArrayLike,
    mu: float,
    edges: int = 4,
    inner: bool = True,
    tangent: ArrayLike | None = None,
) -> np.ndarray:
    r"""Faces of the linearized friction cone (H-representation, eq. 2-5).

    Face :math:`k` has its outward normal at angle :math:`\phi_k = 2\pi (k + 1) / n_e` in
    the tangent plane, at the apothem :math:`r \cos(\pi / n_e)` of the section polygon:

    .. math::

        (\cos\phi_k \, t + \sin\phi_k \, b) \cdot f - r \cos(\pi / n_e) \, n \cdot f \leq 0

    Together the faces imply :math:`n \cdot f \geq 0` (eq. 3).

    Args:
        normal: contact normal.
        mu: friction coefficient.
        edges: number of sides of the section polygon.
        inner: inscribed (True) or circumscribed (False) polygon.
        tangent: direction of :math:`t` (see :func:`tangent_basis`).

    Returns:
        (edges, 3) matrix F with ``F @ f <= 0`` exactly on the cone of
        :func:`friction_cone_span` with the same arguments.
    """
    mu, edges = positive(mu, "mu"), edge_count(edges)
    t, b, n = tangent_basis(normal, tangent).T
    phi = 2.0 * np.pi * (np.arange(edges) + 1) / edges
    apothem = _polygon_radius(mu, edges, inner) * np.cos(np.pi / edges)
    return np.outer(np.cos(phi), t) + np.outer(np.sin(phi), b) - apothem * n[None, :]
