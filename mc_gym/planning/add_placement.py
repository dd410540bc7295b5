r"""Where an added contact is aimed: the continuous part of a move, as a task's action
writes it.

With :math:`(x_0, y_0, \psi_0)` the pose the robot surface has now, projected on the
target surface, and :math:`[x_-, x_+] \times [y_-, y_+]` the surface polygon's bounding
box in its own frame, ``where`` :math:`= (u, v, w) \in [-1, 1]^3` aims the add at

.. math::

    x = \bar x + u\,\delta_x, \quad [\bar x - \delta_x, \bar x + \delta_x]
        = [x_-, x_+] \cap [x_0 - \rho, x_0 + \rho]

(and the same for :math:`y`), moved into the polygon shrunk by the robot surface's
radius, and :math:`\psi = \psi_0 + w\,\psi_{\max}`: ``where`` spans the part of the
surface within the reach :math:`\rho` of the body, whatever the surface's size.

The stance search writes its targets the same way (rounded to float32 ``where``, as an
action holds them), so a task that replays a plan solves the very IK-and-statics
problems the search solved.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from mc_gym.exceptions import TaskConfigError
from mc_gym.robots import CAPABILITIES, Robot
from mc_gym.scenes import EnvSurface
from mc_gym.stance import Pose

__all__ = ["AddPlacement"]


def wrap_angle(angle: float) -> float:
    """``angle`` [rad] in [-π, π)."""
    return float((angle + np.pi) % (2.0 * np.pi) - np.pi)


def placement_margin(robot: Robot, robot_surface: str, surface: EnvSurface) -> float:
    """How far [m] inside a surface's edges an added contact's target goes: the whole
    robot polygon must fit at any yaw (its circumscribed radius), unless a gripper holds
    the surface (its centre is enough)."""
    body = robot.surfaces[robot_surface]
    if body.bilateral and surface.graspable:
        return 0.005
    return float(np.linalg.norm(body.local_polygon(), axis=1).max())


def clamp_target(surface: EnvSurface, xy: np.ndarray, margin: float) -> np.ndarray:
    """A target near ``xy`` in the surface frame, ``margin`` inside the polygon's edges
    (:meth:`EnvSurface.clamp`). On a surface narrower than twice the margin the shrunk
    polygon is empty and the projections end where they stop, which on one narrower
    than the margin itself is off the surface (a foot's arch, radius 4.1 cm, on a 4 cm
    rung: every target was rejected and the ladder's search never put a foot on a rung);
    such a target goes onto the surface's middle line instead (the margin no deeper
    than the centre lies from the nearest edge), and the IK-and-statics solve, which
    keeps the whole polygon on the surface, turns the body to fit or fails."""
    point = surface.clamp(xy, margin)
    outward, offsets = surface.halfplanes  # the surface frame's origin: the centroid
    if np.all(outward @ point <= offsets + 1e-9):
        return point
    return surface.clamp(xy, min(margin, float(offsets.min())))


@dataclass(frozen=True)
class AddPlacement:
    """The window of targets an add may aim at, and ``where`` ↔ target.

    Attributes:
        reach: ρ, half-size of the part of a surface ``where`` spans [m].
        yaw_range: ψ_max, the yaw ``where`` spans either side of the current one [rad].
    """

    reach: float = CAPABILITIES.reach
    yaw_range: float = math.pi / 4

    def __post_init__(self) -> None:
        for name in ("reach", "yaw_range"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0):
                raise TaskConfigError(f"{name} must be positive, got {value}")

    @staticmethod
    def current(robot: Robot, data: pin.Data, surface: EnvSurface, robot_surface: str) -> Pose:
        """(x₀, y₀, ψ₀): the robot surface's pose projected on ``surface`` (``data`` holds
        the frame placements)."""
        placement = robot.surface_placement(data, robot_surface)
        pose, _, _ = surface.from_world(placement.translation, placement.rotation)
        return pose

    def window(self, surface: EnvSurface, x0: float, y0: float) -> tuple[np.ndarray, np.ndarray]:
        """(centre, half-size) of the part of the surface's bounding box within reach."""
        polygon = surface.patch.local_vertices()
        low = np.maximum(polygon.min(axis=0), [x0 - self.reach, y0 - self.reach])
        high = np.minimum(polygon.max(axis=0), [x0 + self.reach, y0 + self.reach])
        empty = low > high  # the body is out of reach: the box edge nearest to it
        nearest = np.clip([x0, y0], polygon.min(axis=0), polygon.max(axis=0))
        low, high = np.where(empty, nearest, low), np.where(empty, nearest, high)
        return (low + high) / 2, (high - low) / 2

    def target(
        self,
        robot: Robot,
        data: pin.Data,
        surface: EnvSurface,
        robot_surface: str,
        where: np.ndarray,
    ) -> Pose:
        """The pose on ``surface`` that ``where`` aims ``robot_surface`` at."""
        x0, y0, yaw0 = self.current(robot, data, surface, robot_surface)
        centre, half = self.window(surface, x0, y0)
        xy = clamp_target(
            surface,
            centre + np.asarray(where[:2], dtype=float) * half,
            placement_margin(robot, robot_surface, surface),
        )
        return float(xy[0]), float(xy[1]), wrap_angle(yaw0 + float(where[2]) * self.yaw_range)

    def where(
        self, robot: Robot, data: pin.Data, surface: EnvSurface, robot_surface: str, pose: Pose
    ) -> np.ndarray:
        """The float32 ``where`` that aims ``robot_surface`` at ``pose`` (the inverse of
        :meth:`target` inside the window; outside it, a component beyond ±1)."""
        x0, y0, yaw0 = self.current(robot, data, surface, robot_surface)
        centre, half = self.window(surface, x0, y0)
        offset = np.asarray(pose[:2], dtype=float) - centre
        uv = np.divide(offset, half, out=np.zeros(2), where=half > 1e-9)
        uv[(half <= 1e-9) & (np.abs(offset) > 1e-9)] = np.inf  # off a collapsed window
        return np.append(uv, wrap_angle(pose[2] - yaw0) / self.yaw_range).astype(np.float32)
