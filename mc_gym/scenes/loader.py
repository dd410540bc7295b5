"""Scene files: parse ``configs/scenes/<name>.yaml`` (and procedural generators) into a Scene.

A scene file holds ``name``, ``description``, ``robot``, ``surfaces``, ``obstacles``,
``start``, ``goal`` and ``allowed_pairs``; a procedural one names a ``generator`` in
:mod:`mc_gym.scenes.generators` and its default ``parameters``, and the generator,
given a seeded random generator and the parameters, returns any of those fields.
"""

from __future__ import annotations

import inspect
from pathlib import Path
from typing import Any

import numpy as np
import pinocchio as pin
import yaml
from scipy.spatial.transform import Rotation

from mc_gym.contact import StaticEquilibriumRegion
from mc_gym.exceptions import McGymError, SceneError
from mc_gym.robots import Robot, load_robot
from mc_gym.scenes import generators
from mc_gym.scenes.env_surface import Box, EnvSurface
from mc_gym.scenes.scene import Goal, Scene, contact_patches
from mc_gym.stance import Contact, Stance

__all__ = ["SCENES_DIR", "list_scenes", "load_scene"]

SCENES_DIR = Path(__file__).resolve().parents[2] / "configs" / "scenes"
PLACEMENT_TOL = 5e-3  # [m] distance of a start contact to its surface plane
TILT_TOL = np.deg2rad(3.0)  # [rad] angle between a start contact's normal and its surface's


def list_scenes() -> list[str]:
    """Names of the built-in scenarios."""
    return sorted(path.stem for path in SCENES_DIR.glob("*.yaml"))


class _Reader:
    """Field access that names the file and the field in every error."""

    def __init__(self, source: str) -> None:
        self.source = source

    def error(self, where: str, message: str) -> SceneError:
        return SceneError(f"{self.source}: {where}: {message}")

    def get(self, mapping: Any, key: str, where: str, default: Any = ...) -> Any:
        if not isinstance(mapping, dict):
            raise self.error(where, f"must be a mapping, got {mapping!r}")
        if key not in mapping:
            if default is ...:
                raise self.error(f"{where}.{key}" if where else key, "missing field")
            return default
        return mapping[key]

    def vector(self, value: Any, size: int, where: str) -> np.ndarray:
        array = np.asarray(value, dtype=float) if _is_numeric(value) else None
        if array is None or array.shape != (size,) or not np.all(np.isfinite(array)):
            raise self.error(where, f"must be {size} finite numbers, got {value!r}")
        return array


def _is_numeric(value: Any) -> bool:
    try:
        np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        return False
    return True


def _rotation(reader: _Reader, spec: dict, where: str) -> np.ndarray:
    rpy = reader.vector(spec.get("rpy", [0.0, 0.0, 0.0]), 3, f"{where}.rpy")
    return Rotation.from_euler("xyz", rpy).as_matrix()


def _surface(reader: _Reader, spec: Any, index: int) -> EnvSurface:
    where = f"surfaces[{index}]"
    name = reader.get(spec, "name", where)
    where = f"surfaces[{index}] ({name})"
    mu = float(spec.get("mu", 0.7))
    graspable = bool(spec.get("graspable", False))
    tags = tuple(str(tag) for tag in spec.get("tags", ()))
    try:
        if "box" in spec:
            box_spec = spec["box"]
            R = _rotation(reader, box_spec, f"{where}.box")
            top = reader.vector(
                reader.get(box_spec, "center", f"{where}.box"), 3, f"{where}.box.center"
            )
            size = reader.vector(
                reader.get(box_spec, "size", f"{where}.box"), 3, f"{where}.box.size"
            )
            if np.any(size <= 0):
                raise reader.error(f"{where}.box.size", f"must be positive, got {size.tolist()}")
            half = size / 2
            corners = np.array([[-1, -1], [1, -1], [1, 1], [-1, 1]]) * half[:2]
            vertices = top + corners @ R[:, :2].T
            # The box itself is the slab under its top face.
            return EnvSurface(name, vertices, R[:, 2], mu, graspable, tags, float(size[2]))
        polygon = np.asarray(reader.get(spec, "polygon", where), dtype=float)
        normal = spec.get("normal")
        if normal is None:
            from mc_gym.robots.robot_surface import newell_normal

            normal = newell_normal(polygon)
        thickness = float(spec.get("thickness", 0.05))
        return EnvSurface(name, polygon, normal, mu, graspable, tags, thickness)
    except McGymError as error:
        if isinstance(error, SceneError):
            raise
        raise reader.error(where, str(error)) from None


def _obstacle(reader: _Reader, spec: Any, index: int) -> Box:
    where = f"obstacles[{index}]"
    name = reader.get(spec, "name", where)
    center = reader.vector(reader.get(spec, "center", where), 3, f"{where}.center")
    size = reader.vector(reader.get(spec, "size", where), 3, f"{where}.size")
    if np.any(size <= 0):
        raise reader.error(f"{where}.size", f"must be positive, got {size.tolist()}")
    return Box(name, center, size / 2, _rotation(reader, spec, where))


def _allowed_pairs(
    reader: _Reader, rules: Any, robot: Robot, surfaces: dict[str, EnvSurface]
) -> tuple[tuple[str, str], ...]:
    pairs: list[tuple[str, str]] = []
    for index, rule in enumerate(rules or ()):
        where = f"allowed_pairs[{index}]"
        robot_surfaces = reader.get(rule, "robot", where)
        for name in robot_surfaces:
            if name not in robot.surfaces:
                raise reader.error(f"{where}.robot", f"unknown robot surface {name!r}")
        names = list(rule.get("surfaces", ()))
        for name in names:
            if name not in surfaces:
                raise reader.error(f"{where}.surfaces", f"unknown surface {name!r}")
        tags = set(rule.get("tags", ()))
        names += [n for n, s in surfaces.items() if tags & set(s.tags) and n not in names]
        if not names:
            raise reader.error(where, "selects no surface (give surfaces or tags)")
        pairs += [(r, s) for r in robot_surfaces for s in names if (r, s) not in pairs]
    return tuple(pairs)


def _pair(values: np.ndarray) -> tuple[float, float]:
    return float(values[0]), float(values[1])


def _goal(reader: _Reader, spec: Any, surfaces: dict[str, EnvSurface]) -> Goal:
    robot_surfaces = tuple(reader.get(spec, "robot_surfaces", "goal"))
    names = tuple(reader.get(spec, "surfaces", "goal"))
    for name in names:
        if name not in surfaces:
            raise reader.error("goal.surfaces", f"unknown surface {name!r}")
    com = spec.get("com", {}) or {}
    center = com.get("center")
    return Goal(
        robot_surfaces,
        names,
        bool(spec.get("exclusive", False)),
        None if center is None else _pair(reader.vector(center, 2, "goal.com.center")),
        float(com.get("radius", 0.3)),
        None if com.get("min_height") is None else float(com["min_height"]),
    )


def place_start(
    reader: _Reader, robot: Robot, surfaces: dict[str, EnvSurface], spec: Any
) -> tuple[Stance, np.ndarray]:
    """Place a named posture rigidly on the start contacts.

    ``contacts`` is a list of ``{robot, env}`` or, to rest every contact surface of
    the posture (``posture_contacts`` of the robot file) on one surface, a mapping
    ``{env, position, heading}``. The first contact anchors the posture: its robot surface is put flat on its
    environment surface at world ``position`` (x, y [m], the height read off the
    surface), the robot turned about the surface normal so that its base's forward
    axis points at world ``heading`` [rad]. Every other listed contact must then lie on its surface (within
    :data:`PLACEMENT_TOL` and :data:`TILT_TOL`, inside its polygon); its pose is read
    off the placed configuration.
    """
    posture = reader.get(spec, "posture", "start")
    if posture not in robot.postures:
        raise reader.error("start.posture", f"unknown posture {posture!r} of {robot.name}")
    items = reader.get(spec, "contacts", "start")
    if isinstance(items, dict):  # every contact of the posture, on one surface
        env = reader.get(items, "env", "start.contacts")
        names = robot.posture_contacts.get(posture)
        if not names:
            raise reader.error(
                "start.contacts", f"posture {posture!r} of {robot.name} lists no contacts"
            )
        items = [{**items, "robot": names[0], "env": env}] + [
            {"robot": n, "env": env} for n in names[1:]
        ]
    if not items:
        raise reader.error("start.contacts", "must list at least one contact")
    parsed = []
    for index, item in enumerate(items):
        where = f"start.contacts[{index}]"
        robot_surface = reader.get(item, "robot", where)
        env_surface = reader.get(item, "env", where)
        if robot_surface not in robot.surfaces:
            raise reader.error(f"{where}.robot", f"unknown robot surface {robot_surface!r}")
        if env_surface not in surfaces:
            raise reader.error(f"{where}.env", f"unknown surface {env_surface!r}")
        parsed.append((robot_surface, env_surface, None))
    anchor_robot, anchor_env, _ = parsed[0]
    anchor = items[0]
    xy = reader.vector(
        reader.get(anchor, "position", "start.contacts[0]"), 2, "start.contacts[0].position"
    )
    heading = float(anchor.get("heading", 0.0))
    q = _anchored(robot, robot.postures[posture], surfaces[anchor_env], anchor_robot, xy, heading)
    data = robot.model.createData()
    pin.framesForwardKinematics(robot.model, data, q)

    contacts = []
    for index, (robot_surface, env_surface, _) in enumerate(parsed):
        surface = surfaces[env_surface]
        placement = robot.surface_placement(data, robot_surface)
        local_pose, distance, tilt = surface.from_world(placement.translation, placement.rotation)
        where = f"start.contacts[{index}]"
        if abs(distance) > PLACEMENT_TOL or tilt > TILT_TOL:
            raise reader.error(
                where,
                f"posture {posture!r} puts {robot_surface} {distance * 1e3:+.1f} mm off {env_surface}"
                f" and {np.rad2deg(tilt):.1f} deg from its normal",
            )
        if not surface.contains(robot.surface_vertices(data, robot_surface)):
            raise reader.error(where, f"{robot_surface} is not inside the polygon of {env_surface}")
        contacts.append(Contact(robot_surface, env_surface, local_pose))
    return Stance(contacts), q


def _anchored(
    robot: Robot,
    posture: np.ndarray,
    surface: EnvSurface,
    robot_surface: str,
    xy: np.ndarray,
    heading: float,
) -> np.ndarray:
    """The posture moved rigidly so that ``robot_surface`` lies on ``surface`` (see place_start)."""
    n = surface.normal
    if abs(n[2]) < 0.2:
        raise SceneError(f"cannot anchor a start posture on the steep surface {surface.name!r}")
    c = surface.center
    point = np.array([xy[0], xy[1], c[2] - (n[0] * (xy[0] - c[0]) + n[1] * (xy[1] - c[1])) / n[2]])
    local = surface.rotation.T @ (point - c)
    q = posture.copy()
    data = robot.model.createData()
    pin.framesForwardKinematics(robot.model, data, q)
    current = robot.surface_placement(data, robot_surface)
    position, rotation = surface.to_world((float(local[0]), float(local[1]), 0.0))
    base = pin.SE3(rotation, position) * current.inverse() * pin.XYZQUATToSE3(q[:7])
    # Turn about the surface normal, through the contact point, to the wanted world heading.
    to_point = pin.SE3(np.eye(3), position)
    for _ in range(3):  # exact on a level surface; converges on a tilted one
        forward = base.rotation[:, 0]
        turn = pin.SE3(
            pin.AngleAxis(heading - np.arctan2(forward[1], forward[0]), n).matrix(), np.zeros(3)
        )
        base = to_point * turn * to_point.inverse() * base
    q[:7] = pin.SE3ToXYZQUAT(base)
    return q


def _static_check(
    reader: _Reader, robot: Robot, surfaces: dict[str, EnvSurface], stance: Stance, q: np.ndarray
) -> None:
    data = robot.model.createData()
    pin.framesForwardKinematics(robot.model, data, q)
    region = StaticEquilibriumRegion(contact_patches(robot, surfaces, stance, data))
    com = robot.com(q)
    if not region.contains(com):
        raise reader.error(
            "start", f"the COM {np.round(com, 3).tolist()} is not in static equilibrium"
        )


def _generated(reader: _Reader, config: dict, seed: int | None, params: dict) -> tuple[dict, dict]:
    name = config["generator"]
    function = getattr(generators, name, None)
    if function is None:
        raise reader.error("generator", f"unknown generator {name!r}")
    defaults = dict(config.get("parameters", {}) or {})
    accepted = set(inspect.signature(function).parameters) - {"rng"}
    for key in params:
        if key not in accepted:
            raise SceneError(
                f"{reader.source}: parameters: unknown parameter {key!r} "
                f"(accepted: {', '.join(sorted(accepted))})"
            )
    used = {**defaults, **params}
    rng = np.random.default_rng(0 if seed is None else seed)
    return {**config, **function(rng, **used)}, used


def scene_description(name: str) -> str:
    """The one-line description of a built-in scenario, without building it."""
    with (SCENES_DIR / f"{name}.yaml").open() as stream:
        return str(yaml.safe_load(stream).get("description", ""))


def load_scene(
    name_or_path: str | Path, seed: int | None = None, robot: str | None = None, **params: Any
) -> Scene:
    """Load a built-in scenario by name, or a scene file by path.

    Args:
        name_or_path: a name from :func:`list_scenes` or a path to a YAML file.
        seed: seed of the procedural parameters (None is seed 0: every call gives
            the same scene).
        robot: robot name (default: the scene file's ``robot``, else ``g1``).
        params: scenario parameters overriding the file's ``parameters``.

    Returns:
        The scene, with its start configuration placed and checked.

    Raises:
        SceneError: a missing or malformed field, naming file, field and value.
    """
    path = Path(name_or_path)
    if not path.suffix:
        path = SCENES_DIR / f"{name_or_path}.yaml"
        if not path.is_file():
            raise SceneError(
                f"unknown scene {str(name_or_path)!r}; available: {', '.join(list_scenes())}"
            )
    reader = _Reader(str(path))
    try:
        with path.open() as stream:
            config = yaml.safe_load(stream)
    except (OSError, yaml.YAMLError) as error:
        raise SceneError(f"{path}: cannot read: {error}") from None
    if not isinstance(config, dict):
        raise reader.error("", "a scene file is a mapping")
    used = dict(config.get("parameters", {}) or {})
    if "generator" in config:
        config, used = _generated(reader, config, seed, params)
    elif params:
        raise reader.error("parameters", f"this scene takes none, got {sorted(params)}")
    robot_name = robot or config.get("robot", "g1")
    robot_model = load_robot(robot_name)

    surfaces: dict[str, EnvSurface] = {}
    for index, spec in enumerate(reader.get(config, "surfaces", "")):
        surface = _surface(reader, spec, index)
        if surface.name in surfaces:
            raise reader.error(f"surfaces[{index}].name", f"duplicate surface {surface.name!r}")
        surfaces[surface.name] = surface
    obstacles = [_obstacle(reader, s, i) for i, s in enumerate(config.get("obstacles", ()) or ())]
    start, q_start = place_start(reader, robot_model, surfaces, reader.get(config, "start", ""))
    _static_check(reader, robot_model, surfaces, start, q_start)
    return Scene(
        name=str(reader.get(config, "name", "")),
        description=str(config.get("description", "")),
        robot=robot_name,
        surfaces=surfaces,
        obstacles=tuple(obstacles),
        start=start,
        q_start=q_start,
        goal=_goal(reader, reader.get(config, "goal", ""), surfaces),
        allowed_pairs=_allowed_pairs(
            reader, reader.get(config, "allowed_pairs", ""), robot_model, surfaces
        ),
        seed=seed,
        parameters=used,
        source=str(path),
    )
