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

from typing import NamedTuple

import numpy as np
import pinocchio as pin

from mc_gym.contact.spatial import cross_rows
from mc_gym.controllers.control_state import Constraint, ControlState
from mc_gym.planning.collision_constraints import CollisionConstraints

__all__ = ["CollisionDamper", "PairRows"]

_CREEP = 2e-3  # [m/s] approach speed always allowed (numerical drift of held bodies)


class PairRows(NamedTuple):
    r"""Distance rows of the active pairs: :math:`\partial d / \partial q` (K, nv), the
    drift :math:`n^\top \dot J \dot q` (K,), the distance (K,) and :math:`d_i` (K,)."""

    jacobian: np.ndarray
    drift: np.ndarray
    distance: np.ndarray
    influence: np.ndarray


class CollisionDamper:
    r"""Dampers for every pair within its influence distance (eq. 32-34).

    The narrow phase (coal distances, witness points) runs every ``refresh`` ticks; in
    between, each pair keeps its rows and its distance is carried forward with its
    rate, :math:`d \leftarrow d + \dot d \, \bar t` (second order in the motion over a
    few milliseconds).

    Args:
        pairs: the body pairs and their broad phase (their ``activation`` and
            ``self_activation`` are :math:`d_i`).
        period: :math:`\bar t` [s].
        security: :math:`d_s` [m].
        damping: :math:`\xi` [m/s].
        deceleration: :math:`a` [m/s²].
        refresh: ticks between two narrow phases.
    """

    def __init__(
        self,
        pairs: CollisionConstraints,
        period: float,
        security: float = 0.005,
        damping: float = 0.5,
        deceleration: float = 10.0,
        refresh: int = 1,
    ) -> None:
        self.pairs, self.period, self.security = pairs, period, security
        self.damping, self.deceleration, self.refresh = damping, deceleration, max(1, refresh)
        self._rows: PairRows | None = None
        self._age = 0

    def rows(self, state: ControlState) -> Constraint:
        r""":math:`G \ddot q \leq h` at the state."""
        if self._rows is None or self._age >= self.refresh:
            self._rows, self._age = pair_rows(state, self.pairs), 0
        else:
            rows = self._rows
            carried = rows.distance + self.period * (rows.jacobian @ state.v)
            self._rows = rows._replace(distance=carried)
        self._age += 1
        jacobian, drift, distance, influence = self._rows
        margin = np.maximum(distance - self.security, 0.0)
        allowed = np.maximum(
            self.damping * margin / (influence - self.security),
            np.sqrt(2.0 * self.deceleration * margin),
        )
        rate = jacobian @ state.v
        # A pair already approaching faster than allowed brakes at a, not at once; and
        # a creep of a few mm/s is let through: pairs that contacts hold still (a foot
        # on its step by the next riser) read such rates from numerical drift alone.
        allowed = np.maximum(allowed, -rate - self.deceleration * self.period)
        allowed = np.maximum(allowed, _CREEP)
        # -(t dd/dq) qdd <= d_dot + t drift + allowed
        return Constraint(-self.period * jacobian, rate + self.period * drift + allowed)


def pair_rows(state: ControlState, pairs: CollisionConstraints) -> PairRows:
    r"""Narrow phase and rows of eq. 33-34 for the pairs within their influence distance.

    A witness point :math:`p` on the body of joint :math:`j` (placement :math:`(R, o)`),
    with :math:`n` the normal away from it, is taken in the joint frame:
    :math:`n_j = R^\top n`, :math:`r = R^\top (p - o)`, the joint's twist :math:`V = (v, \omega)`
    and drift acceleration :math:`A = (a, \alpha)`. With :math:`w = [n_j;\ r \times n_j]`,

    .. math::

        n^\top J_p = w^\top J_j^{\text{local}}, \qquad
        n^\top \dot J_p \dot q = w^\top A + n_j^\top (\omega \times v_p), \quad
        v_p = v + \omega \times r

    (the point's acceleration :math:`a + \alpha \times r + \omega \times v_p`).
    """
    witnesses = pairs.witnesses(state.data)
    if not witnesses:
        empty = np.zeros(0)
        return PairRows(np.zeros((0, state.nv)), empty, empty, empty)
    # One entry per witness point (p1 with sign -1, p2 of a robot piece with sign +1),
    # a pair's entries one after the other from its start.
    starts: list[int] = []
    joints: list[int] = []
    points, normals = [], []
    for first, second, is_self, _, result in witnesses:
        normal = np.asarray(result.normal)
        starts.append(len(joints))
        joints.append(pairs.robot_bodies[first].joint)
        points.append(result.getNearestPoint1())
        normals.append(-normal)
        if is_self:
            joints.append(pairs.robot_bodies[second].joint)
            points.append(result.getNearestPoint2())
            normals.append(normal)
    data, model = state.data, state.robot.model
    unique = sorted(set(joints))
    index = np.searchsorted(unique, joints)
    placements = [data.oMi[j] for j in unique]
    R = np.array([placement.rotation for placement in placements])[index]
    origin = np.array([placement.translation for placement in placements])[index]
    V = np.array([data.v[j].vector for j in unique])[index]
    A = np.array([data.a[j].vector for j in unique])[index]
    local = pin.ReferenceFrame.LOCAL
    J = np.array([pin.getJointJacobian(model, data, j, local) for j in unique])[index]
    n = np.einsum("kji,kj->ki", R, np.array(normals))
    r = np.einsum("kji,kj->ki", R, np.array(points) - origin)
    w = np.hstack([n, cross_rows(r, n)])
    omega = V[:, 3:]
    point_velocity = V[:, :3] + cross_rows(omega, r)
    end_drift = np.einsum("ki,ki->k", w, A) + np.einsum(
        "ki,ki->k", n, cross_rows(omega, point_velocity)
    )
    jacobian = np.add.reduceat(np.einsum("ki,kin->kn", w, J), starts)
    drift = np.add.reduceat(end_drift, starts)
    distance = np.array([witness[3] for witness in witnesses])
    influence = np.array(
        [pairs.self_activation if witness[2] else pairs.activation for witness in witnesses]
    )
    return PairRows(jacobian, drift, distance, influence)
