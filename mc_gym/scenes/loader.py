"""Scene files: parse ``configs/scenes/<name>.yaml`` (and procedural generators) into a Scene.

A scene file holds ``name``, ``description``, ``robot``, ``surfaces``, ``obstacles``,
``start``, ``goal`` and ``allowed_pairs`` (and ``unsupported_robots``: robot name to
why the scenario refuses it); a procedural one names a ``generator`` in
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

from mc_gym.exceptions import McGymError, SceneError
from mc_gym.robots import Robot, load_robot
from mc_gym.scenes import generators
from mc_gym.scenes.env_surface import Box, EnvSurface
from mc_gym.scenes.scene import Goal, Scene
from mc_gym.scenes.scene_file import SceneFileReader
from mc_gym.scenes.start_placement import check_static_equilibrium, place_start

__all__ = ["SCENES_DIR", "list_scenes", "load_scene"]

SCENES_DIR = Path(__file__).resolve().parents[2] / "configs" / "scenes"


def scene_reference(scene: Scene) -> str:
    """How to load a scene again: its name when it is a built-in scenario, else its file."""
    built_in = SCENES_DIR / f"{scene.name}.yaml"
    if scene.source and Path(scene.source).resolve() == built_in.resolve():
        return scene.name
    return scene.source or scene.name


def list_scenes() -> list[str]:
    """Names of the built-in scenarios."""
    return sorted(path.stem for path in SCENES_DIR.glob("*.yaml"))


def _rotation(reader: SceneFileReader, spec: dict, where: str) -> np.ndarray:
    rpy = reader.vector(spec.get("rpy", [0.0, 0.0, 0.0]), 3, f"{where}.rpy")
    return Rotation.from_euler("xyz", rpy).as_matrix()


def _surface(reader: SceneFileReader, spec: Any, index: int) -> EnvSurface:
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


def _obstacle(reader: SceneFileReader, spec: Any, index: int) -> Box:
    where = f"obstacles[{index}]"
    name = reader.get(spec, "name", where)
    center = reader.vector(reader.get(spec, "center", where), 3, f"{where}.center")
    size = reader.vector(reader.get(spec, "size", where), 3, f"{where}.size")
    if np.any(size <= 0):
        raise reader.error(f"{where}.size", f"must be positive, got {size.tolist()}")
    return Box(name, center, size / 2, _rotation(reader, spec, where))


def _allowed_pairs(
    reader: SceneFileReader, rules: Any, robot: Robot, surfaces: dict[str, EnvSurface]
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


def _goal(reader: SceneFileReader, spec: Any, surfaces: dict[str, EnvSurface]) -> Goal:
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


def _milestones(
    reader: SceneFileReader, items: Any, robot: Robot, q_start: np.ndarray
) -> tuple[np.ndarray, ...]:
    """Guide configurations: a posture with the start base moved by ``offset`` [m] and
    turned to ``heading`` [rad] (world yaw)."""
    milestones = []
    start = pin.XYZQUATToSE3(q_start[:7])
    forward = start.rotation[:, 0]
    start_heading = float(np.arctan2(forward[1], forward[0]))
    for index, item in enumerate(items):
        where = f"milestones[{index}]"
        posture = reader.get(item, "posture", where)
        if posture not in robot.postures:
            raise reader.error(f"{where}.posture", f"unknown posture {posture!r} of {robot.name}")
        offset = reader.vector(item.get("offset", [0.0, 0.0, 0.0]), 3, f"{where}.offset")
        turn = float(item.get("heading", start_heading)) - start_heading
        rotation = pin.AngleAxis(turn, np.array([0.0, 0.0, 1.0])).matrix()
        base = pin.SE3(rotation @ start.rotation, start.translation + offset)
        q = robot.postures[posture].copy()
        q[:7] = pin.SE3ToXYZQUAT(base)
        milestones.append(q)
    return tuple(milestones)


def _generated(
    reader: SceneFileReader, config: dict, seed: int | None, params: dict
) -> tuple[dict, dict]:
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
    reader = SceneFileReader(str(path))
    try:
        with path.open() as stream:
            config = yaml.safe_load(stream)
    except (OSError, yaml.YAMLError) as error:
        raise SceneError(f"{path}: cannot read: {error}") from None
    if not isinstance(config, dict):
        raise reader.error("", "a scene file is a mapping")
    robot_name = robot or config.get("robot", "g1")
    refused = config.get("unsupported_robots", {}) or {}
    if robot_name in refused:
        raise reader.error(
            f"unsupported_robots.{robot_name}",
            f"{config.get('name', path.stem)} is not available for {robot_name}: "
            f"{refused[robot_name]}",
        )
    used = dict(config.get("parameters", {}) or {})
    if "generator" in config:
        config, used = _generated(reader, config, seed, params)
    elif params:
        raise reader.error("parameters", f"this scene takes none, got {sorted(params)}")
    robot_model = load_robot(robot_name)

    surfaces: dict[str, EnvSurface] = {}
    for index, spec in enumerate(reader.get(config, "surfaces", "")):
        surface = _surface(reader, spec, index)
        if surface.name in surfaces:
            raise reader.error(f"surfaces[{index}].name", f"duplicate surface {surface.name!r}")
        surfaces[surface.name] = surface
    obstacles = [_obstacle(reader, s, i) for i, s in enumerate(config.get("obstacles", ()) or ())]
    start, q_start = place_start(reader, robot_model, surfaces, reader.get(config, "start", ""))
    check_static_equilibrium(reader, robot_model, surfaces, start, q_start)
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
        milestones=_milestones(reader, config.get("milestones", ()) or (), robot_model, q_start),
    )
