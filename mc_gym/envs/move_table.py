r"""The discrete-plus-continuous action of the contact tasks: which move, and where.

The discrete part indexes a fixed table of :math:`M = R K + R` moves over the robot's
:math:`R` surfaces and the :math:`K` surface slots of the observation (the nearest
environment surfaces, see :mod:`mc_gym.envs.observation`):

* ``m = r K + k`` (:math:`m < R K`): add robot surface :math:`r` on the surface in slot
  :math:`k`;
* ``m = R K + r``: remove robot surface :math:`r`.

The continuous part ``where`` :math:`= (u, v, w) \in [-1, 1]^3` places an added contact
within the reach of the body (:class:`~mc_gym.planning.add_placement.AddPlacement`, the
rule the stance search writes its targets by). Removals ignore ``where``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from mc_gym.exceptions import InvalidActionError
from mc_gym.planning.add_placement import AddPlacement
from mc_gym.robots import Robot
from mc_gym.scenes import Scene
from mc_gym.stance import AddContact, Move, Pose, RemoveContact, Stance

__all__ = ["MoveTable"]

_SAME_POSE = 1e-5  # [m, rad] a pose the action's target reproduces to this is its target


@dataclass(frozen=True)
class MoveTable:
    """Action indices ↔ moves, for a robot's surfaces and ``slots`` surface slots.

    Args:
        robot_surfaces: the robot surface names, in the order of the table.
        slots: K, the number of surface slots.
        placement: how ``where`` aims an add (reach, yaw range).
        mask_distance: adds onto a surface farther than this from the body [m] are masked.
    """

    robot_surfaces: tuple[str, ...]
    slots: int
    placement: AddPlacement
    mask_distance: float

    @property
    def size(self) -> int:
        """M, the number of moves."""
        return len(self.robot_surfaces) * (self.slots + 1)

    def describe(self, index: int, surfaces: list[str]) -> str:
        """A move in words (``surfaces``: the env surface names in slot order)."""
        kind, r, k = self.decode(index)
        if kind == "remove":
            return f"remove {r}"
        target = surfaces[k] if k < len(surfaces) else f"empty slot {k}"
        return f"add {r} on {target}"

    def decode(self, index: int) -> tuple[str, str, int]:
        """``("add", robot surface, slot)`` or ``("remove", robot surface, -1)``."""
        adds = len(self.robot_surfaces) * self.slots
        if index < adds:
            return "add", self.robot_surfaces[index // self.slots], index % self.slots
        return "remove", self.robot_surfaces[index - adds], -1

    def add_index(self, robot_surface: str, slot: int) -> int:
        """Index of the move adding ``robot_surface`` on slot ``slot``."""
        return self.robot_surfaces.index(robot_surface) * self.slots + slot

    def remove_index(self, robot_surface: str) -> int:
        """Index of the move removing ``robot_surface``."""
        return len(self.robot_surfaces) * self.slots + self.robot_surfaces.index(robot_surface)

    def mask(
        self,
        robot: Robot,
        scene: Scene,
        stance: Stance,
        data: pin.Data,
        surfaces: list[str],
    ) -> np.ndarray:
        """(M,) int8: 1 where the move makes sense in this stance.

        An add needs a filled slot, an allowed pair, a robot surface whose body makes no
        contact (:meth:`Scene.busy`) and the surface within ``mask_distance`` of the
        body (when no add is that near, the distance is not required); a remove needs
        the contact and another one left.
        ``data`` holds the frame placements at the current configuration.
        """
        mask = np.zeros(self.size, dtype=np.int8)
        allowed = set(scene.allowed_pairs)
        used, busy = set(stance.robot_surfaces), scene.busy(stance)
        near = np.zeros(self.size, dtype=bool)
        for r in self.robot_surfaces:
            if r in used and len(stance) > 1:
                mask[self.remove_index(r)] = 1
            if r in busy:
                continue
            position = robot.surface_placement(data, r).translation
            for k, name in enumerate(surfaces):
                if (r, name) in allowed:
                    index = self.add_index(r, k)
                    mask[index] = 1
                    near[index] = scene.surfaces[name].distance(position) <= self.mask_distance
        adds = len(self.robot_surfaces) * self.slots
        if near[:adds].any():
            mask[:adds] &= near[:adds].astype(np.int8)
        return mask

    def move(
        self,
        robot: Robot,
        scene: Scene,
        data: pin.Data,
        surfaces: list[str],
        index: int,
        where: np.ndarray,
    ) -> Move:
        """The move of an action (``data`` at the current configuration)."""
        kind, r, k = self.decode(index)
        if kind == "remove":
            return RemoveContact(r)
        surface = scene.surfaces[surfaces[k]]
        return AddContact(r, surface.name, self.placement.target(robot, data, surface, r, where))

    def where(
        self, robot: Robot, scene: Scene, data: pin.Data, move: AddContact, pose: Pose
    ) -> np.ndarray:
        """The ``where`` (float32) that aims ``move`` at ``pose``: the inverse of
        :meth:`move`. A pose that :meth:`move` clamped onto the surface's margin may lie
        outside the window's box (a narrow tread cut by the reach): its ``where`` is the
        window's edge that :meth:`move` clamps to the same pose.

        Raises:
            InvalidActionError: ``pose`` is no target of an action (outside the window
                within reach).
        """
        surface = scene.surfaces[move.env_surface]
        r = move.robot_surface
        where = np.clip(self.placement.where(robot, data, surface, r, pose), -1.0, 1.0)
        gap = np.subtract(self.placement.target(robot, data, surface, r, where), pose)
        gap[2] = (gap[2] + np.pi) % (2 * np.pi) - np.pi
        if np.any(np.abs(gap) > _SAME_POSE):
            raise InvalidActionError(
                f"cannot aim {r} at {tuple(round(p, 4) for p in pose)} on "
                f"{surface.name}: beyond the reach of {self.placement.reach} m (or the yaw "
                f"range of {self.placement.yaw_range:.3f} rad) of where it is now"
            )
        return where
