"""Scene files: parse ``configs/scenes/<name>.yaml`` (and procedural generators) into a Scene.

A scene file holds ``name``, ``description``, ``robot``, ``surfaces``, ``obstacles``,
``start``, ``goal`` and ``allowed_pairs`` (and ``unsupported_robots``: robot name to
why the scenario refuses it); a procedural one names a ``generator`` in
:mod:`mc_gym.scenes.generators` and its default ``parameters``, and the generator,
given a seeded random generator and the parameters, returns any of those fields.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import pinocchio as pin
import yaml
from scipy.spatial.transform import Rotation

from mc_gym.config_files import config_dir
from mc_gym.exceptions import McGymError, SceneError
from mc_gym.robots import Robot, list_robots, load_robot
from mc_gym.robots.robot_surface import newell_normal
from mc_gym.scenes import generators
from mc_gym.scenes.env_surface import Box, EnvSurface
from mc_gym.scenes.scene import Goal, Scene
from mc_gym.scenes.start_placement import check_static_equilibrium, place_start
from mc_gym.schema import EXTENT, LENGTH, POSITIVE, FieldReader, NonNegativeInt, join, suggest

__all__ = ["SCENES_DIR", "list_scenes", "load_scene"]

SCENES_DIR = config_dir("scenes")


def scene_reference(scene: Scene) -> str:
    """How to load a scene again: its name when it is a built-in scenario, else its file."""
    built_in = SCENES_DIR / f"{scene.name}.yaml"
    if scene.source and Path(scene.source).resolve() == built_in.resolve():
        return scene.name
    return scene.source or scene.name


def list_scenes() -> list[str]:
    """Names of the built-in scenarios."""
    return sorted(path.stem for path in SCENES_DIR.glob("*.yaml"))


SCENE_FIELDS = (
    "name",
    "description",
    "robot",
    "generator",
    "parameters",
    "unsupported_robots",
    "surfaces",
    "obstacles",
    "start",
    "goal",
    "allowed_pairs",
    "milestones",
)
SURFACE_FIELDS = ("name", "polygon", "box", "normal", "mu", "graspable", "tags", "thickness")
BOX_FIELDS = ("center", "size", "rpy")
OBSTACLE_FIELDS = ("name", "center", "size", "rpy")
GOAL_FIELDS = ("robot_surfaces", "surfaces", "exclusive", "com")
GOAL_COM_FIELDS = ("center", "radius", "min_height")
RULE_FIELDS = ("robot", "surfaces", "tags")
MILESTONE_FIELDS = ("posture", "offset", "heading")


def _rotation(reader: FieldReader, spec: dict, where: str) -> np.ndarray:
    rpy = reader.vector(spec.get("rpy", [0.0, 0.0, 0.0]), 3, join(where, "rpy"))
    return Rotation.from_euler("xyz", rpy).as_matrix()


def _tags(reader: FieldReader, spec: dict, where: str) -> tuple[str, ...]:
    items = reader.items(spec.get("tags", []), join(where, "tags"))
    return tuple(reader.text(tag, join(where, f"tags[{i}]")) for i, tag in enumerate(items))


def _surface(reader: FieldReader, spec: Any, index: int) -> EnvSurface:
    where = f"surfaces[{index}]"
    spec = reader.mapping(spec, where, SURFACE_FIELDS)
    name = reader.text(reader.get(spec, "name", where), join(where, "name"))
    where = f"surfaces[{index}] ({name})"
    mu = reader.number(spec.get("mu", 0.7), join(where, "mu"), POSITIVE)
    graspable = reader.flag(spec.get("graspable", False), join(where, "graspable"))
    tags = _tags(reader, spec, where)
    try:
        if "box" in spec:
            box = reader.mapping(spec["box"], join(where, "box"), BOX_FIELDS)
            R = _rotation(reader, box, f"{where}.box")
            top = reader.vector(
                reader.get(box, "center", f"{where}.box"), 3, f"{where}.box.center", EXTENT
            )
            size = reader.vector(
                reader.get(box, "size", f"{where}.box"), 3, f"{where}.box.size", LENGTH
            )
            half = size / 2
            corners = np.array([[-1, -1], [1, -1], [1, 1], [-1, 1]]) * half[:2]
            vertices = top + corners @ R[:, :2].T
            # The box itself is the slab under its top face.
            return EnvSurface(name, vertices, R[:, 2], mu, graspable, tags, float(size[2]))
        polygon = reader.points(
            reader.get(spec, "polygon", where), join(where, "polygon"), bounds=EXTENT
        )
        normal = spec.get("normal")
        if normal is None:
            normal = newell_normal(polygon)
        else:
            normal = reader.vector(normal, 3, join(where, "normal"))
        thickness = reader.number(spec.get("thickness", 0.05), join(where, "thickness"), LENGTH)
        return EnvSurface(name, polygon, normal, mu, graspable, tags, thickness)
    except McGymError as error:
        if isinstance(error, SceneError):
            raise
        raise reader.error(where, str(error)) from None


def _obstacle(reader: FieldReader, spec: Any, index: int) -> Box:
    where = f"obstacles[{index}]"
    spec = reader.mapping(spec, where, OBSTACLE_FIELDS)
    name = reader.text(reader.get(spec, "name", where), join(where, "name"))
    center = reader.vector(reader.get(spec, "center", where), 3, f"{where}.center", EXTENT)
    size = reader.vector(reader.get(spec, "size", where), 3, f"{where}.size", LENGTH)
    return Box(name, center, size / 2, _rotation(reader, spec, where))


def _allowed_pairs(
    reader: FieldReader, rules: Any, robot: Robot, surfaces: dict[str, EnvSurface]
) -> tuple[tuple[str, str], ...]:
    pairs: list[tuple[str, str]] = []
    for index, rule in enumerate(reader.items(rules, "allowed_pairs", non_empty=True)):
        where = f"allowed_pairs[{index}]"
        rule = reader.mapping(rule, where, RULE_FIELDS)
        robot_surfaces = reader.names(
            reader.get(rule, "robot", where), robot.surfaces, join(where, "robot"), "robot surface"
        )
        names = list(
            reader.names(
                rule.get("surfaces", []), surfaces, join(where, "surfaces"), "surface", False
            )
        )
        tags = set(_tags(reader, rule, where))
        names += [n for n, s in surfaces.items() if tags & set(s.tags) and n not in names]
        if not names:
            raise reader.error(where, "selects no surface (give surfaces or tags)")
        pairs += [(r, s) for r in robot_surfaces for s in names if (r, s) not in pairs]
    return tuple(pairs)


def _goal(reader: FieldReader, spec: Any, robot: Robot, surfaces: dict[str, EnvSurface]) -> Goal:
    """The goal: robot surfaces on goal surfaces, and optional COM conditions; it may
    name no robot surface only when it has a COM condition."""
    spec = reader.mapping(spec, "goal", GOAL_FIELDS)
    com = reader.mapping(spec.get("com") or {}, "goal.com", GOAL_COM_FIELDS)
    center, min_height = com.get("center"), com.get("min_height")
    robot_surfaces = reader.names(
        reader.get(spec, "robot_surfaces", "goal"),
        robot.surfaces,
        "goal.robot_surfaces",
        "robot surface",
        non_empty=center is None and min_height is None,
    )
    names = reader.names(reader.get(spec, "surfaces", "goal"), surfaces, "goal.surfaces", "surface")
    return Goal(
        robot_surfaces,
        names,
        reader.flag(spec.get("exclusive", False), "goal.exclusive"),
        None if center is None else _pair(reader.vector(center, 2, "goal.com.center")),
        reader.number(com.get("radius", 0.3), "goal.com.radius", POSITIVE),
        None if min_height is None else reader.number(min_height, "goal.com.min_height"),
    )


def _pair(values: np.ndarray) -> tuple[float, float]:
    return float(values[0]), float(values[1])


def _milestones(
    reader: FieldReader, items: Any, robot: Robot, q_start: np.ndarray
) -> tuple[np.ndarray, ...]:
    """Guide configurations: a posture with the start base moved by ``offset`` [m] and
    turned to ``heading`` [rad] (world yaw)."""
    milestones = []
    start = pin.XYZQUATToSE3(q_start[:7])
    forward = start.rotation[:, 0]
    start_heading = float(np.arctan2(forward[1], forward[0]))
    for index, item in enumerate(reader.items(items, "milestones")):
        where = f"milestones[{index}]"
        item = reader.mapping(item, where, MILESTONE_FIELDS)
        posture = reader.name(
            reader.get(item, "posture", where), robot.postures, f"{where}.posture", "posture"
        )
        offset = reader.vector(item.get("offset", [0.0, 0.0, 0.0]), 3, f"{where}.offset", EXTENT)
        heading = reader.number(item.get("heading", start_heading), f"{where}.heading")
        turn = heading - start_heading
        rotation = pin.AngleAxis(turn, np.array([0.0, 0.0, 1.0])).matrix()
        base = pin.SE3(rotation @ start.rotation, start.translation + offset)
        q = robot.postures[posture].copy()
        q[:7] = pin.SE3ToXYZQUAT(base)
        milestones.append(q)
    return tuple(milestones)


def _generated(
    reader: FieldReader, config: dict, seed: int | None, params: dict
) -> tuple[dict, dict]:
    """The file's fields with those its generator returns, and the parameters used
    (the file's defaults and ``params``, checked against the generator's signature)."""
    function = _generator(reader, config)
    defaults = reader.mapping(config.get("parameters") or {}, "parameters")
    used = reader.keywords({**defaults, **params}, function, "parameters")
    rng = np.random.default_rng(0 if seed is None else seed)
    return {**config, **function(rng, **used)}, used


def _scene_path(name_or_path: str | Path) -> Path:
    """The file of a built-in scenario's name, or the path given."""
    path = Path(name_or_path)
    if path.suffix:
        return path
    path = SCENES_DIR / f"{name_or_path}.yaml"
    if not path.is_file():
        raise SceneError(
            f"unknown scene {str(name_or_path)!r}" + suggest(str(name_or_path), list_scenes())
        )
    return path


def _read(reader: FieldReader, path: Path) -> dict:
    """The scene file's mapping, its top-level fields known."""
    try:
        with path.open() as stream:
            config = yaml.safe_load(stream)
    except (OSError, yaml.YAMLError) as error:
        raise SceneError(f"{path}: file: cannot read: {error}") from None
    return reader.mapping(config, "", SCENE_FIELDS)


def scene_generator(name_or_path: str | Path) -> Callable[..., dict[str, Any]] | None:
    """The generator a scene file names (None for a file that lists every field).

    Raises:
        SceneError: an unknown scene, an unreadable file or an unknown generator.
    """
    path = _scene_path(name_or_path)
    reader = FieldReader(SceneError, str(path))
    config = _read(reader, path)
    return _generator(reader, config) if "generator" in config else None


def _generator(reader: FieldReader, config: dict) -> Callable[..., dict[str, Any]]:
    name = reader.name(config["generator"], generators.__all__, "generator", "generator")
    return getattr(generators, name)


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
    path = _scene_path(name_or_path)
    reader = FieldReader(SceneError, str(path))
    config = _read(reader, path)
    seed = reader.typed(seed, NonNegativeInt | None, "seed")
    robot_name = reader.name(robot or config.get("robot", "g1"), list_robots(), "robot", "robot")
    refused = reader.mapping(config.get("unsupported_robots") or {}, "unsupported_robots")
    if robot_name in refused:
        raise reader.error(
            f"unsupported_robots.{robot_name}",
            f"{config.get('name', path.stem)} is not available for {robot_name}: "
            f"{refused[robot_name]}",
        )
    used = reader.mapping(config.get("parameters") or {}, "parameters")
    if "generator" in config:
        config, used = _generated(reader, config, seed, params)
    elif params:
        raise reader.error("parameters", f"this scene takes none, got {sorted(params)}")
    robot_model = load_robot(robot_name)

    surfaces: dict[str, EnvSurface] = {}
    for index, spec in enumerate(
        reader.items(reader.get(config, "surfaces", ""), "surfaces", True)
    ):
        surface = _surface(reader, spec, index)
        if surface.name in surfaces:
            raise reader.error(f"surfaces[{index}].name", f"duplicate surface {surface.name!r}")
        surfaces[surface.name] = surface
    obstacles = reader.items(config.get("obstacles") or [], "obstacles")
    start, q_start = place_start(reader, robot_model, surfaces, reader.get(config, "start", ""))
    check_static_equilibrium(reader, robot_model, surfaces, start, q_start)
    return Scene(
        name=reader.text(reader.get(config, "name", ""), "name"),
        description=str(config.get("description", "")),
        robot=robot_name,
        surfaces=surfaces,
        obstacles=tuple(_obstacle(reader, s, i) for i, s in enumerate(obstacles)),
        start=start,
        q_start=q_start,
        goal=_goal(reader, reader.get(config, "goal", ""), robot_model, surfaces),
        allowed_pairs=_allowed_pairs(
            reader, reader.get(config, "allowed_pairs", ""), robot_model, surfaces
        ),
        seed=seed,
        parameters=used,
        source=str(path),
        milestones=_milestones(reader, config.get("milestones") or [], robot_model, q_start),
    )
