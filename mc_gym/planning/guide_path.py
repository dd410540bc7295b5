r"""Guide path (§3.1, Fig. 8): an RRT for the robot floating in one posture near the scene.

The reduced configuration space is the base pose :math:`r = (x, y, z, \psi)` of the
robot frozen in a posture (its roll and pitch those of the posture):

.. math::

    q(r) = \big(p = (x, y, z),\ R = R_z(\psi - \psi_0) R_0,\ q_{\text{joints}}\big).

A reduced configuration is valid when the robot floats free of the scene — coal finds
no robot piece closer than ``clearance`` to a surface slab or an obstacle — and keeps its limbs
close to the environment (the bias of §3.1): the centres of at least ``min_supports``
support surfaces of the posture lie above a surface they may touch
(``scene.allowed_pairs``), within ``proximity`` of its polygon; at the goal, the goal's
robot surfaces lie so near a goal surface. Samples are drawn on those surfaces: a
support surface is put at a random point of a random allowed surface (of a goal
surface with probability ``goal_bias``), the heading drawn about the direction of the
goal. The tree grows by steps of ``step`` in the metric
:math:`\|\Delta p\| + w_\psi |\Delta\psi|`, each edge checked every ``resolution``.
The path is kept unsmoothed: its vertices are the milestone configurations.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from mc_gym.exceptions import McGymError
from mc_gym.planning.collision_constraints import CollisionConstraints
from mc_gym.robots import Robot
from mc_gym.scenes import EnvSurface, Scene
from mc_gym.scenes.base_heading import base_heading

__all__ = ["GuidePathConfig", "GuidePathError", "plan_guide_path"]


class GuidePathError(McGymError, RuntimeError):
    """No guide path: an unknown posture, an invalid start, or no path in the budget."""


@dataclass(frozen=True)
class GuidePathConfig:
    """Settings of the guide-path RRT.

    Attributes:
        posture: the posture the robot floats in (default: the one whose contacts
            are the start stance's, else ``stand``).
        step: longest tree edge in the reduced-space metric [m].
        resolution: spacing of the validity checks along an edge [m].
        proximity: how far from a surface (above its plane) a support surface may
            float [m].
        min_supports: support surfaces of the posture that must float near a surface.
        clearance: smallest distance kept from the scene [m].
        goal_bias: probability of sampling on a goal surface.
        heading_spread: standard deviation of the sampled heading about the goal
            direction [rad].
        yaw_weight: weight of the heading in the metric [m/rad].
        max_samples: samples before giving up.
        time_limit: wall time before giving up [s].
    """

    posture: str | None = None
    step: float = 0.25
    resolution: float = 0.05
    proximity: float = 0.2
    min_supports: int = 1
    clearance: float = 0.005
    goal_bias: float = 0.2
    heading_spread: float = 0.5
    yaw_weight: float = 0.3
    max_samples: int = 3000
    time_limit: float = 20.0


def _yaw(rotation: np.ndarray) -> float:
    # the way the posture faces (a crawl's base is pitched past vertical): samples
    # head it, not its base's forward axis, at the goal
    return base_heading(rotation)


def _rz(angle: float) -> np.ndarray:
    return pin.AngleAxis(angle, np.array([0.0, 0.0, 1.0])).matrix()


def _default_posture(robot: Robot, scene: Scene) -> str:
    start = {c.robot_surface for c in scene.start}
    for name, surfaces in robot.posture_contacts.items():
        if set(surfaces) == start:
            return name
    return "stand"


def _gap(surface: EnvSurface, point: np.ndarray) -> tuple[float, float]:
    """Height of a point above a surface's plane and its distance to the polygon [m]."""
    offset = point - surface.center
    height = float(offset @ surface.normal)
    xy = surface.rotation[:, :2].T @ offset
    polygon = surface.patch.local_vertices()
    outward, offsets = surface.halfplanes
    if np.all(outward @ xy <= offsets):
        return height, abs(height)
    edges = np.roll(polygon, -1, axis=0) - polygon
    t = np.clip(
        np.einsum("ij,ij->i", xy - polygon, edges) / np.einsum("ij,ij->i", edges, edges), 0, 1
    )
    across = float(np.min(np.linalg.norm(polygon + t[:, None] * edges - xy, axis=1)))
    return height, float(np.hypot(height, across))


def _sample_in(surface: EnvSurface, rng: np.random.Generator) -> np.ndarray:
    """A uniform point of a surface polygon (rejection in its bounding rectangle)."""
    local = surface.patch.local_vertices()
    low, high = local.min(axis=0), local.max(axis=0)
    E = surface.rotation[:, :2]
    while True:
        point = surface.center + E @ rng.uniform(low, high)
        if surface.contains(point):
            return point


class _ReducedSpace:
    """The posture, its support surfaces and the validity test of reduced configurations."""

    def __init__(self, robot: Robot, scene: Scene, config: GuidePathConfig) -> None:
        start_posture = _default_posture(robot, scene)
        posture = config.posture or start_posture
        if posture not in robot.postures:
            raise GuidePathError(f"unknown posture {posture!r} of {robot.name}")
        self.robot, self.scene, self.config = robot, scene, config
        # The start configuration is the posture as placed on the scene, base tilt included.
        source = scene.q_start if posture == start_posture else robot.postures[posture]
        self.q_posture = source.copy()
        self.supports = tuple(robot.posture_contacts[posture])
        base = pin.XYZQUATToSE3(self.q_posture[:7])
        self.base_rotation, self.base_yaw = base.rotation, _yaw(base.rotation)
        data = robot.scratch_data
        pin.framesForwardKinematics(robot.model, data, self.q_posture)
        # Robot surface centres in the base frame: where to put the base for a sample.
        self.offsets = {
            name: base.actInv(robot.surface_placement(data, name).translation)
            for name in robot.surfaces
        }
        self.allowed = {
            name: [scene.surfaces[s] for r, s in scene.allowed_pairs if r == name]
            for name in robot.surfaces
        }
        self.collisions = CollisionConstraints(
            robot, scene, [], config.clearance, self_collisions=False
        )
        self.data = robot.model.createData()

    def configuration(self, r: np.ndarray) -> np.ndarray:
        q = self.q_posture.copy()
        rotation = _rz(r[3] - self.base_yaw) @ self.base_rotation
        q[:7] = pin.SE3ToXYZQUAT(pin.SE3(rotation, r[:3]))
        return q

    def reduced(self, q: np.ndarray) -> np.ndarray:
        base = pin.XYZQUATToSE3(q[:7])
        return np.append(base.translation, _yaw(base.rotation))

    def near(self, r: np.ndarray, names: tuple[str, ...]) -> dict[str, set[str]]:
        """Per robot surface of ``names``: the allowed surfaces it floats near — above
        their plane, within ``proximity`` of their polygon."""
        rotation = _rz(r[3] - self.base_yaw) @ self.base_rotation
        near = {}
        for name in names:
            point = r[:3] + rotation @ self.offsets[name]
            near[name] = {
                surface.name
                for surface in self.allowed[name]
                if (gap := _gap(surface, point))[0] >= -self.config.clearance
                and gap[1] <= self.config.proximity
            }
        return near

    def valid(self, r: np.ndarray) -> bool:
        """Near the surfaces (``min_supports`` supports near one), collision-free."""
        if sum(bool(s) for s in self.near(r, self.supports).values()) < self.config.min_supports:
            return False
        q = self.configuration(r)
        pin.forwardKinematics(self.robot.model, self.data, q)
        g, _ = self.collisions.evaluate(self.data, with_jacobians=False)
        return bool(np.all(g < 0.0))

    def sample(self, rng: np.random.Generator, on: list[EnvSurface], aim: np.ndarray) -> np.ndarray:
        """A support surface at a random point of a random surface of ``on``, some height
        above it, heading about the direction to ``aim``."""
        name = self.supports[rng.integers(len(self.supports))]
        names = {s.name for s in on}
        choices = [s for s in self.allowed[name] if s.name in names] or self.allowed[name]
        surface = choices[rng.integers(len(choices))]
        point = _sample_in(surface, rng)
        lift = rng.uniform(2 * self.config.clearance, 0.5 * self.config.proximity)
        point = point + lift * surface.normal
        direction = aim - point[:2]
        yaw = float(np.arctan2(direction[1], direction[0]))
        yaw += rng.normal(0.0, self.config.heading_spread)
        rotation = _rz(yaw - self.base_yaw) @ self.base_rotation
        return np.append(point - rotation @ self.offsets[name], yaw)


def _distance(a: np.ndarray, b: np.ndarray, yaw_weight: float) -> np.ndarray:
    """Reduced-space metric between rows of ``a`` and ``b``."""
    turn = np.abs((b[..., 3] - a[..., 3] + np.pi) % (2 * np.pi) - np.pi)
    return np.linalg.norm(b[..., :3] - a[..., :3], axis=-1) + yaw_weight * turn


def _goal_reached(space: _ReducedSpace, r: np.ndarray) -> bool:
    """Every goal robot surface floats near a goal surface, and the COM meets the goal's
    COM condition."""
    goal = space.scene.goal
    near = space.near(r, goal.robot_surfaces)
    if not all(near[name] & set(goal.surfaces) for name in goal.robot_surfaces):
        return False
    if goal.com_center is None and goal.com_min_height is None:
        return True
    com = space.robot.com(space.configuration(r))
    if goal.com_center is not None and np.linalg.norm(com[:2] - goal.com_center) > goal.com_radius:
        return False
    return goal.com_min_height is None or com[2] >= goal.com_min_height


def plan_guide_path(
    robot: Robot, scene: Scene, config: GuidePathConfig | None = None, seed: int = 0
) -> tuple[np.ndarray, ...]:
    """Milestone configurations from the start to the goal (§3.1), by RRT.

    Args:
        robot: the robot.
        scene: the scene (surfaces, obstacles, allowed pairs, goal).
        config: RRT settings.
        seed: seed of the sampler: the same seed gives the same path.

    Returns:
        The path's vertices after the start, unsmoothed, the last in the goal region.

    Raises:
        GuidePathError: an unknown posture, a start that does not float near its
            surfaces, or no path within ``max_samples`` or ``time_limit``.
    """
    config = config or GuidePathConfig()
    space = _ReducedSpace(robot, scene, config)
    rng = np.random.default_rng(seed)
    start = space.reduced(scene.q_start)
    start[2] += 2 * config.clearance  # float just off the start contacts
    if not space.valid(start):
        raise GuidePathError("the start posture does not float free near its surfaces")
    goal_surfaces = [scene.surfaces[s] for s in scene.goal.surfaces]
    all_surfaces = list(scene.surfaces.values())
    aim = np.mean([s.center[:2] for s in goal_surfaces], axis=0)
    nodes, parents = [start], [-1]
    tree = start[None, :]
    started = time.perf_counter()
    for _ in range(config.max_samples):
        if time.perf_counter() - started > config.time_limit:
            break
        on = goal_surfaces if rng.random() < config.goal_bias else all_surfaces
        sample = space.sample(rng, on, aim)
        distances = _distance(tree, sample, config.yaw_weight)
        nearest = int(np.argmin(distances))
        reach = min(1.0, config.step / max(float(distances[nearest]), 1e-12))
        delta = sample - nodes[nearest]
        delta[3] = (delta[3] + np.pi) % (2 * np.pi) - np.pi
        checks = max(1, int(np.ceil(reach * distances[nearest] / config.resolution)))
        fractions = reach * np.arange(1, checks + 1) / checks
        if not all(space.valid(nodes[nearest] + t * delta) for t in fractions):
            continue
        new = nodes[nearest] + reach * delta
        nodes.append(new)
        parents.append(nearest)
        tree = np.vstack([tree, new])
        if _goal_reached(space, new):
            path = [len(nodes) - 1]
            while parents[path[-1]] > 0:
                path.append(parents[path[-1]])
            return tuple(space.configuration(nodes[k]) for k in reversed(path))
    raise GuidePathError(
        f"no guide path in {len(nodes)} tree nodes, {time.perf_counter() - started:.1f} s"
    )
