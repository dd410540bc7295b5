"""Plans made with the stance search's defaults execute in MuJoCo under the FSM and the
whole-body QP with theirs (issue 18), end to end, on seeds no other test uses: the walk,
and the stairs and the tilted spiral on the seeds issue 18 was filed with (stairs 2718
stopped at step 8, the spiral 12 at step 4)."""

from __future__ import annotations

import pytest

from mc_gym.controllers import ExecutionResult, execute_plan
from mc_gym.planning import StanceSearch
from mc_gym.robots import load_robot
from mc_gym.scenes import load_scene
from mc_gym.sim import MujocoSim


def _plan_and_execute(name: str, seed: int) -> ExecutionResult:
    scene = load_scene(name, seed=seed)
    robot = load_robot(scene.robot)
    plan = StanceSearch(robot, scene).plan(time_limit=60.0)
    assert plan is not None
    result = execute_plan(MujocoSim(robot, scene), plan)
    assert result.success, result.reason
    assert result.steps == len(plan)
    return result


def test_a_default_walk_plan_executes() -> None:
    result = _plan_and_execute("walk", 321)
    assert not any(result.log["relaxed"])  # the walk needs no relaxed tick


@pytest.mark.parametrize(("name", "seed"), [("stairs", 2718), ("tilted_spiral", 12)])
def test_default_plans_of_the_issue_seeds_execute(name: str, seed: int) -> None:
    _plan_and_execute(name, seed)
