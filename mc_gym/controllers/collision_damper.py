r"""Collision avoidance by velocity dampers (§4.2.1, eq. 32-34, Fig. 12).

For a pair of bodies at distance :math:`d < d_i` (coal, witness points :math:`p_1, p_2`,
unit normal :math:`n` from the first to the second),

.. math::

    \dot d = n^\top (\dot p_2 - \dot p_1), \qquad
    \ddot d \approx n^\top (J_{p_2} \ddot q + \dot J_{p_2} \dot q - J_{p_1} \ddot q - \dot J_{p_1} \dot q)

(eq. 33-34), and the distance one control period ahead may shrink no faster than

.. math::

    \dot d + \bar t \ddot d \geq -\max\Big(\xi \frac{(d - d_s)^+}{d_i - d_s},\
    \sqrt{2 a (d - d_s)^+}\Big).

The first term is eq. 32 (printed in the chapter without its minus sign; with it,
:math:`d \to d_s` makes the allowed approach speed vanish, as Fig. 12 describes).
The second, the speed from which the pair can still stop before :math:`d_s` at a
deceleration :math:`a`, lets a pair enter the influence zone at speed and brake in
time. A pair that approaches faster than allowed anyway (the simulator is not the
model) is asked to brake at :math:`a`, not within one period: the bound is relaxed
to :math:`\dot d + \bar t \ddot d \geq \dot d + a \bar t`, which keeps the QP
feasible. An environment body has :math:`J_{p_2} = 0`.
"""

from __future__ import annotations

import numpy as np

from mc_gym.controllers.control_state import ControlState
from mc_gym.controllers.joint_limit_damper import Constraint
from mc_gym.planning.collision_constraints import CollisionConstraints

__all__ = ["collision_rows"]


def collision_rows(
    state: ControlState,
    pairs: CollisionConstraints,
    period: float,
    security: float = 0.005,
    damping: float = 0.5,
    deceleration: float = 10.0,
) -> Constraint:
    """Dampers for every pair within ``pairs.activation`` (:math:`d_i`) of each other.

    Args:
        state: robot state (joint Jacobians and drift accelerations computed).
        pairs: the body pairs and their broad phase (its ``activation`` and
            ``self_activation`` are :math:`d_i`).
        period: :math:`\\bar t` [s].
        security: :math:`d_s` [m].
        damping: :math:`\\xi` [m/s].
        deceleration: :math:`a` [m/s²].
    """
    witnesses = pairs.witnesses(state.data)
    if not witnesses:
        return Constraint(np.zeros((0, state.nv)), np.zeros(0))
    # One entry per witness point (p1 with sign -1, p2 of a robot piece with sign +1).
    rows, joints, points, normals = [], [], [], []
    for row, (first, second, is_self, _, result) in enumerate(witnesses):
        normal = np.asarray(result.normal)
        rows.append(row)
        joints.append(pairs.robot_bodies[first].joint)
        points.append(result.getNearestPoint1())
        normals.append(-normal)
        if is_self:
            rows.append(row)
            joints.append(pairs.robot_bodies[second].joint)
            points.append(result.getNearestPoint2())
            normals.append(normal)
    n, p = np.array(normals), np.array(points)
    data = state.data
    unique = sorted(set(joints))
    index = np.searchsorted(unique, joints)
    R = np.array([data.oMi[j].rotation for j in unique])[index]
    origin = np.array([data.oMi[j].translation for j in unique])[index]
    twist = np.einsum("kij,kj->ki", R, np.array([data.v[j].linear for j in unique])[index])
    omega = np.einsum("kij,kj->ki", R, np.array([data.v[j].angular for j in unique])[index])
    accel = np.einsum("kij,kj->ki", R, np.array([data.a[j].linear for j in unique])[index])
    alpha = np.einsum("kij,kj->ki", R, np.array([data.a[j].angular for j in unique])[index])
    r = p - origin
    # n^T J_p = [n; r x n]^T J for the joint's world-aligned Jacobian J at its origin.
    J = np.array([state.joint_jacobian(j) for j in unique])[index]
    end_rows = np.einsum("ki,kin->kn", np.hstack([n, _cross(r, n)]), J)
    # n^T (a_o + alpha x r + omega x (v_o + omega x r)): the drift n^T dJ_p v.
    end_drift = np.einsum(
        "ki,ki->k", n, accel + _cross(alpha, r) + _cross(omega, twist + _cross(omega, r))
    )
    jacobian = np.zeros((len(witnesses), state.nv))
    np.add.at(jacobian, rows, end_rows)
    drift = np.zeros(len(witnesses))
    np.add.at(drift, rows, end_drift)
    distance = np.array([w[3] for w in witnesses])
    influence = np.array([pairs.self_activation if w[2] else pairs.activation for w in witnesses])
    # -(t dd/dq) qdd <= d_dot + t drift + xi (d - ds) / (di - ds)
    margin = np.maximum(distance - security, 0.0)
    allowed = np.maximum(
        damping * margin / (influence - security), np.sqrt(2.0 * deceleration * margin)
    )
    rate = jacobian @ state.v
    # A pair already approaching faster than allowed is asked to brake at a, not at once.
    allowed = np.maximum(allowed, -rate - deceleration * period)
    return Constraint(-period * jacobian, rate + period * drift + allowed)


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Row-wise cross products of (K, 3) arrays (np.cross's axis handling costs more
    than the arithmetic on a few rows)."""
    return np.column_stack(
        [
            a[:, 1] * b[:, 2] - a[:, 2] * b[:, 1],
            a[:, 2] * b[:, 0] - a[:, 0] * b[:, 2],
            a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0],
        ]
    )
