r"""Collision avoidance of the IK-and-statics problem (§3.2, constraint 5).

Between a robot convex piece and an environment body (a surface's slab or an
obstacle), or two robot pieces on non-adjacent links, coal gives the signed distance
:math:`d` with witness points :math:`p_1, p_2` and the unit normal :math:`n` from the
first body to the second. The constraint and its Jacobian are

.. math::

    d(q) \geq d_{\min}, \qquad \frac{\partial d}{\partial q} = n^\top (J_{p_2} - J_{p_1}),

with :math:`J_p` the world-aligned Jacobian of the witness point, fixed on its body
(zero for the environment). Excluded, as in the chapter: each contact's pad (the
piece that makes it: :func:`~mc_gym.robots.robot.pad_name`) with the surface it
touches; pairs of robot pieces on one limb (one unbranched chain: a leg, an arm, the
waist), which joint limits hold apart; and pairs that already touch in the robot's
standing posture (neighbours whose meshes overlap by design). The other pieces of a
contact's link and of the link before it stay off its surface, but ``contact_sink``
deep (a hull a little larger than the link's mesh): exempting them, as MuJoCo does
not, let a wrist sink 16 mm into the floor its palm was put on. A grasp's wrist (the
link before a gripper's, on a graspable surface) stays exempt, as it is in MuJoCo
(:class:`~mc_gym.sim.MujocoSim`), which the grasp's weld holds. With
``contact_sink=None`` the two links are exempt against the surface whole (the
controller's dampers, which must let a pad land). Pairs farther apart than ``activation`` are left out, exactly, by three
bounds before the narrow phase (world boxes, oriented boxes, and the coherence of the
motion since a pair's last distance: :class:`CollisionConstraints`). The scene's bodies
are built once per scene. The whole-body controller's dampers use the same pairs
(:mod:`mc_gym.controllers.collision_witnesses`).
"""

from __future__ import annotations

import weakref
from collections.abc import Sequence
from dataclasses import dataclass
from functools import lru_cache
from typing import NamedTuple

import coal
import numpy as np
import pinocchio as pin

from mc_gym._ik_core import CollisionPairs, CollisionWorld
from mc_gym.robots import Robot
from mc_gym.robots.robot import pad_name
from mc_gym.scenes import Scene
from mc_gym.stance import Contact, ContactKind

__all__ = ["CollisionConstraints", "Witnesses", "local_box"]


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


@lru_cache(maxsize=8)
def _same_chain(robot: Robot) -> np.ndarray:
    """Per self pair of :func:`_self_pair_table`, whether one piece's joint moves the
    other's (an ancestor in the kinematic tree)."""
    supports = robot.model.supports
    joint = _pieces(robot).joint
    chains = [set(supports[j]) for j in range(robot.model.njoints)]
    same = np.array(
        [
            joint[a] in chains[joint[b]] or joint[b] in chains[joint[a]]
            for a, b in _self_pair_table(robot)
        ],
        dtype=bool,
    )
    same.setflags(write=False)
    return same


@lru_cache(maxsize=8)
def _pads(robot: Robot) -> dict[str, str]:
    """The collision piece of each robot surface (:func:`~mc_gym.robots.robot.pad_name`)."""
    return {name: pad_name(robot.surfaces, name) for name in robot.surfaces}


@lru_cache(maxsize=8)
def _self_pair_table(robot: Robot) -> np.ndarray:
    """:func:`_self_pairs` as a (K, 2) array."""
    table = np.array(_self_pairs(robot), dtype=int).reshape(-1, 2)
    table.setflags(write=False)
    return table


def local_box(geometry: coal.CollisionGeometry) -> tuple[np.ndarray, np.ndarray]:
    """Centre and half extents of a geometry's local bounding box."""
    geometry.computeLocalAABB()
    low, high = np.asarray(geometry.aabb_local.min_), np.asarray(geometry.aabb_local.max_)
    return 0.5 * (low + high), 0.5 * (high - low)


class _Pieces(NamedTuple):
    """A robot's convex pieces as arrays: joints, placements in the joint frames, local
    boxes (centre, half extents), and the velocity coordinates that move each piece
    (its joint's supporting joints)."""

    bodies: list[_Body]
    joint: np.ndarray
    rotation: np.ndarray
    origin: np.ndarray
    box_center: np.ndarray
    box_half: np.ndarray
    support: list[list[int]]


@lru_cache(maxsize=8)
def _pieces(robot: Robot) -> _Pieces:
    bodies = _robot_bodies(robot)
    boxes = [local_box(b.geometry) for b in bodies]
    half = np.array([h for _, h in boxes]).reshape(-1, 3)
    model = robot.model
    support = [
        [
            index
            for joint in list(model.supports[body.joint])[1:]  # the universe moves nothing
            for index in range(
                model.joints[joint].idx_v, model.joints[joint].idx_v + model.joints[joint].nv
            )
        ]
        for body in bodies
    ]
    return _Pieces(
        bodies,
        np.array([b.joint for b in bodies], dtype=int),
        np.array([b.placement.rotation for b in bodies]).reshape(-1, 3, 3),
        np.array([b.placement.translation for b in bodies]).reshape(-1, 3),
        np.array([c for c, _ in boxes]).reshape(-1, 3),
        half,
        support,
    )


class _Scenery(NamedTuple):
    """A scene's bodies, their placements (rotations, which are their boxes' too, and
    translations), and their oriented boxes (world centres, half extents), one row per
    body."""

    bodies: list[_Body]
    rotation: np.ndarray
    translation: np.ndarray
    middle: np.ndarray
    half: np.ndarray


_ENVIRONMENTS: weakref.WeakKeyDictionary[Scene, _Scenery] = weakref.WeakKeyDictionary()


def _environment(scene: Scene) -> _Scenery:
    """The scene's bodies: a convex slab under each surface, the obstacles (built once
    per scene: the slabs' hulls cost ~2 ms, as much as a short IK solve)."""
    if scene not in _ENVIRONMENTS:
        bodies = _build_environment(scene)
        env = [(b.placement, *local_box(b.geometry)) for b in bodies]
        rotation = np.array([M.rotation for M, _, _ in env]).reshape(-1, 3, 3)
        middle = np.array([M.act(c) for M, c, _ in env]).reshape(-1, 3)
        half = np.array([h for _, _, h in env]).reshape(-1, 3)
        translation = np.array([b.placement.translation for b in bodies]).reshape(-1, 3)
        _ENVIRONMENTS[scene] = _Scenery(bodies, rotation, translation, middle, half)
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


_WORLDS: weakref.WeakKeyDictionary[Scene, weakref.WeakKeyDictionary[Robot, CollisionWorld]] = (
    weakref.WeakKeyDictionary()
)


def _world(robot: Robot, scene: Scene) -> CollisionWorld:
    """The robot's pieces and the scene's bodies in the compiled core, built once per
    robot and scene."""
    worlds = _WORLDS.setdefault(scene, weakref.WeakKeyDictionary())
    if robot not in worlds:
        pieces, scenery = _pieces(robot), _environment(scene)
        worlds[robot] = CollisionWorld(
            [b.geometry for b in pieces.bodies],
            pieces.joint.astype(np.int32),
            pieces.rotation.reshape(-1, 3),
            pieces.origin,
            pieces.box_center,
            pieces.box_half,
            pieces.support,
            [b.geometry for b in scenery.bodies],
            scenery.rotation.reshape(-1, 3),
            scenery.translation,
            scenery.middle,
            scenery.half,
        )
    return worlds[robot]


HOLD_CREEP = 1e-3  # [m] how much closer a held pair may come (the solver's collision
# rows are linearised and stay outside the merit: they converge to a fraction of a mm)


class Witnesses(NamedTuple):
    """Pairs closer than their activation distance, from coal's narrow phase."""

    pair: np.ndarray  # (K,) rows of the pair table (:attr:`CollisionConstraints.first`...)
    distance: np.ndarray  # (K,) signed distance [m]
    points: np.ndarray  # (K, 2, 3) nearest points on the first and on the second body [m]
    normal: np.ndarray  # (K, 3) unit normal from the first body to the second


class CollisionConstraints:
    r"""Distance constraints for one set of contacts.

    The pairs form one table: the first body a robot piece, the second an index into
    [robot pieces; scene bodies] (:attr:`first`, :attr:`second`, :attr:`is_self`),
    environment pairs first. :meth:`witnesses` leaves out, exactly, the pairs farther
    apart than their activation by three bounds before coal's signed distance:

    * boxes: each body lies in its local box (centre :math:`c`, half extents :math:`h`),
      which its placement :math:`(R, o)` puts in the world box :math:`R c + o \pm |R|\,h`;
    * oriented boxes: boxes :math:`(R, m, h)` project on a face axis :math:`u` of
      either box to intervals :math:`u^\top m \pm |u^\top R|\,h`, whose gap,
      :math:`|u^\top (m_b - m_a)| - |u^\top R_a| h_a - |u^\top R_b| h_b`, bounds the
      distance from below (the separating-axis test's measure on six of its axes; for a
      robot piece and a scene body, beyond a guard above GJK's tolerance);
    * coherence: a pair's distance :math:`d_0` from its last narrow phase shrinks at
      most by how far the first body's points have moved in the second body's frame
      since. With the first body's box centre and rotation in that frame,
      :math:`(c_r, R_r)`, its points :math:`c_r + R_r (u - c)`, :math:`\|u - c\| \leq
      \|h\|`, have moved at most :math:`\delta = \|\Delta c_r\| + \|\Delta R_r\|_F \|h\|`,
      so :math:`d \geq d_0 - \delta`, and a pair with :math:`d_0 - \delta \geq` its
      activation is out.

    The bounds, the narrow phase and the distance Jacobians run in the compiled core
    (``src/ik_core/collision_pairs.cpp``), which keeps each pair's GJK guess and
    coherence state between calls of this set (a guess shared with other problems
    would change distances at round-off, and outcomes with the problems solved before).

    Args:
        robot: the robot (its convex collision model).
        scene: the scene (surface slabs and obstacles).
        contacts: the contacts; each robot surface's link may touch its surface.
        margin: :math:`d_{\min}` [m].
        activation: pairs farther apart than this are ignored [m].
        self_collisions: also keep robot pieces apart (off for a frozen posture).
        self_activation: the same for pairs of robot pieces (default: ``activation``).
        held: robot surfaces whose links a controller holds fixed (6-D contacts): their
            links keep no distance to the scene, which cannot change while they are
            held (a sole on a tread next to the landing's slab).
        contact_sink: how deep [m] the pieces of a contact's link and of the link
            before it, other than its pad, may reach into its surface (their margin is
            ``-contact_sink``); None exempts them.
        self_margin: :math:`d_{\min}` [m] between two robot pieces (default: ``margin``),
            but the pieces of a contact being placed (``free``), and of the link before
            it, which keep ``margin`` from the others.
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
        contact_sink: float | None = None,
        self_margin: float | None = None,
    ) -> None:
        self.model, self.margin, self.activation = robot.model, margin, activation
        self.self_activation = activation if self_activation is None else self_activation
        pieces = _pieces(robot)
        self.robot_bodies, self.env_bodies = pieces.bodies, _environment(scene).bodies
        self.joint = pieces.joint
        # Robot-scene pairs, but a contact's pad with its surface, and held links with
        # anything; the rest of the contact's link and of the one before it (a wrist
        # behind a palm, an ankle above a sole) keep off the surface but the sink.
        excluded = np.zeros((len(self.robot_bodies), len(self.env_bodies)), dtype=bool)
        sunk = np.zeros_like(excluded)
        column = {b.name: j for j, b in enumerate(self.env_bodies)}
        names = [b.name for b in self.robot_bodies]
        moving: list[int] = []  # the links of the contacts being placed, and before them
        for contact in contacts:
            surface = column[contact.env_surface]
            joint = robot.surface_joints[contact.robot_surface]
            parent = robot.model.parents[joint]
            near = self._on_joints([joint, parent])
            if contact.kind is ContactKind.FREE:
                moving += [joint, parent]
            if contact_sink is None:
                excluded[near, surface] = True
                continue
            sunk[near, surface] = True
            excluded[names.index(_pads(robot)[contact.robot_surface]), surface] = True
            if (
                robot.surfaces[contact.robot_surface].bilateral
                and scene.surfaces[contact.env_surface].graspable
            ):
                excluded[self.joint == parent, surface] = True
        excluded[self._on_joints([robot.surface_joints[name] for name in held])] = True
        env_first, env_second = np.nonzero(~excluded)
        self_pairs = _self_pair_table(robot) if self_collisions else np.zeros((0, 2), dtype=int)
        count = len(self.robot_bodies)
        self.first = np.concatenate([env_first, self_pairs[:, 0]])
        self.second = np.concatenate([count + env_second, self_pairs[:, 1]])
        self.is_self = np.arange(len(self.first)) >= len(env_first)
        # d_min of each pair [m]
        # Pairs with a piece of a link being placed: not held, and a self pair keeps
        # ``margin`` (a sole set down by the stance ankle) from another limb, not
        # ``self_margin`` — but from the links of its own chain (the pelvis and its
        # legs for a seat, the torso for a hand), which it carries.
        placed = self._on_joints(moving)  # per robot piece
        self._moving = placed[self.first]
        self._moving[self.is_self] |= placed[self.second[self.is_self]]
        apart = np.zeros(len(self.first), dtype=bool)
        if self_collisions:
            apart[self.is_self] = ~_same_chain(robot)
        between_links = self.is_self & ~(self._moving & apart)
        margins = np.where(between_links, margin if self_margin is None else self_margin, margin)
        if contact_sink is not None:
            margins[: len(env_first)][sunk[env_first, env_second]] = -contact_sink
        self.activations = np.where(self.is_self, self.self_activation, activation)
        self.core = CollisionPairs(
            _world(robot, scene),
            self.first.astype(np.int32),
            self.second.astype(np.int32),
            margins,
            self.activations,
            _GAP_GUARD,
        )
        """The compiled pairs (``src/ik_core/collision_pairs.cpp``): the bounds, the
        narrow phase and the Jacobians, with each pair's GJK guess and coherence state;
        the bodies are the robot's and scene's :func:`_world`."""

    def _on_joints(self, joints: Sequence[int]) -> np.ndarray:
        """Per robot piece, whether its joint is one of ``joints``."""
        chosen = np.zeros(self.model.njoints, dtype=bool)
        chosen[list(joints)] = True
        return chosen[self.joint]

    @property
    def margins(self) -> np.ndarray:
        r""":math:`d_{\min}` [m] of each pair of the table (a copy)."""
        return np.asarray(self.core.margin)

    @property
    def env_pairs(self) -> list[tuple[int, int]]:
        """(robot body, scene body) of the robot-scene pairs."""
        count = len(self.robot_bodies)
        rows = ~self.is_self
        return list(
            zip(self.first[rows].tolist(), (self.second[rows] - count).tolist(), strict=True)
        )

    @property
    def self_pairs(self) -> list[tuple[int, int]]:
        """The pairs of robot bodies."""
        return list(
            zip(self.first[self.is_self].tolist(), self.second[self.is_self].tolist(), strict=True)
        )

    def evaluate(self, data: pin.Data, with_jacobians: bool) -> tuple[np.ndarray, np.ndarray]:
        r"""``g + G dq <= 0`` for the pairs within their activation, after kinematics
        (and, for the Jacobians, joint Jacobians).

        Returns:
            (g, G) with :math:`g = d_{\min} - d` and :math:`G = -\partial d / \partial q`.
        """
        g, G = self.core.rows(data, with_jacobians)
        return np.asarray(g), np.asarray(G)

    def hold(self, data: pin.Data) -> None:
        r"""Pairs already closer than their margin at this configuration (after
        kinematics: a solve's warm start) need not get out, only not come closer but
        :data:`HOLD_CREEP`: :math:`d_{\min} \leftarrow \min(d_{\min}, \max(d -
        \epsilon, 0))` — as the controller's collision dampers, which stop a pair within
        their security distance from approaching (but a creep), not from being there (a
        kneeling shin by the floor, a seated robot's hands by its hips). Margins at or
        below zero (a contact's sunk pieces) stay, and so do those of the links of a
        contact being placed and of the links before them: they leave where they were
        (a sole stepping off a tread onto the floor beside it is 0 mm from the tread at
        the warm start)."""
        near = self.witnesses(data)
        margins = self.margins
        positive = (margins[near.pair] > 0.0) & ~self._moving[near.pair]
        rows, distance = near.pair[positive], near.distance[positive]
        margins[rows] = np.minimum(margins[rows], np.maximum(distance - HOLD_CREEP, 0.0))
        self.core.margin = margins

    def witnesses(self, data: pin.Data) -> Witnesses:
        """The pairs within their activation (after kinematics), in table order."""
        return self._near(self.core.witnesses(data))

    @staticmethod
    def _near(found: tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]) -> Witnesses:
        rows, distance, points, normal = found
        return Witnesses(rows.astype(int), distance, points.reshape(-1, 2, 3), normal)

    def _ends(self, near: Witnesses) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """The witness points as ends: per pair its first index into the ends, then each
        end's robot piece, point and normal (world frame), the normal away from the
        end's body: :math:`-n` at :math:`p_1`, :math:`n` at :math:`p_2` (a scene body
        has no end)."""
        pair_self = self.is_self[near.pair]
        ends_per_pair = 1 + pair_self.astype(int)
        starts = np.cumsum(ends_per_pair) - ends_per_pair
        bodies = np.empty(int(ends_per_pair.sum()), dtype=int)
        points = np.empty((len(bodies), 3))
        normals = np.empty((len(bodies), 3))
        bodies[starts] = self.first[near.pair]
        points[starts] = near.points[:, 0]
        normals[starts] = -near.normal
        second = starts[pair_self] + 1
        bodies[second] = self.second[near.pair[pair_self]]
        points[second] = near.points[pair_self, 1]
        normals[second] = near.normal[pair_self]
        return starts, bodies, points, normals

    def distance_rows(
        self, data: pin.Data, near: Witnesses
    ) -> tuple[list[int], np.ndarray, np.ndarray, np.ndarray]:
        r"""The ends of the pairs in their joints' frames (after the kinematics the
        witnesses were found at): per pair its first index into the ends, then each
        end's joint, its point :math:`r` and normal :math:`n_j` in that joint's frame
        (:meth:`_ends`), so that an end's row of :math:`\partial d / \partial q = n^\top
        (J_{p_2} - J_{p_1})` is :math:`w^\top J_j^{\text{local}}`, :math:`w = [n_j;\ r
        \times n_j]`."""
        starts, bodies, points, normals = self._ends(near)
        joints = self.joint[bodies]
        placements = [data.oMi[j] for j in joints.tolist()]
        R = np.array([M.rotation for M in placements]).reshape(-1, 3, 3)
        origin = np.array([M.translation for M in placements]).reshape(-1, 3)
        n = np.einsum("kji,kj->ki", R, normals)  # R^T n
        r = np.einsum("kji,kj->ki", R, points - origin)
        return starts.tolist(), joints, r, n

    def distance_jacobian(self, data: pin.Data, near: Witnesses) -> np.ndarray:
        r""":math:`\partial d / \partial q` (K, nv) of the pairs, after joint Jacobians.

        pinocchio's ``data.J`` holds every joint's motion as spatial velocities at the
        world origin: a point :math:`p` of a piece moves at :math:`v_O + \omega \times p`
        over the piece's supporting joints, so an end's row (normal :math:`n`, world
        frame) is :math:`[n;\ p \times n]^\top` ``data.J`` on the piece's support
        (:meth:`_ends`), and a pair's row is the sum of its ends'."""
        return np.asarray(
            self.core.jacobian(
                data, near.pair.astype(np.int32), near.points.reshape(-1, 6), near.normal
            )
        )

    def active_pairs(self, data: pin.Data) -> list[tuple[int, int, bool]]:
        """Pairs (robot body, other body, other is a robot body) the box and oriented-box
        bounds keep (after kinematics; no coherence, no narrow phase)."""
        return [self._pair(int(k)) for k in self.core.boxed(data)]

    def evaluate_pairs(
        self, data: pin.Data, pairs: list[tuple[int, int, bool]], with_jacobians: bool
    ) -> tuple[np.ndarray, np.ndarray]:
        """Narrow phase on given pairs (robot body, other body, other is a robot body),
        each through coal whatever its distance: one row per pair (see :meth:`evaluate`)."""
        table = {self._pair(k): k for k in range(len(self.first))}
        rows = np.array([table[pair] for pair in pairs], dtype=np.int32)
        near = self._near(self.core.pairs(data, rows))
        g = self.margins[near.pair] - near.distance
        if not with_jacobians:
            return g, np.zeros((0, self.model.nv))
        return g, -self.distance_jacobian(data, near)

    def _pair(self, k: int) -> tuple[int, int, bool]:
        count = len(self.robot_bodies)
        second = int(self.second[k])
        is_self = bool(self.is_self[k])
        return int(self.first[k]), second if is_self else second - count, is_self
