r"""Kinematic reach: how far apart two robot surfaces can ever be, and requests beyond it.

A necessary condition of the IK-and-statics problem (§3.2), checked before the SQP.
For robot surfaces :math:`r` and :math:`s` on joints :math:`j_r` and :math:`j_s`, let
:math:`j_r = a_0, a_1, \ldots, a_k = c` be the joints from :math:`j_r` up the tree to
the first common ancestor :math:`c`, and likewise :math:`j_s = b_0, \ldots, b_l = c`.
A revolute (or spherical) joint turns its child about the joint's origin :math:`o_j`,
fixed in its parent's frame at :math:`M_j` (pinocchio's ``jointPlacements``), so
:math:`\|o_j - o_{\text{parent}(j)}\| = \|M_j.t\|` in every configuration. With
:math:`t_r` the surface frame's origin in its joint frame, the triangle inequality
along the path :math:`p_r \to o_{a_0} \to \cdots \to o_c \to \cdots \to o_{b_0} \to
p_s` gives, for every configuration, joint limits or none,

.. math::

    \|p_r(q) - p_s(q)\| \leq L_{rs} = \|t_r\| + \|t_s\|
        + \sum_{i < k} \|M_{a_i}.t\| + \sum_{i < l} \|M_{b_i}.t\|.

A path through any other kind of joint (prismatic, planar) gets :math:`L = \infty`.

A solved request has every placed contact's surface origin within
:math:`\sqrt{3}\,\epsilon_g` of its target (the log₆ residual, each component at most
the geometry tolerance :math:`\epsilon_g`, bounds the translation error: the SE(3)
left Jacobian :math:`V = \int_0^1 e^{s[\omega]} ds` has norm at most 1), and every
free contact's origin (a convex combination of its vertices, or a grasp's centre)
within :math:`\epsilon_g` of the surface plane and inside the polygon pushed out by
the area tolerance :math:`\epsilon_a`. So when, for two contacts, the distance
between those sets exceeds :math:`L_{rs}` the request has no solution: the solver
would fail, and it is not called (:func:`unreachable_pair`).
"""

from __future__ import annotations

from collections.abc import Sequence
from functools import lru_cache
from itertools import combinations

import numpy as np
import pinocchio as pin

from mc_gym.robots import Robot
from mc_gym.scenes import EnvSurface, Scene
from mc_gym.stance import Contact, ContactKind

__all__ = ["polygon_distance", "reach_bound", "unreachable_pair"]

# Joints that turn their child about their own origin.
_ROTATIONS = ("RX", "RY", "RZ", "RevoluteUnaligned", "RUBX", "RUBY", "RUBZ", "Spherical")
_ROUNDING = 1e-6  # [m] kept in the test's favour against rounding


def _turns_about_origin(joint: pin.JointModel) -> bool:
    name = joint.shortname().removeprefix("JointModel")
    return name in _ROTATIONS or name == "SphericalZYX"


def _surface_origin(robot: Robot, name: str) -> tuple[int, np.ndarray]:
    """Parent joint of a robot surface and its frame's origin in that joint frame."""
    model = robot.model
    surface = robot.surfaces[name]
    frame = model.frames[model.getFrameId(surface.frame)]
    return frame.parentJoint, (frame.placement * surface.placement).translation


def reach_bound(robot: Robot, surface_a: str, surface_b: str) -> float:
    r""":math:`L_{ab}` [m]: no configuration puts the two surface frames' origins
    farther apart (see the module docstring); ``inf`` through a joint that translates."""
    first, second = sorted((surface_a, surface_b))
    return _chain_length(robot, first, second)


@lru_cache(maxsize=1024)
def _chain_length(robot: Robot, surface_a: str, surface_b: str) -> float:
    model = robot.model
    joint_a, origin_a = _surface_origin(robot, surface_a)
    joint_b, origin_b = _surface_origin(robot, surface_b)
    if joint_a == joint_b:  # one rigid body
        return float(np.linalg.norm(origin_a - origin_b))

    def up(joint: int) -> list[int]:
        chain = [joint]
        while joint != 0:
            joint = model.parents[joint]
            chain.append(joint)
        return chain

    chain_a, chain_b = up(joint_a), up(joint_b)
    common = next(j for j in chain_a if j in chain_b)
    path = chain_a[: chain_a.index(common)] + chain_b[: chain_b.index(common)]
    if not all(_turns_about_origin(model.joints[j]) for j in path):
        return float("inf")
    links = sum(float(np.linalg.norm(model.jointPlacements[j].translation)) for j in path)
    return float(np.linalg.norm(origin_a) + np.linalg.norm(origin_b) + links)


def polygon_distance(surface: EnvSurface, point: np.ndarray, grow: float = 0.0) -> float:
    """Exact distance [m] from a world point to a surface's polygon pushed out by
    ``grow`` [m] (each edge moved outward by ``grow``, the corners mitred)."""
    offset = np.asarray(point, dtype=float) - surface.center
    R = surface.rotation
    xy, height = R[:, :2].T @ offset, float(offset @ R[:, 2])
    outward, offsets = surface.halfplanes
    if np.all(outward @ xy <= offsets + grow):
        return abs(height)
    polygon = surface.patch.local_vertices()
    # A corner moves along the sum of its two edges' normals, to stay on both offset lines.
    before = np.roll(outward, 1, axis=0)  # edge k-1 ends at vertex k
    polygon = (
        polygon
        + grow * (before + outward) / (1.0 + np.einsum("ij,ij->i", before, outward))[:, None]
    )
    ends = np.roll(polygon, -1, axis=0)
    edges = ends - polygon
    along = np.clip(
        np.einsum("ij,ij->i", xy - polygon, edges) / np.einsum("ij,ij->i", edges, edges), 0.0, 1.0
    )
    planar = float(np.linalg.norm(xy - polygon - along[:, None] * edges, axis=1).min())
    return float(np.hypot(planar, height))


def _placed_origin(scene: Scene, contact: Contact) -> np.ndarray:
    assert contact.pose is not None
    position, _ = scene.surfaces[contact.env_surface].to_world(contact.pose)
    return position


def unreachable_pair(
    robot: Robot,
    scene: Scene,
    contacts: Sequence[Contact],
    geometry_tol: float,
    area_tol: float,
) -> tuple[Contact, Contact, float, float] | None:
    """Two contacts no configuration can make together within the tolerances.

    Args:
        robot: the robot.
        scene: the scene.
        contacts: the request's contacts (placed ones at their pose, free ones
            anywhere on their surface).
        geometry_tol: the solver's contact geometry tolerance [m, rad].
        area_tol: the solver's contact area tolerance [m].

    Returns:
        (first, second, distance [m], reach [m]) for the first such pair (the
        distance between where their surface origins must be, above the reach
        :func:`reach_bound` plus the tolerances), or None. Two free contacts are not
        compared.
    """
    placed_slack = np.sqrt(3.0) * geometry_tol
    for first, second in combinations(contacts, 2):
        free_first = first.kind is ContactKind.FREE
        free_second = second.kind is ContactKind.FREE
        if free_first and free_second:
            continue
        reach = reach_bound(robot, first.robot_surface, second.robot_surface)
        if not np.isfinite(reach):
            continue
        if free_first or free_second:
            free, placed = (first, second) if free_first else (second, first)
            surface = scene.surfaces[free.env_surface]
            distance = polygon_distance(surface, _placed_origin(scene, placed), area_tol)
            slack = placed_slack + geometry_tol
        else:
            distance = float(
                np.linalg.norm(_placed_origin(scene, first) - _placed_origin(scene, second))
            )
            slack = 2.0 * placed_slack
        if distance > reach + slack + _ROUNDING:
            return first, second, distance, reach
    return None
