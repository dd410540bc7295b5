"""The feet-crossing row of the IK-and-statics problem (mc_gym.planning.foot_separation)."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from mc_gym.planning import Contact, IKStaticsConfig, solve_ik_statics
from mc_gym.planning.foot_separation import FootSeparation
from mc_gym.robots import load_robot
from tests.test_ik_statics import _feet, verify, walk  # noqa: F401 (a fixture)


def _separation(robot, q: np.ndarray) -> float:
    """The left sole's centre on the left of the right one's, across their mean heading,
    computed from the frames' placements alone (not the row's code)."""
    data = robot.model.createData()
    pin.framesForwardKinematics(robot.model, data, q)
    centres, axes = [], []
    for name in ("left_foot", "right_foot"):
        surface = robot.surfaces[name]
        link = data.oMf[robot.model.getFrameId(surface.frame)]
        centres.append(link.act(surface.vertices.mean(axis=0)))
        axes.append(link.rotation[:, 1])
    mean = (axes[0] + axes[1]) / np.linalg.norm(axes[0] + axes[1])
    return float((centres[0] - centres[1]) @ mean)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_row_jacobian_matches_finite_differences(seed: int) -> None:
    robot = load_robot("g1")
    model, data = robot.model, robot.model.createData()
    rng = np.random.default_rng(seed)
    q = pin.neutral(model)
    q[7:] = rng.uniform(model.lowerPositionLimit[7:], model.upperPositionLimit[7:])
    q[3:7] = pin.Quaternion(pin.exp3(rng.normal(size=3))).coeffs()
    row = FootSeparation(robot, 0.05)
    pin.computeJointJacobians(model, data, q)
    g, jacobian = row.rows(data, with_jacobian=True)
    assert g[0] == pytest.approx(0.05 - _separation(robot, q), abs=1e-12)
    eps, numeric = 1e-6, np.zeros_like(jacobian)
    for i in range(model.nv):
        dq = np.zeros(model.nv)
        dq[i] = eps
        values = []
        for sign in (1, -1):
            pin.forwardKinematics(model, data, pin.integrate(model, q, sign * dq))
            values.append(row.rows(data, with_jacobian=False)[0])
        numeric[:, i] = (values[0] - values[1]) / (2 * eps)
    np.testing.assert_allclose(jacobian, numeric, atol=1e-7)


def test_a_sole_aimed_across_the_other_foot_stays_on_its_side(walk) -> None:  # noqa: F811
    """A free right foot aimed 30 cm ahead and 10 cm left of the left one: without the row the
    solver crosses the feet to reach the target; with it the right sole stays on the
    right, a separation away (each success through the independent verifier)."""
    robot, scene = walk
    left = _feet(scene)["left_foot"]
    x, y, yaw = left.pose
    contacts = [left, Contact("right_foot", "floor", None, "free")]
    target = (x + 0.3, y + 0.1, yaw)
    side = {}
    for separation in (None, 0.1):
        config = IKStaticsConfig(foot_separation=separation)
        result = solve_ik_statics(robot, scene, contacts, scene.q_start, target, config=config)
        assert result.success, result.reason
        verify(robot, scene, contacts, result)
        side[separation] = _separation(robot, result.q)
    assert side[None] < 0.0, "without the row the foot reaches across"
    assert side[0.1] >= 0.1 - 1e-4
