r"""The discrete-plus-continuous action of the contact tasks: which move, and where.

The discrete part indexes a fixed table of :math:`M = R K + R` moves over the robot's
:math:`R` surfaces and the :math:`K` surface slots of the observation (the nearest
environment surfaces, see :mod:`mc_gym.envs.observation`):

* ``m = r K + k`` (:math:`m < R K`): add robot surface :math:`r` on the surface in slot
  :math:`k`;
* ``m = R K + r``: remove robot surface :math:`r`.

The continuous part ``where`` :math:`= (u, v, w) \in [-1, 1]^3` places an added contact.
With :math:`(x_0, y_0, \psi_0)` the pose the robot surface has now, projected on the
target surface, and :math:`[x_-, x_+] \times [y_-, y_+]` the surface polygon's bounding
box in its own frame, the target is

.. math::

    x = \bar x + u\,\delta_x, \quad [\bar x - \delta_x, \bar x + \delta_x]
        = [x_-, x_+] \cap [x_0 - \rho, x_0 + \rho]

(and the same for :math:`y`), moved into the polygon shrunk by the robot surface's
radius, and :math:`\psi = \psi_0 + w\,\psi_{\max}`: ``where`` spans the part of the
surface within the reach :math:`\rho` of the body, so that a uniform ``where`` lands
near the body whatever the surface's size. Removals ignore ``where``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from mc_gym.planning.transition import placement_margin
from mc_gym.robots import Robot
from mc_gym.scenes import EnvSurface, Scene
from mc_gym.stance import AddContact, Move, Pose, RemoveContact, Stance

__all__ = ["MoveTable"]


def _wrap(angle: float) -> float:
    return float((angle + np.pi) % (2.0 * np.pi) - np.pi)


@dataclass(frozen=True)
class MoveTable:
    """Action indices ↔ moves, for a robot's surfaces and ``slots`` surface slots.

    Args:
        robot_surfaces: the robot surface names, in the order of the table.
        slots: K, the number of surface slots.
        reach: ρ, half-size of the part of a surface ``where`` spans [m].
        yaw_range: ψ_max, the yaw ``where`` spans either side of the current one [rad].
        mask_distance: adds onto a surface farther than this from the body [m] are masked.
    """

    robot_surfaces: tuple[str, ...]
    slots: int
    reach: float
    yaw_range: float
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

    def _window(self, surface: EnvSurface, x0: float, y0: float) -> tuple[np.ndarray, np.ndarray]:
        """(centre, half-size) of the part of the surface's bounding box within reach."""
        polygon = surface.patch.local_vertices()
        low = np.maximum(polygon.min(axis=0), [x0 - self.reach, y0 - self.reach])
        high = np.minimum(polygon.max(axis=0), [x0 + self.reach, y0 + self.reach])
        empty = low > high  # the body is out of reach: the box edge nearest to it
        nearest = np.clip([x0, y0], polygon.min(axis=0), polygon.max(axis=0))
        low, high = np.where(empty, nearest, low), np.where(empty, nearest, high)
        return (low + high) / 2, (high - low) / 2

    def _current(
        self, robot: Robot, data: pin.Data, surface: EnvSurface, robot_surface: str
    ) -> Pose:
        placement = robot.surface_placement(data, robot_surface)
        pose, _, _ = surface.from_world(placement.translation, placement.rotation)
        return pose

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
        x0, y0, yaw0 = self._current(robot, data, surface, r)
        centre, half = self._window(surface, x0, y0)
        xy = surface.clamp(centre + where[:2] * half, placement_margin(robot, r, surface))
        yaw = _wrap(yaw0 + float(where[2]) * self.yaw_range)
        return AddContact(r, surface.name, (float(xy[0]), float(xy[1]), yaw))

    def where(
        self, robot: Robot, scene: Scene, data: pin.Data, move: AddContact, pose: Pose
    ) -> np.ndarray:
        """The ``where`` (float32, clipped to [-1, 1]) that aims ``move`` at ``pose``: the
        inverse of :meth:`move` inside the window."""
        surface = scene.surfaces[move.env_surface]
        x0, y0, yaw0 = self._current(robot, data, surface, move.robot_surface)
        centre, half = self._window(surface, x0, y0)
        uv = np.divide(np.asarray(pose[:2]) - centre, half, out=np.zeros(2), where=half > 1e-9)
        w = _wrap(pose[2] - yaw0) / self.yaw_range
        return np.clip(np.append(uv, w), -1.0, 1.0).astype(np.float32)
