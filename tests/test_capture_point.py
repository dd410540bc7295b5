"""The capture-point bound of a single support, against an independent computation and
in MuJoCo."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
from scipy.spatial import Delaunay

from mc_gym.controllers import (
    ControlContact,
    ControllerConfig,
    ControlState,
    WholeBodyController,
)
from mc_gym.controllers.capture_point import capture_point_rows
from mc_gym.controllers.tasks import AngularMomentumTask, ComTask, PostureTask
from mc_gym.exceptions import TaskConfigError
from mc_gym.planning import Plan, StanceSearch
from mc_gym.robots import load_robot
from mc_gym.scenes import load_scene
from mc_gym.sim import MujocoSim

SCALE, HORIZON = 0.6, 0.1


@pytest.fixture(scope="module")
def one_foot():
    """The walk's first single support: robot, scene, its configuration and its foot."""
    scene = load_scene("walk", distance=0.5)
    robot = load_robot(scene.robot)
    plan: Plan | None = StanceSearch(robot, scene).plan(time_limit=60.0)
    assert plan is not None
    i = next(i for i, stance in enumerate(plan.stances) if len(stance) == 1)
    (contact,) = plan.stances[i]
    return robot, scene, plan.configurations[i], contact


def _contact(robot, scene, contact, config: ControllerConfig) -> ControlContact:
    held = ControlContact(contact.robot_surface, scene.surfaces[contact.env_surface])
    return held.bind(robot, config.friction_form, config.friction_edges, config.support_scale)


def _capture_polygon(robot, q: np.ndarray, surface: str, scale: float) -> Delaunay:
    """The sole's corners at q (pinocchio), shrunk to ``scale`` about their mean, seen
    from above."""
    data = robot.model.createData()
    pin.framesForwardKinematics(robot.model, data, q)
    corners = robot.surface_vertices(data, surface)
    centre = corners.mean(axis=0)
    return Delaunay((centre + scale * (corners - centre))[:, :2])


def test_rows_hold_exactly_where_the_capture_point_stays_in_the_polygon(one_foot) -> None:
    """G q̈ ≤ h holds for a random q̈ exactly when ξ + T ξ̇ (pinocchio's COM acceleration,
    a point-in-triangulation test) lies in the shrunk sole: both outcomes seen."""
    robot, scene, q, contact = one_foot
    rng = np.random.default_rng(3)
    config = ControllerConfig()
    held = _contact(robot, scene, contact, config)
    polygon = _capture_polygon(robot, q, contact.robot_surface, SCALE)
    outcomes = []
    for _ in range(200):
        v = 0.05 * rng.standard_normal(robot.model.nv)
        qdd = 3.0 * rng.standard_normal(robot.model.nv)
        state = ControlState.compute(robot, robot.model.createData(), q, v)
        G, h = capture_point_rows(state, held, SCALE, HORIZON)
        point = _capture_step_for(robot, q, v, qdd, contact.robot_surface)
        inside = polygon.find_simplex(point) >= 0
        margin = np.max(G @ qdd - h)
        if abs(margin) > 1e-9:
            assert (margin <= 0) == inside
            outcomes.append(inside)
    assert 0 < sum(outcomes) < len(outcomes)


def _capture_step_for(robot, q, v, qdd, surface: str) -> np.ndarray:
    """ξ + T ξ̇ from pinocchio's COM acceleration at (q, v, q̈), over the sole's centre."""
    data = robot.model.createData()
    pin.centerOfMass(robot.model, data, q, v, qdd)
    com, velocity, acceleration = data.com[0], data.vcom[0], data.acom[0]
    pin.framesForwardKinematics(robot.model, data, q)
    height = com[2] - robot.surface_vertices(data, surface).mean(axis=0)[2]
    omega = np.sqrt(9.81 / height)
    xi = com[:2] + velocity[:2] / omega
    return xi + HORIZON * (velocity[:2] + acceleration[:2] / omega)


def _lean(robot, scene, q, contact, bound: bool, ticks: int) -> tuple[MujocoSim, list]:
    """On one foot, a COM task pulling 0.15 m sideways, the posture held: ``ticks`` of
    the controller in MuJoCo."""
    config = ControllerConfig(capture_point=bound)
    controller = WholeBodyController(robot, scene, config)
    controller.set_contacts([ControlContact(contact.robot_surface, scene.surfaces["floor"])])
    controller.tasks = [
        ComTask(robot.com(q) + np.array([0.0, 0.15, 0.0])),
        PostureTask(q),
        AngularMomentumTask(),
    ]
    sim = MujocoSim(robot, scene)
    sim.set_configuration(q)
    outputs = []
    for _ in range(ticks):
        output = controller.solve(sim.configuration(), sim.velocity())
        outputs.append(output)
        sim.step(output.tau)
    return sim, outputs


def test_the_bound_keeps_a_pulled_robot_over_its_sole(one_foot) -> None:
    """A COM task pulling off the sole: with the bound the first tick's ξ + T ξ̇ stays
    in the shrunk sole and after 1.5 s in MuJoCo the COM is still over the sole, at rest;
    without it the first tick already leaves the polygon and the robot falls off the
    sole."""
    robot, scene, q, contact = one_foot
    surface = contact.robot_surface
    full = _capture_polygon(robot, q, surface, 1.0)
    shrunk = _capture_polygon(robot, q, surface, SCALE + 1e-3)
    for bound in (True, False):
        sim, outputs = _lean(robot, scene, q, contact, bound, 750)
        first = _capture_step_for(robot, q, np.zeros(robot.model.nv), outputs[0].qdd, surface)
        over_sole = full.find_simplex(sim.com()[:2]) >= 0
        assert all(o.success for o in outputs)
        if bound:
            assert shrunk.find_simplex(first) >= 0
            assert over_sole
            assert np.linalg.norm(sim.velocity()[:3]) < 0.05
        else:
            assert shrunk.find_simplex(first) < 0
            assert not over_sole


def test_a_capture_polygon_outside_the_force_polygon_is_refused() -> None:
    with pytest.raises(TaskConfigError, match="capture_scale"):
        ControllerConfig(support_scale=0.5, capture_scale=0.6)
