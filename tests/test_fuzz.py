"""Fuzzing the input boundaries: single-field mutations of a valid scene file, of task
keywords and of a plan file either load into a valid object or raise a McGymError that
names the field; never another exception, never a hang.

Hypothesis runs derandomized and without its example database (the same examples on
every run, so CI is deterministic), with a per-example deadline that catches a hang.
"""

from __future__ import annotations

import copy
import json
import math
import re
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
import pinocchio as pin
import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import mc_gym  # noqa: F401 (registers the tasks)
from mc_gym.exceptions import McGymError
from mc_gym.planning import Plan, apply_move
from mc_gym.robots import load_robot
from mc_gym.scenes import load_scene
from mc_gym.stance import AddContact, RemoveContact
from tests.test_scenes import _valid_scene

FUZZ = settings(
    derandomize=True,
    database=None,  # nothing replayed from earlier runs: CI sees the same examples
    deadline=10_000,  # [ms] per example (after a warm-up load): longer is a hang
    suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow],
)

# The values a mutated field takes (the list); DELETE removes the field.
DELETE = object()
BAD_VALUES: list[Any] = [
    DELETE,
    None,
    "x",
    -1,
    0,
    1e9,
    math.nan,
    math.inf,
    [],
    {},
    [1, 2],
    True,
]

Path_ = tuple[str | int, ...]


def field_paths(tree: Any, prefix: Path_ = ()) -> list[Path_]:
    """Every field of a JSON-like tree (mapping keys and list items), outermost first."""
    paths: list[Path_] = [prefix] if prefix else []
    if isinstance(tree, dict):
        items: list[tuple[str | int, Any]] = list(tree.items())
    elif isinstance(tree, list):
        items = list(enumerate(tree))
    else:
        return paths
    for key, value in items:
        paths += field_paths(value, (*prefix, key))
    return paths


def mutated(tree: Any, path: Path_, value: Any) -> Any:
    """A copy of the tree with the field at ``path`` set to ``value`` (or deleted)."""
    copied = copy.deepcopy(tree)
    parent = copied
    for key in path[:-1]:
        parent = parent[key]
    if value is DELETE:
        del parent[path[-1]]
    else:
        parent[path[-1]] = copy.deepcopy(value)
    return copied


def dotted(path: Path_) -> str:
    """A field path as the errors write it: ``start.contacts[0].position``."""
    text = ""
    for key in path:
        text += f"[{key}]" if isinstance(key, int) else f".{key}"
    return text.lstrip(".")


# A field path as an error message begins with it, after the file name.
FIELD = r"[A-Za-z_][\w.]*(\[\d+\])?(\s\([^)]*\))?[\w.\[\]]*"


def assert_names_a_field(error: McGymError, source: str | None = None) -> None:
    """The message starts with the file (when there is one), then a field path."""
    message = str(error)
    if source is not None:
        assert message.startswith(f"{source}: "), message
        message = message[len(source) + 2 :]
    assert re.match(rf"^{FIELD}: ", message), message


SCENE = _valid_scene()
SCENE_PATHS = field_paths(SCENE)


def check_scene(scene: Any) -> None:
    """What every loaded scene holds: finite surfaces, a goal, allowed pairs by name."""
    assert isinstance(scene.name, str) and scene.name
    assert scene.surfaces and scene.allowed_pairs
    for surface in scene.surfaces.values():
        assert np.all(np.isfinite(surface.vertices)) and np.isfinite(surface.mu)
    goal = scene.goal
    assert goal.surfaces and (goal.robot_surfaces or goal.com_center or goal.com_min_height)
    assert set(scene.goal.surfaces) <= set(scene.surfaces)
    robot = load_robot(scene.robot)
    assert set(scene.goal.robot_surfaces) <= set(robot.surfaces)
    assert all(r in robot.surfaces and s in scene.surfaces for r, s in scene.allowed_pairs)


@pytest.fixture(scope="module")
def warm() -> None:
    """One load of the valid scene file and one task first: the robot model, the
    imports and the caches are built outside the examples' deadline."""
    gym.make("mc_gym/Stairs-v0", **STAIRS_KEYWORDS).close()


def test_the_scene_file_loads(tmp_path: Path, warm: None) -> None:
    """The unmutated scene file loads into a valid scene (the fuzzer's starting point)."""
    file = tmp_path / "scene.yaml"
    file.write_text(yaml.safe_dump(SCENE))
    check_scene(load_scene(file))


@settings(FUZZ, max_examples=60)
@given(path=st.sampled_from(SCENE_PATHS), value=st.sampled_from(BAD_VALUES))
def test_mutated_scene_files_load_or_name_the_field(
    tmp_path: Path, warm: None, path: Path_, value: Any
) -> None:
    """A scene file with one field deleted or set to a bad value loads into a valid
    scene or raises a McGymError naming the file and a field."""
    file = tmp_path / "scene.yaml"
    file.write_text(yaml.safe_dump(mutated(SCENE, path, value)))
    try:
        scene = load_scene(file)
    except McGymError as error:
        assert_names_a_field(error, str(file))
        return
    check_scene(scene)


STAIRS_KEYWORDS: dict[str, Any] = {
    "low_level": "statics",
    "scene_seed": 0,
    "scene_seeds": [0, 10],
    "steps": [4, 6],
    "rise": [0.08, 0.14],
    "tread": 0.3,
    "rail_height": 0.8,
    "use_handrail": True,
    "surface_slots": 8,
    "reach": 0.8,
    "mask_distance": 1.0,
    "rewards": {"success": 10.0, "step_cost": 0.01},
    "ik": {"max_iterations": 150, "solver": "daqp"},
    "mpc": "centroidal",
    "robot": "g1",
}
# Misspelt keys: a keyword, a scenario parameter, a reward term, a config field.
TYPOS: list[Path_] = [("stepz",), ("rewards", "succes"), ("ik", "max_iteration")]
KEYWORD_PATHS = field_paths(STAIRS_KEYWORDS)


@settings(FUZZ, max_examples=60)
@given(
    path=st.sampled_from(KEYWORD_PATHS + TYPOS),
    value=st.sampled_from([*BAD_VALUES[1:], (6, 4), "many", -0.1]),
)
def test_mutated_task_keywords_make_a_task_or_name_the_field(
    warm: None, path: Path_, value: Any
) -> None:
    """``gym.make("mc_gym/Stairs-v0", ...)`` with one keyword set to a bad value (or a
    misspelt one) makes a task that resets and steps, or raises a McGymError naming
    the keyword."""
    keywords = mutated(STAIRS_KEYWORDS, path, value)
    try:
        env = gym.make("mc_gym/Stairs-v0", **keywords)
        observation, info = env.reset(seed=0)
    except McGymError as error:
        assert_names_a_field(error)
        return
    assert all(np.all(np.isfinite(v)) for v in observation.values())
    move = int(np.flatnonzero(info["action_mask"])[0])
    _, reward, *_ = env.step({"move": np.int64(move), "where": np.zeros(3, np.float32)})
    assert np.isfinite(reward)
    env.close()


@pytest.fixture(scope="module")
def plan_file(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, dict[str, Any]]:
    """A two-move walk plan (lift the right foot, put it 20 cm ahead) saved as JSON."""
    robot, scene = load_robot("g1"), load_scene("walk", seed=0)
    stances, configurations = [scene.start], [scene.q_start]
    right = scene.start.contact("right_foot")
    assert right.pose is not None
    ahead = (right.pose[0] + 0.2, right.pose[1], right.pose[2])
    for move in (RemoveContact("right_foot"), AddContact("right_foot", "floor", ahead)):
        transition = apply_move(robot, scene, stances[-1], configurations[-1], move)
        assert transition.success, transition.reason
        stances.append(transition.stance)
        configurations.append(transition.q)
    path = tmp_path_factory.mktemp("plan") / "plan.json"
    Plan("walk", 0, "g1", stances, configurations).save(path)
    return path, json.loads(path.read_text())


def test_the_plan_file_loads(plan_file: tuple[Path, dict[str, Any]]) -> None:
    """The unmutated plan file loads with its stances (the fuzzer's starting point)."""
    path, _ = plan_file
    assert len(Plan.load(path)) == 2


def _plan_paths(payload: dict[str, Any]) -> list[Path_]:
    """The plan's fields, a configuration's coordinates sampled (not all 36)."""
    return [p for p in field_paths(payload) if not (p[0] == "configurations" and len(p) == 3)] + [
        ("configurations", i, k) for i in range(3) for k in (0, 2, 3, 7, 20)
    ]


@settings(FUZZ, max_examples=80)
@given(data=st.data())
def test_mutated_plan_files_load_or_name_the_field(
    plan_file: tuple[Path, dict[str, Any]], tmp_path: Path, data: st.DataObject
) -> None:
    """A plan file with one field deleted or set to a bad value (or a contact moved by
    a metre) loads into a plan whose configurations make its stances, or raises a
    McGymError naming the file and a field."""
    _, payload = plan_file
    path = data.draw(st.sampled_from(_plan_paths(payload)))
    value = data.draw(st.sampled_from([*BAD_VALUES, 1.0, "right_foot", "floor", "fixed"]))
    file = tmp_path / "plan.json"
    file.write_text(json.dumps(mutated(payload, path, value)))
    try:
        plan = Plan.load(file)
    except McGymError as error:
        assert_names_a_field(error, str(file))
        return
    robot = load_robot(plan.robot)
    scene = load_scene(plan.scene, seed=plan.seed, robot=plan.robot, **plan.parameters)
    data = robot.model.createData()
    for i, (stance, q) in enumerate(zip(plan.stances, plan.configurations, strict=True)):
        assert q.shape == (robot.model.nq,) and np.all(np.isfinite(q))
        pin.framesForwardKinematics(robot.model, data, q)
        made = stance.contacts | (plan.stances[i - 1].contacts if i else frozenset())
        for contact in made:
            assert contact.pose is not None
            position, _ = scene.surfaces[contact.env_surface].to_world(contact.pose)
            placed = robot.surface_placement(data, contact.robot_surface).translation
            assert np.linalg.norm(placed - position) < 0.01, (i, contact)


ATTEMPTS = {
    "observations": np.zeros((4, 5), np.float32),
    "moves": np.arange(4),
    "where": np.zeros((4, 3), np.float32),
    "success": np.ones(4, bool),
}


@pytest.mark.parametrize(
    ("key", "value", "field"),
    [
        ("observations", np.full((4, 5), np.nan, np.float32), "observations"),
        ("moves", -np.arange(1, 5), "moves"),
        ("moves", np.arange(3), "observations"),  # rows no longer agree
        ("where", np.full((4, 3), 2.0, np.float32), "where"),
        ("where", DELETE, "where"),
        ("success", np.ones(4), "success"),
        ("succes", np.ones(4, bool), "succes"),
        ("file", b"not a zip", "file"),
    ],
)
def test_bad_attempt_files_name_the_file_and_the_array(
    tmp_path: Path, key: str, value: Any, field: str
) -> None:
    """A dataset's attempt file with one array missing, misnamed, of the wrong shape,
    type or range, or not an archive at all, raises an AgentError naming the file and
    the array; the valid one loads."""
    from mc_gym.agents.demonstrations import load_attempts
    from mc_gym.exceptions import AgentError

    folder = tmp_path / "Walk-v0" / "attempts"
    folder.mkdir(parents=True)
    file = folder / "seed-3.npz"
    np.savez(file, **ATTEMPTS)
    assert len(load_attempts("mc_gym/Walk-v0", tmp_path)["seeds"]) == 4
    if key == "file":
        file.write_bytes(value)
    else:
        np.savez(file, **mutated(ATTEMPTS, (key,), value))
    with pytest.raises(AgentError) as error:
        load_attempts("mc_gym/Walk-v0", tmp_path)
    assert_names_a_field(error.value, str(file))
    assert str(error.value).startswith(f"{file}: {field}"), error.value
