"""Scenes: environment surfaces, obstacles, start stance and configuration, goal."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import pinocchio as pin

from mc_gym.contact import ContactPatch
from mc_gym.robots import Robot, load_robot
from mc_gym.scenes.env_surface import Box, EnvSurface
from mc_gym.stance import Stance

__all__ = ["Goal", "Scene", "contact_patches"]


@dataclass(frozen=True)
class Goal:
    """What a stance must achieve.

    Attributes:
        robot_surfaces: robot surfaces that must all be in contact...
        surfaces: ...each on one of these environment surfaces.
        exclusive: when True, no other robot surface may be in contact.
        com_center: optional (x, y) [m] the COM must be near...
        com_radius: ...within this distance [m].
        com_min_height: optional lower bound on the COM height [m].
    """

    robot_surfaces: tuple[str, ...]
    surfaces: tuple[str, ...]
    exclusive: bool = False
    com_center: tuple[float, float] | None = None
    com_radius: float = 0.3
    com_min_height: float | None = None


@dataclass(frozen=True, eq=False)
class Scene:
    """A multi-contact scenario.

    Attributes:
        name: scenario name.
        description: one line for ``mc-gym scenes``.
        robot: default robot name.
        surfaces: environment surfaces by name.
        obstacles: convex obstacles (boxes).
        start: the start stance σ₀.
        q_start: a configuration that makes the start contacts, in static equilibrium.
        goal: the goal.
        allowed_pairs: (robot surface, environment surface) pairs that may touch (§4.3 item 4).
        seed: the seed procedural parameters were drawn with (None: defaults).
        parameters: the scenario parameters used.
        source: the scene file.
        milestones: guide configurations along the route (§3.1), in order; empty when
            the scene gives none.
    """

    name: str
    description: str
    robot: str
    surfaces: dict[str, EnvSurface]
    obstacles: tuple[Box, ...]
    start: Stance
    q_start: np.ndarray
    goal: Goal
    allowed_pairs: tuple[tuple[str, str], ...]
    seed: int | None = None
    parameters: dict[str, Any] = field(default_factory=dict)
    source: str = ""
    milestones: tuple[np.ndarray, ...] = ()

    def busy(self, stance: Stance) -> set[str]:
        """The robot surfaces that cannot make a new contact in a stance: those in
        contact and the others on their bodies (a foot's arch while its sole is down)."""
        mates = load_robot(self.robot).body_mates
        used = set(stance.robot_surfaces)
        return used.union(*(mates[name] for name in used))

    def goal_reached(
        self, stance: Stance, q: np.ndarray | None = None, com: np.ndarray | None = None
    ) -> bool:
        """Whether a stance (and the COM at q, when the goal has a COM condition) reaches the goal.

        Args:
            stance: the stance.
            q: robot configuration, used to compute the COM when ``com`` is not given.
            com: the COM [m], if known.
        """
        on_goal = {c.robot_surface for c in stance.contacts if c.env_surface in self.goal.surfaces}
        if not set(self.goal.robot_surfaces) <= on_goal:
            return False
        if self.goal.exclusive and set(stance.robot_surfaces) != set(self.goal.robot_surfaces):
            return False
        if self.goal.com_center is None and self.goal.com_min_height is None:
            return True
        if com is None:
            if q is None:
                return False
            com = load_robot(self.robot).com(q)
        if self.goal.com_center is not None:
            if np.linalg.norm(np.asarray(com)[:2] - self.goal.com_center) > self.goal.com_radius:
                return False
        return self.goal.com_min_height is None or float(com[2]) >= self.goal.com_min_height


def contact_patches(
    robot: Robot, surfaces: Mapping[str, EnvSurface], stance: Stance, data: pin.Data
) -> list[ContactPatch]:
    """World contact patches of a stance: robot polygons on their surfaces, scene friction.

    Each robot polygon is projected on its environment surface's plane, where the
    contact takes place; it is bilateral when a gripper holds a graspable surface.

    Args:
        robot: the robot.
        surfaces: environment surfaces by name.
        stance: the contacts.
        data: pinocchio data after frame kinematics at the configuration.
    """
    patches = []
    for contact in stance:
        surface = surfaces[contact.env_surface]
        vertices = robot.surface_vertices(data, contact.robot_surface)
        bilateral = robot.surfaces[contact.robot_surface].bilateral and surface.graspable
        offsets = (vertices - surface.center) @ surface.normal
        on_plane = vertices - np.outer(offsets, surface.normal)
        patches.append(ContactPatch(on_plane, surface.normal, surface.mu, bilateral))
    return patches
