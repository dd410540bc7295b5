"""The feet-crossing row of the IK-and-statics problem (mc_gym.planning.foot_separation)."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from mc_gym.planning import Contact, IKStaticsConfig, solve_ik_statics
from mc_gym.planning.ik_statics_problem import IKStaticsProblem
from tests.test_ik_statics import _feet, verify, walk  # noqa: F401 (a fixture)


def _separation(robot, q: np.ndarray) -> float:
    """The left sole's centre on the left of the right one's, along the pelvis's lateral
    axis, computed from the frames' placements alone (not the row's code)."""
    data = robot.model.createData()
    pin.framesForwardKinematics(robot.model, data, q)
    centres = []
    for name in ("left_foot", "right_foot"):
        surface = robot.surfaces[name]
        link = data.oMf[robot.model.getFrameId(surface.frame)]
        centres.append(link.act(surface.vertices.mean(axis=0)))
    pelvis = data.oMf[robot.model.getFrameId("pelvis")]
    return float((centres[0] - centres[1]) @ pelvis.rotation[:, 1])


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_row_and_jacobian_match_an_independent_computation_and_finite_differences(
    walk,  # noqa: F811
    seed: int,
) -> None:
    """The compiled core's row, the last inequality row of a request standing on a
    foot: its value against the frames' placements, its Jacobian against central
    differences of the value, at random configurations."""
    robot, scene = walk
    model = robot.model
    contacts = [_feet(scene)["left_foot"], Contact("right_foot", "floor", None, "free")]
    config = IKStaticsConfig(foot_separation=0.05, collisions=False)
    problem = IKStaticsProblem(robot, scene, contacts, scene.q_start, None, config)
    rng = np.random.default_rng(seed)
    q = pin.neutral(model)
    q[7:] = rng.uniform(model.lowerPositionLimit[7:], model.upperPositionLimit[7:])
    q[3:7] = pin.Quaternion(pin.exp3(rng.normal(size=3))).coeffs()
    phi = np.zeros(problem.nf)
    evaluation = problem.evaluate(q, phi)
    assert evaluation.ineq[-1] == pytest.approx(0.05 - _separation(robot, q), abs=1e-12)
    assert evaluation.violations["foot separation"] == pytest.approx(
        max(0.0, evaluation.ineq[-1]), abs=1e-12
    )
    eps, numeric = 1e-6, np.zeros(model.nv)
    for i in range(model.nv):
        dq = np.zeros(model.nv)
        dq[i] = eps
        values = [
            problem.evaluate(pin.integrate(model, q, s * dq), phi, with_jacobians=False).ineq[-1]
            for s in (1, -1)
        ]
        numeric[i] = (values[0] - values[1]) / (2 * eps)
    np.testing.assert_allclose(evaluation.ineq_jac[-1, : model.nv], numeric, atol=1e-7)
    assert not evaluation.ineq_jac[-1, model.nv :].any()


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
