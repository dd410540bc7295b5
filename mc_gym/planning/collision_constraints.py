r"""Collision avoidance of the IK-and-statics problem (§3.2, constraint 5).

Between a robot convex piece and an environment body (a surface's slab or an
obstacle), or two robot pieces on non-adjacent links, coal gives the signed distance
:math:`d` with witness points :math:`p_1, p_2` and the unit normal :math:`n` from the
first body to the second. The constraint and its Jacobian are

.. math::

    d(q) \geq d_{\min}, \qquad \frac{\partial d}{\partial q} = n^\top (J_{p_2} - J_{p_1}),

with :math:`J_p` the world-aligned Jacobian of the witness point, fixed on its body
(zero for the environment). Excluded, as in the chapter: each body carrying a contact
with the surface it touches (with the link before it, whose convex hull reaches the
contact plane: a wrist behind a palm); pairs of robot pieces on one limb (one
unbranched chain: a leg, an arm, the waist), which joint limits hold apart; and pairs
that already touch in the robot's standing posture (neighbours whose meshes overlap
by design). Pairs whose
world bounding boxes are farther apart than ``activation`` are skipped, and so are
pairs whose oriented boxes are (:func:`_oriented_gaps`, a lower bound of the distance;
for a robot piece and a scene body, beyond a guard above GJK's tolerance, so that only
pairs the narrow phase would find out of range are skipped). The scene's bodies are
built once per scene.
"""

from __future__ import annotations

import weakref
from collections.abc import Sequence
from dataclasses import dataclass
from functools import lru_cache

import coal
import numpy as np
import pinocchio as pin

from mc_gym.contact.spatial import cross_rows
from mc_gym.robots import Robot
from mc_gym.scenes import Scene
from mc_gym.stance import Contact

__all__ = ["CollisionConstraints", "local_box", "world_boxes"]


@dataclass(frozen=True)
class _Body:
    name: str
    geometry: coal.CollisionGeometry
    joint: int  # 0 for the environment
    placement: pin.SE3  # in the joint frame (world frame for the environment)


_REQUEST = coal.DistanceRequest()
_REQUEST.enable_signed_distance = True
# [m] a box gap must exceed the activation by this much to skip a pair: far above GJK's
# distance tolerance, so that no pair the narrow phase would keep is skipped.
_GAP_GUARD = 1e-4


def _distance(a: _Body, Ta: pin.SE3, b: _Body, Tb: pin.SE3) -> float:
    """Signed distance between two placed bodies [m]."""
    result = coal.DistanceResult()
    distance = coal.distance(
        a.geometry,
        coal.Transform3s(Ta.rotation, Ta.translation),
        b.geometry,
        coal.Transform3s(Tb.rotation, Tb.translation),
        _REQUEST,
        result,
    )
    return float(distance)


def _robot_bodies(robot: Robot) -> list[_Body]:
    return [
        _Body(g.name, g.geometry, g.parentJoint, g.placement)
        for g in robot.collision_model.geometryObjects
    ]


def _limbs(model: pin.Model) -> list[int]:
    """Limb of every joint: the first joint of its unbranched chain (legs, arms, waist)."""
    children = [0] * model.njoints
    for joint in range(1, model.njoints):
        children[model.parents[joint]] += 1
    limb = list(range(model.njoints))
    for joint in range(1, model.njoints):
        parent = model.parents[joint]
        if parent > 0 and children[parent] == 1:
            limb[joint] = limb[parent]
    return limb


@lru_cache(maxsize=8)
def _self_pairs(robot: Robot) -> list[tuple[int, int]]:
    """Pairs of pieces that may collide: on different limbs (links of one unbranched
    chain are held apart by their joint limits), not on adjacent links (a joint's
    range keeps its two links apart: the torso and a shoulder), and apart (> 5 mm) in
    the standing posture (meshes of neighbours overlap by design)."""
    bodies = _robot_bodies(robot)
    limb = _limbs(robot.model)
    data = robot.model.createData()
    pin.forwardKinematics(robot.model, data, robot.q_home)
    placed = [data.oMi[b.joint] * b.placement for b in bodies]
    parents = robot.model.parents

    def adjacent(a: int, b: int) -> bool:  # one joint moves the other's link directly
        return a == b or parents[a] == b or parents[b] == a

    return [
        (i, j)
        for i in range(len(bodies))
        for j in range(i + 1, len(bodies))
        if limb[bodies[i].joint] != limb[bodies[j].joint]
        and not adjacent(bodies[i].joint, bodies[j].joint)
        and _distance(bodies[i], placed[i], bodies[j], placed[j]) > 5e-3
    ]


def local_box(geometry: coal.CollisionGeometry) -> tuple[np.ndarray, np.ndarray]:
    """Centre and half extents of a geometry's local bounding box."""
    geometry.computeLocalAABB()
    low, high = np.asarray(geometry.aabb_local.min_), np.asarray(geometry.aabb_local.max_)
    return 0.5 * (low + high), 0.5 * (high - low)


def world_boxes(rotation: np.ndarray, middle: np.ndarray, half: np.ndarray) -> np.ndarray:
    r"""World AABBs ``[low; high]`` (N, 6) of oriented boxes (rotations (N, 3, 3), world
    centres (N, 3), half extents (N, 3)): :math:`m \pm |R|\,h`, exactly the bounds of
    the rotated corners."""
    reach = np.einsum("nij,nj->ni", np.abs(rotation), half)
    return np.hstack([middle - reach, middle + reach])


def _oriented_gaps(
    rotation_a: np.ndarray,
    center_a: np.ndarray,
    half_a: np.ndarray,
    rotation_b: np.ndarray,
    center_b: np.ndarray,
    half_b: np.ndarray,
) -> np.ndarray:
    r"""A lower bound [m] of the distance between oriented boxes, pair by pair (K,).

    Boxes :math:`(R, m, h)`: rotation, world centre, half extents. On a face axis
    :math:`u` of either box the two boxes project to intervals
    :math:`u^\top m \pm |u^\top R|\,h`; the gap between the intervals,
    :math:`|u^\top (m_b - m_a)| - |u^\top R_a| h_a - |u^\top R_b| h_b`, bounds the
    distance from below (it is the separating-axis test's measure on six of its axes).
    """
    relative = np.einsum("kji,kjl->kil", rotation_a, rotation_b)  # R_a^T R_b
    offset_a = np.einsum("kji,kj->ki", rotation_a, center_b - center_a)  # in A's axes
    offset_b = np.einsum("kji,kj->ki", relative, offset_a)  # in B's axes
    gap_a = np.abs(offset_a) - half_a - np.einsum("kij,kj->ki", np.abs(relative), half_b)
    gap_b = np.abs(offset_b) - half_b - np.einsum("kji,kj->ki", np.abs(relative), half_a)
    return np.maximum(gap_a.max(axis=1), gap_b.max(axis=1))


def _boxes_near(boxes_a: np.ndarray, boxes_b: np.ndarray, distance: float) -> np.ndarray:
    """Whether axis-aligned boxes (rows ``[low; high]``, (N, 6)) are within ``distance``
    of each other, row by row (squared gaps: no square roots)."""
    gap = np.maximum(boxes_a[:, :3] - boxes_b[:, 3:], boxes_b[:, :3] - boxes_a[:, 3:])
    np.maximum(gap, 0.0, out=gap)
    return np.einsum("ij,ij->i", gap, gap) <= distance * distance


_ENVIRONMENTS: weakref.WeakKeyDictionary[Scene, list[_Body]] = weakref.WeakKeyDictionary()


def _environment(scene: Scene) -> list[_Body]:
    """The scene's bodies: a convex slab under each surface, the obstacles (built once
    per scene: the slabs' hulls cost ~2 ms, as much as a short IK solve)."""
    if scene not in _ENVIRONMENTS:
        _ENVIRONMENTS[scene] = _build_environment(scene)
    return _ENVIRONMENTS[scene]


def _build_environment(scene: Scene) -> list[_Body]:
    bodies = []
    for surface in scene.surfaces.values():
        slab = np.vstack([surface.vertices, surface.vertices - surface.thickness * surface.normal])
        center = slab.mean(axis=0)
        points = coal.StdVec_Vec3s()
        for point in slab - center:
            points.append(point)
        convex = coal.Convex.convexHull(points, False, None)
        bodies.append(_Body(surface.name, convex, 0, pin.SE3(np.eye(3), center)))
    for box in scene.obstacles:
        geometry = coal.Box(*(2 * box.half_extents))
        bodies.append(_Body(box.name, geometry, 0, pin.SE3(box.rotation, box.center)))
    return bodies


class CollisionConstraints:
    r"""Distance constraints for one set of contacts.

    Args:
        robot: the robot (its convex collision model).
        scene: the scene (surface slabs and obstacles).
        contacts: the contacts; each robot surface's link may touch its surface.
        margin: :math:`d_{\min}` [m].
        activation: pairs farther apart than this (bounding boxes, then distances) are
            ignored [m].
        self_activation: the same for pairs of robot pieces (default: ``activation``).
        self_collisions: also keep robot pieces apart (off for a frozen posture).
        held: robot surfaces whose links a controller holds fixed (6-D contacts): their
            links keep no distance to the scene, which cannot change while they are
            held (a sole on a tread next to the landing's slab).
    """

    def __init__(
        self,
        robot: Robot,
        scene: Scene,
        contacts: list[Contact],
        margin: float = 0.0,
        activation: float = 0.02,
        self_collisions: bool = True,
        self_activation: float | None = None,
        held: Sequence[str] = (),
    ) -> None:
        self.model, self.margin, self.activation = robot.model, margin, activation
        self.self_activation = activation if self_activation is None else self_activation
        self.robot_bodies = _robot_bodies(robot)
        self.env_bodies = _environment(scene)
        touching = set()
        for contact in contacts:
            frame = robot.model.frames[
                robot.model.getFrameId(robot.surfaces[contact.robot_surface].frame)
            ]
            # The contact link and the one before it (a wrist behind a palm, an ankle
            # above a sole) touch the surface by design, convex hulls being larger.
            for joint in (frame.parentJoint, robot.model.parents[frame.parentJoint]):
                touching.add((joint, contact.env_surface))
        fixed = {robot.surface_joints[name] for name in held}
        self.env_pairs = [
            (i, j)
            for i, rb in enumerate(self.robot_bodies)
            for j, eb in enumerate(self.env_bodies)
            if (rb.joint, eb.name) not in touching and rb.joint not in fixed
        ]
        self.self_pairs = _self_pairs(robot) if self_collisions else []
        self._env = np.array(self.env_pairs, dtype=int).reshape(-1, 2)
        self._self = np.array(self.self_pairs, dtype=int).reshape(-1, 2)
        boxes = [local_box(b.geometry) for b in self.robot_bodies]
        # Each robot body's local box (centre, half extents) in its geometry's frame.
        self.box_center = np.array([c for c, _ in boxes]).reshape(-1, 3)
        self.box_half = np.array([h for _, h in boxes]).reshape(-1, 3)
        env = [(b.placement, *local_box(b.geometry)) for b in self.env_bodies]
        # The scene's bodies' oriented boxes: rotations, world centres, half extents.
        self.env_rotation = np.array([M.rotation for M, _, _ in env]).reshape(-1, 3, 3)
        self.env_middle = np.array([M.act(c) for M, c, _ in env]).reshape(-1, 3)
        self.env_half = np.array([h for _, _, h in env]).reshape(-1, 3)
        self.env_boxes = world_boxes(  # (E, 6) world AABBs [low; high] of the scene's bodies
            self.env_rotation, self.env_middle, self.env_half
        )
        self._functors: dict[tuple[int, int, bool], coal.ComputeDistance] = {}
        self._env_transforms = [
            coal.Transform3s(b.placement.rotation, b.placement.translation) for b in self.env_bodies
        ]

    def evaluate(self, data: pin.Data, with_jacobians: bool) -> tuple[np.ndarray, np.ndarray]:
        r"""``g + G dq <= 0`` for the active pairs, after kinematics and joint Jacobians.

        Returns:
            (g, G) with :math:`g = d_{\min} - d` and :math:`G = -\partial d / \partial q`,
            for the pairs closer than ``activation``.
        """
        placements = self._placements(data)
        pairs = self.active_pairs(data, placements)
        g, results = self._distances(pairs, placements)
        near = np.flatnonzero(g > self.margin - self._activations(pairs))
        if not with_jacobians:
            return g[near], np.zeros((0, self.model.nv))
        G = self._jacobians(data, [pairs[k] for k in near], [results[k] for k in near])
        return g[near], G

    def witnesses(self, data: pin.Data) -> list[tuple[int, int, bool, float, coal.DistanceResult]]:
        """Pairs closer than ``activation`` (after kinematics): (robot piece, other piece,
        other is a robot piece, distance [m], coal's result with witness points and the
        normal from the first to the second)."""
        placements = self._placements(data)
        pairs = self.active_pairs(data, placements)
        g, results = self._distances(pairs, placements)
        return [
            (*pairs[k], self.margin - float(g[k]), results[k])
            for k in np.flatnonzero(g > self.margin - self._activations(pairs))
        ]

    def _activations(self, pairs: list[tuple[int, int, bool]]) -> np.ndarray:
        return np.array([self.self_activation if p[2] else self.activation for p in pairs])

    def _placements(self, data: pin.Data) -> list[pin.SE3]:
        return [data.oMi[b.joint] * b.placement for b in self.robot_bodies]

    def active_pairs(
        self, data: pin.Data, placements: list[pin.SE3] | None = None
    ) -> list[tuple[int, int, bool]]:
        """Pairs (robot body, other body, other is a robot body) whose world AABBs, then
        oriented boxes, are within ``activation`` of each other (broad phase, vectorised)."""
        placements = placements or self._placements(data)
        rotations = np.array([T.rotation for T in placements])
        translations = np.array([T.translation for T in placements])
        middle = np.einsum("bij,bj->bi", rotations, self.box_center) + translations
        boxes = world_boxes(rotations, middle, self.box_half)
        i, j = self._env.T
        env_near = _boxes_near(boxes[i], self.env_boxes[j], self.activation)
        # Then by the oriented boxes, with a guard above GJK's tolerance: a pair dropped
        # here is one whose distance the narrow phase would find beyond ``activation``.
        i, j = i[env_near], j[env_near]
        gaps = _oriented_gaps(
            rotations[i], middle[i], self.box_half[i],
            self.env_rotation[j], self.env_middle[j], self.env_half[j],
        )  # fmt: skip
        env_near = gaps <= self.activation + _GAP_GUARD
        a, b = self._self.T
        self_near = _boxes_near(boxes[a], boxes[b], self.self_activation)
        # Self pairs, whose world boxes overlap loosely around the torso, also by the
        # bodies' oriented boxes (most of them are farther apart than those say).
        a, b = a[self_near], b[self_near]
        gaps = _oriented_gaps(
            rotations[a], middle[a], self.box_half[a],
            rotations[b], middle[b], self.box_half[b],
        )  # fmt: skip
        self_near = gaps <= self.self_activation
        active = [(int(i[k]), int(j[k]), False) for k in np.flatnonzero(env_near)]
        active += [(int(a[k]), int(b[k]), True) for k in np.flatnonzero(self_near)]
        return active

    def evaluate_pairs(
        self, data: pin.Data, pairs: list[tuple[int, int, bool]], with_jacobians: bool
    ) -> tuple[np.ndarray, np.ndarray]:
        """Narrow phase on given pairs: one row per pair (see :meth:`evaluate`)."""
        g, results = self._distances(pairs, self._placements(data))
        if not with_jacobians:
            return g, np.zeros((0, self.model.nv))
        return g, self._jacobians(data, pairs, results)

    def _distances(
        self, pairs: list[tuple[int, int, bool]], placements: list[pin.SE3]
    ) -> tuple[np.ndarray, list[coal.DistanceResult]]:
        r""":math:`d_{\min} - d` per pair, and coal's results (witness points, normal)."""
        transforms: dict[int, coal.Transform3s] = {}

        def transform(index: int) -> coal.Transform3s:
            if index not in transforms:
                T = placements[index]
                transforms[index] = coal.Transform3s(T.rotation, T.translation)
            return transforms[index]

        values, results = np.empty(len(pairs)), []
        for k, (first, second, is_self) in enumerate(pairs):
            functor = self._functors.get((first, second, is_self))
            if functor is None:  # one per pair: it keeps GJK's guess between calls
                other = self.robot_bodies[second] if is_self else self.env_bodies[second]
                functor = coal.ComputeDistance(self.robot_bodies[first].geometry, other.geometry)
                self._functors[(first, second, is_self)] = functor
            result = coal.DistanceResult()
            Tb = transform(second) if is_self else self._env_transforms[second]
            values[k] = self.margin - functor(transform(first), Tb, _REQUEST, result)
            results.append(result)
        return values, results

    def _jacobians(
        self,
        data: pin.Data,
        pairs: list[tuple[int, int, bool]],
        results: list[coal.DistanceResult],
    ) -> np.ndarray:
        r"""Rows :math:`n^\top (J_{p_1} - J_{p_2})`, with
        :math:`n^\top J_p = [n;\ (p - o) \times n]^\top J` for the joint's world-aligned
        Jacobian :math:`J` at its origin :math:`o`."""
        frame = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
        rows, joints, points, normals, signs = [], [], [], [], []
        for k, ((first, second, is_self), result) in enumerate(zip(pairs, results, strict=True)):
            ends = [(self.robot_bodies[first].joint, result.getNearestPoint1(), 1.0)]
            if is_self:
                ends.append((self.robot_bodies[second].joint, result.getNearestPoint2(), -1.0))
            for joint, point, sign in ends:
                rows.append(k)
                joints.append(joint)
                points.append(point - data.oMi[joint].translation)
                normals.append(result.normal)
                signs.append(sign)
        G = np.zeros((len(pairs), self.model.nv))
        if not rows:
            return G
        normal = np.array(normals)
        # Each end's row [n; (p - o) × n]ᵀ J, signed, summed into its pair's row.
        twist = np.hstack([normal, cross_rows(np.array(points), normal)]) * np.array(signs)[:, None]
        jacobians = {j: pin.getJointJacobian(self.model, data, j, frame) for j in set(joints)}
        for row, joint, w in zip(rows, joints, twist, strict=True):
            G[row] += w @ jacobians[joint]
        return G
