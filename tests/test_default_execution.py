"""Plans made with the stance search's defaults execute in MuJoCo under the FSM and the
whole-body QP with theirs (issue 18), end to end, on a seed no other test uses.

The stairs half of the issue's test is not here: with the default reach (0.8 m) the
search's stairs plans take two treads a step, and the controller executed none of five
held-out seeds (README, execution benchmark); the demo still plans with its shorter
reach."""

from __future__ import annotations

from mc_gym.controllers import execute_plan
from mc_gym.planning import StanceSearch
from mc_gym.robots import load_robot
from mc_gym.scenes import load_scene
from mc_gym.sim import MujocoSim


def test_a_default_walk_plan_executes() -> None:
    scene = load_scene("walk", seed=321)
    robot = load_robot(scene.robot)
    plan = StanceSearch(robot, scene).plan(time_limit=60.0)
    assert plan is not None
    result = execute_plan(MujocoSim(robot, scene), plan)
    assert result.success, result.reason
    assert result.steps == len(plan)
    assert not any(result.log["relaxed"])  # the walk needs no relaxed tick
