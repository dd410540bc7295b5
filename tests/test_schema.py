"""mc_gym.schema: the exact messages of the bad inputs the issue met, and the checks by
type hint that config dataclasses and generator arguments share."""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Annotated, Any

import gymnasium as gym
import numpy as np
import pytest
import yaml

import mc_gym  # noqa: F401 (registers the tasks)
from mc_gym.envs import RewardWeights
from mc_gym.exceptions import PlanError, SceneError, TaskConfigError
from mc_gym.planning import Plan
from mc_gym.scenes import load_scene
from mc_gym.schema import (
    INCREASING,
    FieldReader,
    NonNegativeInt,
    PositiveFloat,
    argument_type,
)
from tests.test_fuzz import mutated, plan_file  # noqa: F401 (a fixture)
from tests.test_scenes import _valid_scene

REWARD_NAMES = "failed_move, fall, progress, step_cost, success"


@pytest.mark.parametrize(
    ("keywords", "message"),
    [
        ({"scene_seed": "x"}, "scene_seed: must be an integer, got 'x'"),
        (
            {"rewards": {"succes": 1}},
            f"rewards.succes: unknown field; did you mean 'success'? (accepted: {REWARD_NAMES})",
        ),
        ({"steps": (6, 4)}, "steps: must be (low, high) with low <= high, got (6, 4)"),
        ({"steps": (4, 10**9)}, "steps[1]: must be <= 100, got 1000000000"),  # it hung
        ({"tread": 1e9}, "tread: must be <= 1000, got 1000000000.0"),  # coal crashed
        ({"steps": "many"}, "steps: must be 2 values (an integer, an integer), got 'many'"),
        ({"rise": -0.1}, "rise: must be 2 values (a number, a number), got -0.1"),
        ({"rise": (-0.1, 0.1)}, "rise[0]: must be > 0, got -0.1"),
        (
            {"low_level": "statcs"},
            "low_level: must be one of wbc, statics, got 'statcs'; did you mean 'statics'?",
        ),
        ({"reach": math.nan}, "reach: must be finite, got nan"),
        (
            {"ik": {"max_iterations": 1e9}},
            "ik.max_iterations: must be an integer, got 1000000000.0",
        ),
    ],
)
def test_bad_task_keywords_name_the_keyword(keywords: dict[str, Any], message: str) -> None:
    """Each of the issue's task keywords that escaped now raises a TaskConfigError
    with this message."""
    with pytest.raises(TaskConfigError) as error:
        gym.make("mc_gym/Stairs-v0", **{"low_level": "statics", **keywords})
    assert str(error.value) == message


def test_a_misspelt_scenario_parameter_suggests_the_keyword() -> None:
    """A keyword that is neither a setting nor a parameter of the scene names both lists'
    nearest name."""
    with pytest.raises(
        TaskConfigError,
        match=r"^stepz: neither a setting of the task nor a parameter of 'stairs'; did you mean 'steps'\? \(accepted: ",
    ):
        gym.make("mc_gym/Stairs-v0", low_level="statics", stepz=5)


@pytest.mark.parametrize(
    ("path", "value", "message"),
    [
        (
            ("goal", "robot_surfaces", 0),
            math.nan,
            "goal.robot_surfaces[0]: unknown robot surface nan",
        ),
        (("goal", "robot_surfaces", 0), None, "goal.robot_surfaces[0]: unknown robot surface None"),
        (("goal", "surfaces"), [], "goal.surfaces: must not be empty"),
        (("allowed_pairs",), {}, "allowed_pairs: must be a list, got {}"),
        (("name",), [1, 2], "name: must be a non-empty string, got [1, 2]"),
        (
            ("surfaces", 1, "box", "size"),
            True,
            "surfaces[1] (block).box.size: must be 3 finite numbers, got True",
        ),
        (("surfaces", 0, "polygon"), "x", "surfaces[0] (floor).polygon: must be a list, got 'x'"),
        (
            ("surfaces", 0, "polygon", 0),
            None,
            "surfaces[0] (floor).polygon[0]: must be 3 finite numbers, got None",
        ),
        (("surfaces", 1, "box"), [], "surfaces[1] (block).box: must be a mapping, got []"),
        (
            ("goal", "surfaces", 0),
            "blok",
            "goal.surfaces[0]: unknown surface 'blok'; did you mean 'block'? (accepted: block, floor)",
        ),
        (("surfaecs",), [], "surfaecs: unknown field; did you mean 'surfaces'? (accepted: "),
    ],
)
def test_bad_scene_fields_name_file_field_and_value(
    tmp_path: Path, path: tuple[Any, ...], value: Any, message: str
) -> None:
    """The issue's scene-file mutations that loaded or escaped now raise a SceneError
    naming the file, the field path and the value."""
    file = tmp_path / "scene.yaml"
    file.write_text(yaml.safe_dump(mutated(_valid_scene(), path, value)))
    with pytest.raises(SceneError) as error:
        load_scene(file)
    assert str(error.value).startswith(f"{file}: {message}")


def test_a_goal_with_a_com_condition_may_name_no_robot_surface() -> None:
    """cargo_bay's goal is its COM over the last panel: no robot surface is needed."""
    goal = load_scene("cargo_bay").goal
    assert goal.robot_surfaces == () and goal.com_center is not None


@pytest.mark.parametrize(
    ("path", "value", "message"),
    [
        (
            ("configurations", 1, 0),
            1.0,
            "configurations[1]: does not make left_foot@floor at its pose",
        ),
        (("configurations", 1, 20), math.nan, "configurations[1][20]: must be finite, got nan"),
        (
            ("stances", 1, 0, "env_surface"),
            "lava",
            "stances[1][0].env_surface: unknown surface 'lava' (accepted: floor)",
        ),
        (
            ("stances", 2, 1, "pose", 0),
            1.0,
            "configurations[2]: does not make right_foot@floor at its pose",
        ),
        (
            ("robot",),
            "atlas",
            "robot: unknown robot 'atlas'; did you mean 'talos'? (accepted: g1, talos)",
        ),
        (
            ("configurations", 0, 3),
            1.0,
            "configurations[0]: the base quaternion q[3:7] must be unit",
        ),
    ],
)
def test_plans_with_nonsense_are_refused(
    plan_file: tuple[Path, dict[str, Any]],  # noqa: F811
    tmp_path: Path,
    path: tuple[Any, ...],
    value: Any,
    message: str,
) -> None:
    """A plan file whose configurations do not make its stances, or with a non-finite
    configuration, an unknown surface or robot, is refused with a PlanError."""
    _, payload = plan_file
    file = tmp_path / "plan.json"
    file.write_text(json.dumps(mutated(payload, path, value)))
    with pytest.raises(PlanError) as error:
        Plan.load(file)
    assert str(error.value).startswith(f"{file}: {message}"), error.value


def test_typed_checks_by_hint() -> None:
    """Bounds, ordered pairs and optional values read off the hint; lists become tuples."""
    reader = FieldReader(TaskConfigError)
    pair = Annotated[tuple[int, int], INCREASING] | None
    assert reader.typed([1, 3], pair, "seeds") == (1, 3)
    assert reader.typed(None, pair, "seeds") is None
    with pytest.raises(TaskConfigError, match=r"^seeds: must be \(low, high\) with low < high"):
        reader.typed([3, 3], pair, "seeds")
    with pytest.raises(TaskConfigError, match=r"^seed: must be >= 0, got -1$"):
        reader.typed(-1, NonNegativeInt | None, "seed")
    with pytest.raises(TaskConfigError, match=r"^x: must be a number, got True$"):
        reader.typed(True, PositiveFloat, "x")
    assert RewardWeights(success=np.float32(2.0)).success == 2.0


def test_command_line_numbers_carry_their_bounds() -> None:
    """argparse types from the same hints: a value or a bound error, in words."""
    import argparse

    duration = argument_type(PositiveFloat)
    assert duration("2.5") == 2.5
    for text, message in (
        ("-1", "value: must be > 0, got -1.0"),
        ("x", "must be a number, got 'x'"),
    ):
        with pytest.raises(argparse.ArgumentTypeError, match=f"^{message}$"):
            duration(text)
