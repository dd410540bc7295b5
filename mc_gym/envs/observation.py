"""Observations of the contact tasks: a single-level ``Dict`` of float32 ``Box`` es.

Positions are relative to the COM unless a field says world, in metres; directions
are unit vectors in the world frame. With R the robot's surfaces and K the surface
slots:

============================  ==========  =================================================
field                         shape       content
============================  ==========  =================================================
``base_pose``                 (9,)        base position (world) and the first two columns
                                          of its rotation
``joint_positions``           (nq - 7,)   joint angles [rad], inside the joint limits
``velocity``                  (nv,)       base linear (world) and angular (base frame)
                                          velocity, joint velocities; zero with
                                          ``low_level="statics"``; clipped to ±100
``com``                       (3,)        COM position (world)
``contacts``                  (R,)        1 where the robot surface is in contact
``robot_surfaces``            (6 R,)      each robot surface's position and outward normal
``contact_slots``             (R K,)      one-hot: the slot of the surface a contact is on
``surfaces``                  (12 K,)     per slot: nearest point, centre, normal, the
                                          bounding-box half-sizes in its own frame (2),
                                          graspable (1); zeros in an empty slot
``surfaces_mask``             (K,)        1 where the slot holds a surface
``goal``                      (4,)        goal point (x, y), COM height still missing,
                                          and the goal potential [m] (see
                                          :func:`~mc_gym.envs.goal_potential.goal_potential`)
============================  ==========  =================================================

Per-surface fields are flat, row after row (``robot_surfaces[6 r : 6 r + 6]`` is robot
surface r): every field is a vector, as SB3's ``MultiInputPolicy`` expects. Slots hold the environment surfaces the robot may touch (those of an allowed pair),
nearest to the COM first; the action's add moves refer to the same slots.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
from gymnasium import spaces

from mc_gym.planning.stance_search import goal_point
from mc_gym.robots import Robot
from mc_gym.scenes import Scene
from mc_gym.stance import Stance

__all__ = ["ObservationBuilder", "nearest_surfaces"]

_POSITION = 100.0  # [m] bound of positions
_VELOCITY = 100.0  # [m/s], [rad/s] bound of velocities
_SURFACE_FEATURES = 12


def nearest_surfaces(scene: Scene, point: np.ndarray, count: int) -> list[str]:
    """Up to ``count`` names of the surfaces of allowed pairs, nearest to ``point`` first
    (ties by name)."""
    names = sorted({name for _, name in scene.allowed_pairs})
    return sorted(names, key=lambda n: (scene.surfaces[n].distance(point), n))[:count]


class ObservationBuilder:
    """Builds the observation of a robot in a scene.

    Args:
        robot: the robot.
        slots: K, the number of surface slots.
    """

    def __init__(self, robot: Robot, slots: int) -> None:
        self.robot, self.slots = robot, slots
        self.names = tuple(robot.surfaces)
        model = robot.model
        R, K = len(self.names), slots

        def box(low: float | np.ndarray, high: float | np.ndarray, shape: tuple) -> spaces.Box:
            return spaces.Box(
                np.broadcast_to(low, shape).astype(np.float32),
                np.broadcast_to(high, shape).astype(np.float32),
                dtype=np.float32,
            )

        self._bounds: dict[str, spaces.Box] = {
            "base_pose": box(-_POSITION, _POSITION, (9,)),
            "joint_positions": box(
                model.lowerPositionLimit[7:], model.upperPositionLimit[7:], (model.nq - 7,)
            ),
            "velocity": box(-_VELOCITY, _VELOCITY, (model.nv,)),
            "com": box(-_POSITION, _POSITION, (3,)),
            "contacts": box(0.0, 1.0, (R,)),
            "robot_surfaces": box(-_POSITION, _POSITION, (R * 6,)),
            "contact_slots": box(0.0, 1.0, (R * K,)),
            "surfaces": box(-_POSITION, _POSITION, (K * _SURFACE_FEATURES,)),
            "surfaces_mask": box(0.0, 1.0, (K,)),
            "goal": box(-_POSITION, _POSITION, (4,)),
        }
        self.space = spaces.Dict(dict(self._bounds))

    def __call__(
        self,
        scene: Scene,
        stance: Stance,
        q: np.ndarray,
        v: np.ndarray,
        data: pin.Data,
        slots: list[str],
        com: np.ndarray,
        potential: float,
    ) -> dict[str, np.ndarray]:
        """The observation (``data`` holds the frame placements at ``q``, ``com`` the COM,
        ``potential`` the goal potential)."""
        robot = self.robot
        rotation = pin.Quaternion(q[6], q[3], q[4], q[5]).normalized().matrix()
        on = {c.robot_surface: c.env_surface for c in stance}
        robot_surfaces = np.zeros((len(self.names), 6))
        contact_slots = np.zeros((len(self.names), self.slots))
        for i, name in enumerate(self.names):
            placement = robot.surface_placement(data, name)
            robot_surfaces[i] = np.concatenate(
                [placement.translation - com, placement.rotation[:, 2]]
            )
            if on.get(name) in slots:
                contact_slots[i, slots.index(on[name])] = 1.0
        surfaces = np.zeros((self.slots, _SURFACE_FEATURES))
        for k, name in enumerate(slots):
            surface = scene.surfaces[name]
            local = surface.clamp(surface.rotation[:, :2].T @ (com - surface.center))
            nearest = surface.center + surface.rotation[:, :2] @ local
            polygon = surface.patch.local_vertices()
            half = (polygon.max(axis=0) - polygon.min(axis=0)) / 2
            surfaces[k] = np.concatenate(
                [
                    nearest - com,
                    surface.center - com,
                    surface.normal,
                    half,
                    [float(surface.graspable)],
                ]
            )
        height = scene.goal.com_min_height
        observation = {
            "base_pose": np.concatenate([q[:3], rotation[:, 0], rotation[:, 1]]),
            "joint_positions": q[7:],
            "velocity": v,
            "com": com,
            "contacts": np.array([float(n in on) for n in self.names]),
            "robot_surfaces": robot_surfaces.ravel(),
            "contact_slots": contact_slots.ravel(),
            "surfaces": surfaces.ravel(),
            "surfaces_mask": (np.arange(self.slots) < len(slots)).astype(float),
            "goal": np.array(
                [
                    *(goal_point(scene) - com[:2]),
                    0.0 if height is None else max(0.0, height - com[2]),
                    potential,
                ]
            ),
        }
        return {
            key: np.clip(value, self._bounds[key].low, self._bounds[key].high).astype(np.float32)
            for key, value in observation.items()
        }
