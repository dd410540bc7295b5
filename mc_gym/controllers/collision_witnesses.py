r"""The collision dampers' pairs (§4.2.1, eq. 33-34): which bodies lie within their
influence distance :math:`d_i`, their witness points, and their distance rows.

A damper binds only below :math:`d_i` (eq. 32), so a pair farther apart is left out,
exactly, by two bounds before coal's signed distance (the narrow phase, one functor
per pair: it keeps GJK's guess between calls):

* boxes: each body lies in its local box (centre :math:`c`, half extents :math:`h`),
  which its placement :math:`(R, o)` puts in the world box :math:`R c + o \pm |R|\,h`;
  a pair whose world boxes are farther apart than :math:`d_i` is out;
* coherence: a pair's distance :math:`d_0` from its last narrow phase shrinks at most
  by how far the first body's points have moved in the second body's frame since.
  With the first body's box centre and rotation in that frame, :math:`(c_r, R_r)`,
  its points :math:`c_r + R_r (u - c)`, :math:`\|u - c\| \leq \|h\|`, have moved at
  most :math:`\delta = \|\Delta c_r\| + \|\Delta R_r\|_F \|h\|`, so
  :math:`d \geq d_0 - \delta`, and a pair with :math:`d_0 - \delta \geq d_i` is out.

All joint placements are read from pinocchio at once; a pair of robot bodies gets
its rows from both ends, an environment body has none (:math:`J_{p_2} = 0`).
"""

from __future__ import annotations

from typing import NamedTuple

import coal
import numpy as np
import pinocchio as pin

from mc_gym.contact.spatial import cross_rows
from mc_gym.controllers.control_state import ControlState
from mc_gym.planning.collision_constraints import CollisionConstraints, local_box, world_boxes

__all__ = ["CollisionWitnesses", "PairRows"]

_REQUEST = coal.DistanceRequest()
_REQUEST.enable_signed_distance = True


class PairRows(NamedTuple):
    r"""Distance rows of the pairs within :math:`d_i`: :math:`\partial d / \partial q`
    (K, nv), the drift :math:`n^\top \dot J \dot q` (K,), the distance (K,) and
    :math:`d_i` (K,)."""

    jacobian: np.ndarray
    drift: np.ndarray
    distance: np.ndarray
    influence: np.ndarray


class CollisionWitnesses:
    """Pairs within their influence distance, and their rows of eq. 33-34, over the
    pairs of a :class:`~mc_gym.planning.collision_constraints.CollisionConstraints`
    (its ``activation`` and ``self_activation`` are :math:`d_i`).

    Args:
        pairs: the body pairs.
    """

    def __init__(self, pairs: CollisionConstraints) -> None:
        self.pairs = pairs
        robot, env = pairs.robot_bodies, pairs.env_bodies
        self._joint = np.array([b.joint for b in robot], dtype=int)
        self._rotation = np.array([b.placement.rotation for b in robot]).reshape(-1, 3, 3)
        self._origin = np.array([b.placement.translation for b in robot]).reshape(-1, 3)
        self._center, self._half = pairs.box_center, pairs.box_half
        self._reach = np.linalg.norm(self._half, axis=1)
        # Environment bodies: box centres and rotations (their world boxes: the pairs').
        self._env_rotation = np.array([b.placement.rotation for b in env]).reshape(-1, 3, 3)
        self._env_middle = np.array(
            [b.placement.act(local_box(b.geometry)[0]) for b in env]
        ).reshape(-1, 3)
        self._env_transforms = [
            coal.Transform3s(b.placement.rotation, b.placement.translation) for b in env
        ]
        # One table of pairs: the second index into [robot bodies; environment bodies].
        count = len(robot)
        table = [(i, count + j, False) for i, j in pairs.env_pairs]
        table += [(a, b, True) for a, b in pairs.self_pairs]
        self._first = np.array([p[0] for p in table], dtype=int)
        self._second = np.array([p[1] for p in table], dtype=int)
        self._is_self = np.array([p[2] for p in table], dtype=bool)
        self._influence = np.where(self._is_self, pairs.self_activation, pairs.activation)
        self._squared = self._influence**2
        self._functors: dict[int, coal.ComputeDistance] = {}
        # Each pair at its last narrow phase: d_0 (-inf: none yet) and (c_r, R_r).
        self._last_distance = np.full(len(table), -np.inf)
        self._last_center = np.zeros((len(table), 3))
        self._last_rotation = np.zeros((len(table), 3, 3))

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
        data, model = state.data, state.robot.model
        placements = np.array([M.homogeneous for M in data.oMi])  # (njoints, 4, 4)
        joint_rotation = placements[self._joint, :3, :3]
        joint_origin = placements[self._joint, :3, 3]
        rotation = joint_rotation @ self._rotation
        origin = (joint_rotation @ self._origin[:, :, None])[:, :, 0] + joint_origin
        middle = (rotation @ self._center[:, :, None])[:, :, 0] + origin
        candidates = self._candidates(rotation, middle)
        # Narrow phase, then one entry per witness point (p1 with sign -1, p2 of a robot
        # body with sign +1), a pair's entries one after the other from its start.
        transforms: dict[int, coal.Transform3s] = {}

        def transform(body: int) -> coal.Transform3s:
            if body not in transforms:
                transforms[body] = coal.Transform3s(rotation[body], origin[body])
            return transforms[body]

        robot, count = self.pairs.robot_bodies, len(self._joint)
        starts: list[int] = []
        bodies: list[int] = []
        points, normals, distances, influences = [], [], [], []
        for k in candidates.tolist():
            a, b, is_self = int(self._first[k]), int(self._second[k]), bool(self._is_self[k])
            functor = self._functors.get(k)
            if functor is None:
                other = robot[b] if is_self else self.pairs.env_bodies[b - count]
                functor = coal.ComputeDistance(robot[a].geometry, other.geometry)
                self._functors[k] = functor
            result = coal.DistanceResult()
            other_transform = transform(b) if is_self else self._env_transforms[b - count]
            distance = functor(transform(a), other_transform, _REQUEST, result)
            self._last_distance[k] = distance
            if distance >= self._influence[k]:
                continue
            normal = np.asarray(result.normal)
            starts.append(len(bodies))
            bodies.append(a)
            points.append(result.getNearestPoint1())
            normals.append(-normal)
            if is_self:
                bodies.append(b)
                points.append(result.getNearestPoint2())
                normals.append(normal)
            distances.append(distance)
            influences.append(self._influence[k])
        if not starts:
            empty = np.zeros(0)
            return PairRows(np.zeros((0, state.nv)), empty, empty, empty)
        joints = self._joint[bodies]
        unique, index = np.unique(joints, return_inverse=True)
        unique = unique.tolist()
        local = pin.ReferenceFrame.LOCAL
        J = np.array([pin.getJointJacobian(model, data, j, local) for j in unique])[index]
        V = np.array([data.v[j].vector for j in unique])[index]
        A = np.array([data.a[j].vector for j in unique])[index]
        R = joint_rotation[bodies]
        n = (np.array(normals)[:, None, :] @ R)[:, 0]  # R^T n
        r = ((np.array(points) - joint_origin[bodies])[:, None, :] @ R)[:, 0]
        w = np.hstack([n, cross_rows(r, n)])
        omega = V[:, 3:]
        point_velocity = V[:, :3] + cross_rows(omega, r)
        end_drift = np.einsum("ki,ki->k", w, A) + np.einsum(
            "ki,ki->k", n, cross_rows(omega, point_velocity)
        )
        jacobian = np.add.reduceat((w[:, None, :] @ J)[:, 0], starts)
        drift = np.add.reduceat(end_drift, starts)
        return PairRows(jacobian, drift, np.array(distances), np.array(influences))

    def _candidates(self, rotation: np.ndarray, middle: np.ndarray) -> np.ndarray:
        """Pairs the box and coherence bounds leave for the narrow phase, given the
        robot bodies' box rotations (B, 3, 3) and centres (B, 3); their frames are
        recorded for the next coherence bound."""
        boxes = np.concatenate([world_boxes(rotation, middle, self._half), self.pairs.env_boxes])
        first, second = boxes[self._first], boxes[self._second]
        gap = np.maximum(second[:, :3] - first[:, 3:], first[:, :3] - second[:, 3:])
        np.maximum(gap, 0.0, out=gap)
        near = np.flatnonzero(np.einsum("ij,ij->i", gap, gap) <= self._squared)
        # The first body's box centre and rotation in the second body's box frame.
        rotations = np.concatenate([rotation, self._env_rotation])
        middles = np.concatenate([middle, self._env_middle])
        a, b = self._first[near], self._second[near]
        to_second = rotations[b].transpose(0, 2, 1)
        center = (to_second @ (middles[a] - middles[b])[:, :, None])[:, :, 0]
        relative = to_second @ rotations[a]
        moved = (
            np.linalg.norm(center - self._last_center[near], axis=1)
            + np.linalg.norm(relative - self._last_rotation[near], axis=(1, 2)) * self._reach[a]
        )
        keep = self._last_distance[near] - moved < self._influence[near]
        candidates = near[keep]
        self._last_center[candidates] = center[keep]
        self._last_rotation[candidates] = relative[keep]
        return candidates
