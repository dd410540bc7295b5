"""Environment surfaces and obstacles: convex planar polygons and boxes in the world."""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property

import numpy as np
from numpy.typing import ArrayLike

from mc_gym.contact import ContactPatch
from mc_gym.contact.polyhedra import halfplanes_from_polygon
from mc_gym.stance import Pose

__all__ = ["Box", "EnvSurface", "contact_rotation"]


@dataclass(frozen=True, eq=False)
class EnvSurface:
    """A convex planar polygon of the environment the robot may touch.

    Attributes:
        name: surface name.
        vertices: (N, 3) world [m], counter-clockwise seen from the side ``normal``
            points to (either winding accepted, stored CCW).
        normal: unit normal pointing out of the environment, towards the robot.
        mu: friction coefficient.
        graspable: whether a gripper can close on it (bilateral contact).
        tags: free labels used by ``allowed_pairs`` rules (``walkable``, ``step``...).
        thickness: depth [m] of the slab under the polygon in simulation.
        patch: the polygon as a :class:`~mc_gym.contact.ContactPatch` (its frame:
            origin at the centroid, t along the first edge).
    """

    name: str
    vertices: np.ndarray
    normal: np.ndarray
    mu: float = 0.7
    graspable: bool = False
    tags: tuple[str, ...] = ()
    thickness: float = 0.05
    patch: ContactPatch = field(init=False, repr=False)

    def __post_init__(self) -> None:
        patch = ContactPatch(self.vertices, self.normal, self.mu, self.graspable)
        object.__setattr__(self, "patch", patch)
        object.__setattr__(self, "vertices", patch.vertices)
        object.__setattr__(self, "normal", patch.normal)
        object.__setattr__(self, "mu", patch.mu)
        object.__setattr__(self, "tags", tuple(self.tags))

    @property
    def rotation(self) -> np.ndarray:
        """Surface frame (t, b, n) as the columns of a rotation."""
        return self.patch.rotation

    @property
    def center(self) -> np.ndarray:
        """Origin of the surface frame [m]."""
        return self.patch.center

    def to_world(self, pose: Pose) -> tuple[np.ndarray, np.ndarray]:
        r"""World position and rotation of a robot surface frame at ``pose`` on this surface.

        The robot surface's outward normal opposes this surface's normal:
        :math:`R = R_e R_z(\text{yaw}) \operatorname{diag}(1, -1, -1)`.
        """
        x, y, yaw = pose
        R = self.rotation
        position = self.center + x * R[:, 0] + y * R[:, 1]
        return position, contact_rotation(R, yaw)

    def from_world(self, position: ArrayLike, rotation: ArrayLike) -> tuple[Pose, float, float]:
        """Pose on this surface of a robot surface frame, with its plane and normal errors.

        Returns:
            ((x, y, yaw), distance of the origin to the plane [m], angle between the
            robot surface normal and the opposite of this normal [rad]).
        """
        p = np.asarray(position, dtype=float)
        Rr = np.asarray(rotation, dtype=float)
        x, y, yaw = self.planar_pose(p, Rr[:, 0])
        tilt = float(np.arccos(np.clip(-Rr[:, 2] @ self.normal, -1.0, 1.0)))
        return (float(x), float(y), float(yaw)), float((p - self.center) @ self.normal), tilt

    def planar_pose(self, position: np.ndarray, x_axis: np.ndarray) -> np.ndarray:
        """(x, y, yaw) on this surface of a robot surface frame with world origin
        ``position`` and x axis ``x_axis``: the origin's coordinates along the surface's
        axes (t, b), and the angle of the x axis projected on them."""
        R = self.rotation
        offset = position - self.center
        return np.array(
            [R[:, 0] @ offset, R[:, 1] @ offset, np.arctan2(R[:, 1] @ x_axis, R[:, 0] @ x_axis)]
        )

    @cached_property
    def halfplanes(self) -> tuple[np.ndarray, np.ndarray]:
        """The polygon as ``outward @ xy <= offsets`` in the surface frame: (K, 2), (K,)."""
        return halfplanes_from_polygon(self.patch.local_vertices())

    def contains(self, points: ArrayLike, margin: float = 0.0) -> bool:
        """Whether points (M, 3) project inside the polygon, ``margin`` [m] from its edges."""
        local = (np.asarray(points, dtype=float).reshape(-1, 3) - self.center) @ self.rotation[
            :, :2
        ]
        outward, offsets = self.halfplanes
        return bool(np.all(local @ outward.T <= offsets - margin + 1e-9))

    def clamp(self, xy: ArrayLike, margin: float = 0.0) -> np.ndarray:
        """A point of the polygon shrunk by ``margin`` [m] near ``xy``, in the surface frame
        (alternating projections on the violated half-planes; ``xy`` itself when inside)."""
        outward, offsets = self.halfplanes
        point = np.array(xy, dtype=float)
        for _ in range(8):
            excess = outward @ point - (offsets - margin)
            worst = int(np.argmax(excess))
            if excess[worst] <= 0.0:
                break
            point = point - excess[worst] * outward[worst]
        return point

    def distance(self, point: ArrayLike) -> float:
        """Distance [m] from a world point to the polygon."""
        p = np.asarray(point, dtype=float) - self.center
        R = self.rotation
        xy = self.clamp(R[:, :2].T @ p)
        return float(np.linalg.norm(p - R[:, :2] @ xy))


def contact_rotation(surface_rotation: np.ndarray, yaw: float) -> np.ndarray:
    """Rotation of a robot surface frame lying at ``yaw`` on an environment surface."""
    c, s = np.cos(yaw), np.sin(yaw)
    Rz = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    return surface_rotation @ Rz @ np.diag([1.0, -1.0, -1.0])


@dataclass(frozen=True, eq=False)
class Box:
    """A box obstacle (or the solid under a surface).

    Attributes:
        name: obstacle name.
        center: world position [m].
        half_extents: half sizes along the box axes [m].
        rotation: (3, 3) box axes in the world.
    """

    name: str
    center: np.ndarray
    half_extents: np.ndarray
    rotation: np.ndarray = field(default_factory=lambda: np.eye(3))

    def __post_init__(self) -> None:
        object.__setattr__(self, "center", np.asarray(self.center, dtype=float))
        object.__setattr__(self, "half_extents", np.asarray(self.half_extents, dtype=float))
        object.__setattr__(self, "rotation", np.asarray(self.rotation, dtype=float))

    def corners(self) -> np.ndarray:
        """The eight corners (8, 3) [m]."""
        signs = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)])
        return self.center + (signs * self.half_extents) @ self.rotation.T
