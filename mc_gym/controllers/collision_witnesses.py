r"""The collision dampers' pairs (§4.2.1, eq. 33-34): the bodies within their influence
distance :math:`d_i`, their witness points, and their distance rows with the drift.

The pairs and their exact bounds before coal's narrow phase are the planner's
(:class:`~mc_gym.planning.collision_constraints.CollisionConstraints`, whose
``activation`` and ``self_activation`` are :math:`d_i`); a pair of robot bodies gets its
rows from both ends, an environment body has none (:math:`J_{p_2} = 0`).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from mc_gym.contact.spatial import cross_rows
from mc_gym.controllers.control_state import ControlState
from mc_gym.planning.collision_constraints import CollisionConstraints

__all__ = ["CollisionWitnesses", "PairRows"]


class PairRows(NamedTuple):
    r"""Distance rows of the pairs within :math:`d_i`: :math:`\partial d / \partial q`
    (K, nv), the drift :math:`n^\top \dot J \dot q` (K,), the distance (K,),
    :math:`d_i` (K,) and each pair's row of the pair table (K,)."""

    jacobian: np.ndarray
    drift: np.ndarray
    distance: np.ndarray
    influence: np.ndarray
    pair: np.ndarray


class CollisionWitnesses:
    """Pairs within their influence distance, and their rows of eq. 33-34.

    Args:
        pairs: the body pairs (their ``activation`` and ``self_activation`` are
            :math:`d_i`).
    """

    def __init__(self, pairs: CollisionConstraints) -> None:
        self.pairs = pairs

    def rows(self, state: ControlState) -> PairRows:
        r"""Rows of the pairs within :math:`d_i` at the state (after its kinematics).

        A witness point :math:`p` on the body of joint :math:`j` (placement
        :math:`(R, o)`), with :math:`n` the normal away from it, is taken in the joint
        frame: :math:`n_j = R^\top n`, :math:`r = R^\top (p - o)`, the joint's twist
        :math:`V = (v, \omega)` and drift acceleration :math:`A = (a, \alpha)`. With
        :math:`w = [n_j;\ r \times n_j]`,

        .. math::

            n^\top J_p = w^\top J_j^{\text{local}}, \qquad
            n^\top \dot J_p \dot q = w^\top A + n_j^\top (\omega \times v_p), \quad
            v_p = v + \omega \times r

        (the point's acceleration :math:`a + \alpha \times r + \omega \times v_p`).
        """
        data = state.data
        near = self.pairs.witnesses(data)
        if not len(near.pair):
            empty = np.zeros(0)
            return PairRows(np.zeros((0, state.nv)), empty, empty, empty, empty.astype(int))
        starts, joints, r, n = self.pairs.distance_rows(data, near)
        unique, index = np.unique(joints, return_inverse=True)
        V = np.array([data.v[j].vector for j in unique.tolist()])[index]
        A = np.array([data.a[j].vector for j in unique.tolist()])[index]
        w = np.hstack([n, cross_rows(r, n)])
        omega = V[:, 3:]
        point_velocity = V[:, :3] + cross_rows(omega, r)
        end_drift = np.einsum("ki,ki->k", w, A) + np.einsum(
            "ki,ki->k", n, cross_rows(omega, point_velocity)
        )
        jacobian = self.pairs.distance_jacobian(data, near)
        drift = np.add.reduceat(end_drift, starts)
        return PairRows(
            jacobian, drift, near.distance, self.pairs.activations[near.pair], near.pair
        )
