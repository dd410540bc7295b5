"""The centroidal MPC under the whole-body QP: the FSM's COM reference, executed in MuJoCo."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from mc_gym.controllers import execute_plan
from mc_gym.controllers.mpc import LinearizedCentroidalMPC
from mc_gym.controllers.mpc_com_reference import MpcComReference, make_mpc
from mc_gym.exceptions import InvalidConfigurationError
from mc_gym.planning import StanceSearch
from mc_gym.robots import load_robot
from mc_gym.scenes import load_scene
from mc_gym.scenes.scene import contact_patches
from mc_gym.sim import MujocoSim


@pytest.fixture(scope="module")
def walk():
    scene = load_scene("walk", distance=0.5)
    robot = load_robot(scene.robot)
    plan = StanceSearch(robot, scene).plan(time_limit=60.0)
    assert plan is not None
    return robot, scene, plan


def test_reference_reaches_the_target_and_replans_from_the_measured_state(walk) -> None:
    """A weight shift planned by the linearized centroidal MPC starts at the measured COM,
    ends at the target at rest, and a replanning from a pushed state starts there."""
    robot, scene, _ = walk
    data = robot.model.createData()
    pin.framesForwardKinematics(robot.model, data, scene.q_start)
    patches = contact_patches(robot, scene.surfaces, scene.start, data)
    com = robot.com(scene.q_start)
    target = com + np.array([0.0, 0.03, 0.0])
    reference = MpcComReference(LinearizedCentroidalMPC(robot.mass), replan_period=0.2)
    assert reference.start([(patches, 1.2)], target, com, np.zeros(3), np.zeros(3))
    p, v, _ = reference.sample(0.0, com, np.zeros(3), np.zeros(3))  # type: ignore[misc]
    np.testing.assert_allclose(p, com, atol=1e-9)
    np.testing.assert_allclose(v, 0.0, atol=1e-9)
    pushed = com + np.array([0.0, 0.01, 0.0])
    p, _, _ = reference.sample(0.4, pushed, np.zeros(3), np.zeros(3))  # type: ignore[misc]
    np.testing.assert_allclose(p, pushed, atol=1e-9)  # replanned from where the COM is
    p, v, _ = reference.sample(1.2, pushed, np.zeros(3), np.zeros(3))  # type: ignore[misc]
    np.testing.assert_allclose(p, target, atol=1e-6)
    np.testing.assert_allclose(v, 0.0, atol=1e-6)
    assert reference.solves == 2 and reference.failures == 0


def test_a_short_walk_executes_with_the_mpc(walk) -> None:
    """With the default MPC (linearized centroidal) the planner's short walk executes in
    MuJoCo, the MPC plans steps (its COM reference differs from the minimum-jerk one of
    mpc="none") and its statistics are reported."""
    robot, scene, plan = walk
    result = execute_plan(MujocoSim(robot, scene), plan)
    assert result.success, result.reason
    assert result.mpc["solves"] > result.mpc["failures"] >= 0
    plain = execute_plan(MujocoSim(robot, scene), plan, mpc="none")
    assert plain.success and plain.mpc == {}
    n = min(len(plain.log["com_target"]), len(result.log["com_target"]))
    gap = np.abs(np.array(plain.log["com_target"][:n]) - np.array(result.log["com_target"][:n]))
    assert gap.max() > 1e-3


def test_unknown_mpc_is_refused() -> None:
    """An unknown MPC name raises with the choices."""
    with pytest.raises(InvalidConfigurationError) as error:
        make_mpc("mpc", 30.0)
    assert str(error.value) == "mpc must be one of none, linear, centroidal, nonlinear, got 'mpc'"
    assert make_mpc("none", 30.0) is None


def test_a_one_interval_horizon_is_infeasible_not_an_error() -> None:
    """The linearized MPC reports a one-interval horizon as infeasible (one constant
    acceleration cannot meet a target at rest) instead of failing on a singular system."""
    from mc_gym.contact import ContactPatch
    from mc_gym.controllers import LinearizedMPC

    foot = ContactPatch.rectangle([0, 0, 0], np.eye(3), 0.11, 0.05, 0.7)
    solution = LinearizedMPC(33.3).solve(
        np.array([0, 0, 0.7]), np.zeros(3), [([foot], 0.1)], np.array([0.0, 0.01, 0.7])
    )
    assert not solution.success
    assert solution.reason == "a horizon of one interval cannot bring the COM to rest at its target"
