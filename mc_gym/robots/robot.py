"""Humanoid models from example-robot-data: pinocchio model, collisions, limits, surfaces."""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property, lru_cache
from pathlib import Path
from typing import Any

import coal
import numpy as np
import pinocchio as pin
import yaml

from mc_gym.config_files import config_dir
from mc_gym.exceptions import InvalidConfigurationError, RobotError
from mc_gym.robots.robot_surface import RobotSurface

__all__ = [
    "ROBOT_SURFACE_NAMES",
    "Robot",
    "list_robots",
    "load_robot",
    "pad_name",
    "robots_data_dir",
]

ROBOT_SURFACE_NAMES = (
    "left_foot",
    "right_foot",
    "left_hand",
    "right_hand",
    "left_knee",
    "right_knee",
    "left_forearm",
    "right_forearm",
    "seat",
    "left_foot_arch",
    "right_foot_arch",
)
CONFIG_DIR = config_dir("robots")


def robots_data_dir() -> Path:
    """The ``robots`` folder of the example-robot-data wheel."""
    import sysconfig

    for key in ("purelib", "platlib"):
        path = Path(sysconfig.get_paths()[key]) / "cmeel.prefix/share/example-robot-data/robots"
        if path.is_dir():
            return path
    raise RobotError("example-robot-data is not installed: pip install example-robot-data")


@dataclass(frozen=True, eq=False)
class Robot:
    """A floating-base humanoid.

    Attributes:
        name: robot name (``g1``, ``talos``).
        model: pinocchio model with a free-flyer root; q = [xyz, quaternion xyzw, joints].
        collision_model: convex collision pieces per link (coal), for IK and control.
        urdf: the URDF file the model was built from (also MuJoCo's source).
        surfaces: robot surfaces by name (:data:`ROBOT_SURFACE_NAMES`).
        postures: named joint configurations (``stand``, ``sit``, ...) as full q
            with the base at the origin.
        posture_contacts: the robot surfaces each posture rests on.
    """

    name: str
    model: pin.Model
    collision_model: pin.GeometryModel
    urdf: Path
    surfaces: dict[str, RobotSurface]
    postures: dict[str, np.ndarray]
    posture_contacts: dict[str, tuple[str, ...]] = field(default_factory=dict)

    @property
    def q_home(self) -> np.ndarray:
        """The standing posture."""
        return self.postures["stand"].copy()

    @cached_property
    def mass(self) -> float:
        """Total mass [kg]."""
        return float(sum(inertia.mass for inertia in self.model.inertias))

    @property
    def joint_names(self) -> list[str]:
        """Actuated joint names in configuration order (after the free flyer)."""
        return list(self.model.names)[2:]

    def check_configuration(self, q: Any, field_name: str = "q") -> np.ndarray:
        """q as a float array of size nq with finite values and a unit quaternion."""
        q = np.asarray(q, dtype=float)
        if q.shape != (self.model.nq,):
            raise InvalidConfigurationError(
                f"{field_name} must have shape ({self.model.nq},) for {self.name}, got {q.shape}"
            )
        bad = np.flatnonzero(~np.isfinite(q))
        if bad.size:
            raise InvalidConfigurationError(
                f"{field_name} must be finite, got {q[bad[0]]} at index {bad[0]}"
            )
        if abs(np.linalg.norm(q[3:7]) - 1.0) > 1e-6:
            raise InvalidConfigurationError(
                f"{field_name}[3:7] must be a unit quaternion (x y z w), got norm "
                f"{np.linalg.norm(q[3:7]):.6f}"
            )
        return q

    def surface_placement(self, data: pin.Data, name: str) -> pin.SE3:
        """World pose of a robot surface frame, after ``pin.framesForwardKinematics``."""
        surface = self.surfaces[name]
        return data.oMf[self.model.getFrameId(surface.frame)] * surface.placement

    def surface_vertices(self, data: pin.Data, name: str) -> np.ndarray:
        """World vertices (N, 3) of a robot surface, after frame kinematics."""
        surface = self.surfaces[name]
        oMf = data.oMf[self.model.getFrameId(surface.frame)]
        return surface.vertices @ oMf.rotation.T + oMf.translation

    @cached_property
    def surface_joints(self) -> dict[str, int]:
        """Per robot surface, the pinocchio joint that moves its link."""
        return {
            name: int(self.model.frames[self.model.getFrameId(s.frame)].parentJoint)
            for name, s in self.surfaces.items()
        }

    @cached_property
    def body_mates(self) -> dict[str, frozenset[str]]:
        """Per robot surface, the other surfaces on its rigid body (a sole and its arch):
        one body makes one contact at a time."""
        joint = self.surface_joints
        return {
            name: frozenset(o for o in joint if o != name and joint[o] == joint[name])
            for name in joint
        }

    @cached_property
    def scratch_data(self) -> pin.Data:
        """A pinocchio Data reused by the library's computations (one costs ~0.3 ms to
        create). Calls that use it run one after the other: do not share a robot between
        threads (processes are fine)."""
        return self.model.createData()

    def com(self, q: np.ndarray) -> np.ndarray:
        """Centre of mass [m] at configuration q."""
        return np.array(pin.centerOfMass(self.model, self.scratch_data, q))


def list_robots() -> list[str]:
    """Names of the robots with a file in ``configs/robots``."""
    return sorted(path.stem for path in CONFIG_DIR.glob("*.yaml"))


def _read_config(name: str) -> dict[str, Any]:
    path = CONFIG_DIR / f"{name}.yaml"
    if not path.is_file():
        raise RobotError(f"unknown robot {name!r}; available: {', '.join(list_robots())}")
    with path.open() as stream:
        config = yaml.safe_load(stream)
    for key in ("urdf", "surfaces", "postures"):
        if key not in config:
            raise RobotError(f"{path}: missing field {key!r}")
    return config


def _posture(model: pin.Model, joints: dict[str, float], where: str) -> np.ndarray:
    q = pin.neutral(model)
    for joint, value in (joints or {}).items():
        if not model.existJointName(joint):
            raise RobotError(f"{where}: unknown joint {joint!r}")
        index = model.joints[model.getJointId(joint)].idx_q
        q[index] = float(value)
    return q


PAD_HALF_THICKNESS = 0.001  # [m] of the box pad under each robot surface


def surface_pad(surface: RobotSurface) -> tuple[np.ndarray, pin.SE3]:
    """Half extents and placement (in the surface's frame) of a robot surface's pad:
    a thin box on its polygon's rectangle, just inside the surface plane. Collision
    models (coal and MuJoCo's) carry it, so that the polygon the planner and the
    controller balance on is the one that touches (visual soles are wider than the
    URDF's collision meshes); a rolling pad's is a sphere in MuJoCo
    (:func:`rolling_pad`)."""
    middle, half = _rectangle(surface)
    centre = np.append(middle, -PAD_HALF_THICKNESS)
    return np.append(half, PAD_HALF_THICKNESS), pin.SE3(np.eye(3), centre)


def _rectangle(surface: RobotSurface) -> tuple[np.ndarray, np.ndarray]:
    """The middle and half sides of a robot surface's polygon's bounding rectangle, in
    its frame (2D)."""
    polygon = surface.local_polygon()
    half = 0.5 * np.ptp(polygon, axis=0)
    return polygon.min(axis=0) + half, half


def rolling_pad(surface: RobotSurface) -> tuple[float, pin.SE3]:
    """Radius and placement (in the surface's frame) of the sphere that is a rolling
    pad's (``RobotSurface.rolling``) contact body in MuJoCo: its lowest point on the
    surface frame's origin, the radius the polygon's rectangle's smaller half side (the
    sphere stays under the polygon). The point contact the planner and the controller
    hold pivots there; a box pad tilted on its edge touched 1-2 cm aside and 5 mm above
    its centre (a crawl's first step slid; with the sphere it went to the ninth). Inside
    the link, the sphere and the planner's box pad have the same outside."""
    radius = float(_rectangle(surface)[1].min())
    return radius, pin.SE3(np.eye(3), np.array([0.0, 0.0, -radius]))


def padded_surfaces(surfaces: dict[str, RobotSurface]) -> list[str]:
    """The robot surfaces with a pad of their own: one that lies within another surface
    of its frame (an arch in its sole) rests on that surface's pad, so that the
    simulator sees one contact body, not two overlapping ones."""

    def inside(inner: RobotSurface, outer: RobotSurface) -> bool:
        local = (inner.vertices - outer.placement.translation) @ outer.placement.rotation
        lo, hi = outer.local_polygon().min(axis=0), outer.local_polygon().max(axis=0)
        in_plane = np.abs(local[:, 2]).max() < 1e-6
        return bool(
            in_plane and np.all(local[:, :2] >= lo - 1e-9) and np.all(local[:, :2] <= hi + 1e-9)
        )

    return [
        name
        for name, s in surfaces.items()
        if not any(
            o.frame == s.frame and other != name and inside(s, o) for other, o in surfaces.items()
        )
    ]


def pad_name(surfaces: dict[str, RobotSurface], name: str) -> str:
    """The collision piece that makes a robot surface's contacts (in coal's model and
    MuJoCo's): ``pad_<name>``, or the pad of the surface of its frame it lies within
    (an arch rests on its sole's pad: :func:`padded_surfaces`)."""
    padded = padded_surfaces(surfaces)
    if name in padded:
        return f"pad_{name}"
    frame = surfaces[name].frame
    return next(f"pad_{other}" for other in padded if surfaces[other].frame == frame)


def _add_pads(
    model: pin.Model, geometry: pin.GeometryModel, surfaces: dict[str, RobotSurface]
) -> None:
    for name in padded_surfaces(surfaces):
        surface = surfaces[name]
        frame = model.frames[model.getFrameId(surface.frame)]
        half, local = surface_pad(surface)
        placement = frame.placement * surface.placement * local
        pad = pin.GeometryObject(f"pad_{name}", frame.parentJoint, placement, coal.Box(*(2 * half)))
        pad.parentFrame = model.getFrameId(surface.frame)
        geometry.addGeometryObject(pad)


def _convex_collision_model(model: pin.Model, urdf: Path, package_dir: Path) -> pin.GeometryModel:
    geometry = pin.buildGeomFromUrdf(
        model, str(urdf), pin.GeometryType.COLLISION, package_dirs=[str(package_dir)]
    )
    for geom in geometry.geometryObjects:
        mesh = geom.geometry
        if hasattr(mesh, "buildConvexHull"):  # a coal BVH mesh: keep its convex hull
            # The hull proper (qhull), not the mesh's own polygons, so that GJK's
            # support function sees a convex body.
            mesh.buildConvexHull(True, "Qt")
            geom.geometry = mesh.convex
    return geometry


@lru_cache(maxsize=8)
def load_robot(name: str = "g1", hands: bool = False) -> Robot:
    """Load a humanoid by name (cached: treat the returned model as read-only).

    Args:
        name: ``g1`` (Unitree G1, 29 DoF) or ``talos`` (PAL Talos).
        hands: for G1, the variant with dexterous hands (for grasping scenarios); its
            hand surfaces come from ``hand_variant_surfaces`` in the robot file.

    Returns:
        The robot, with its surfaces and named postures from ``configs/robots``.
    """
    config = _read_config(name)
    data_dir = robots_data_dir()
    key = "urdf_with_hands" if hands and "urdf_with_hands" in config else "urdf"
    urdf = data_dir / config[key]
    model = pin.buildModelFromUrdf(str(urdf), pin.JointModelFreeFlyer())
    model.armature[6:] = float(config.get("armature", 0.0))  # in M (CRBA) and in MuJoCo
    # example-robot-data mesh paths read package://example-robot-data/robots/...
    collision = _convex_collision_model(model, urdf, data_dir.parents[1])
    specs = dict(config["surfaces"])
    if key == "urdf_with_hands":  # the hand links differ: so do the hand surfaces
        specs.update(config.get("hand_variant_surfaces", {}))
    surfaces = {}
    for surface_name, spec in specs.items():
        if not model.existFrame(spec["frame"]):
            raise RobotError(
                f"{name}.yaml: surfaces.{surface_name}.frame: unknown frame {spec['frame']!r}"
            )
        surfaces[surface_name] = RobotSurface(
            surface_name,
            spec["frame"],
            spec["vertices"],
            bool(spec.get("bilateral", False)),
            bool(spec.get("rolling", False)),
        )
    missing = sorted(set(ROBOT_SURFACE_NAMES) - set(surfaces))
    if missing:
        raise RobotError(f"{name}.yaml: surfaces: missing {', '.join(missing)}")
    _add_pads(model, collision, surfaces)
    postures = {
        posture: _posture(model, joints, f"{name}.yaml: postures.{posture}")
        for posture, joints in config["postures"].items()
    }
    if "stand" not in postures:
        raise RobotError(f"{name}.yaml: postures: missing 'stand'")
    contacts = {k: tuple(v) for k, v in config.get("posture_contacts", {}).items()}
    return Robot(name, model, collision, urdf, surfaces, postures, contacts)
