"""Contact polygons fixed on robot links (sole, palm, knee, forearm, seat)."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import pinocchio as pin

from mc_gym.contact import ContactPatch
from mc_gym.exceptions import InvalidPatchError, RobotError

__all__ = ["RobotSurface"]


def newell_normal(vertices: np.ndarray) -> np.ndarray:
    """Unit normal of a planar polygon from its winding (Newell's method)."""
    nxt = np.roll(vertices, -1, axis=0)
    normal = np.cross(vertices, nxt).sum(axis=0)
    norm = np.linalg.norm(normal)
    if norm < 1e-12:
        raise InvalidPatchError("polygon has no area: its vertices are collinear")
    return normal / norm


@dataclass(frozen=True, eq=False)
class RobotSurface:
    """A convex planar polygon fixed in a pinocchio frame of the robot.

    Attributes:
        name: surface name, the same on every robot (``left_foot``, ...).
        frame: pinocchio frame the vertices are expressed in.
        vertices: (N, 3) [m] in that frame, counter-clockwise seen from outside the
            robot, so that the winding's normal points out of the robot.
        bilateral: True for a gripper, which can also pull (§3.2 item 4).
        rolling: True for a pad on a rounded link (a knee, an elbow) that may pivot on
            its surface about its centre, up to ``pad_tilt`` off flat
            (:mod:`~mc_gym.robots.capabilities`): a point contact, for the IK-and-statics
            solver and for the whole-body controller alike.
        placement: the surface frame in ``frame``: origin at the centroid, axes
            (t, b, n) with t along the first edge and n the outward normal.
    """

    name: str
    frame: str
    vertices: np.ndarray
    bilateral: bool = False
    rolling: bool = False
    placement: pin.SE3 = field(init=False, repr=False)

    def __post_init__(self) -> None:
        vertices = np.array(self.vertices, dtype=float)
        try:
            normal = newell_normal(vertices) if vertices.ndim == 2 else np.zeros(3)
            patch = ContactPatch(vertices, normal, 1.0)
        except InvalidPatchError as error:
            raise RobotError(f"robot surface {self.name!r}: {error}") from None
        if not np.allclose(patch.vertices, vertices):
            raise RobotError(
                f"robot surface {self.name!r}: vertices must be counter-clockwise seen from "
                "outside the robot"
            )
        vertices.setflags(write=False)
        object.__setattr__(self, "vertices", vertices)
        object.__setattr__(self, "placement", pin.SE3(patch.rotation, patch.center))

    def local_polygon(self) -> np.ndarray:
        """Vertices in the surface frame, (N, 2) [m] (their z is 0)."""
        return (self.vertices - self.placement.translation) @ self.placement.rotation[:, :2]
