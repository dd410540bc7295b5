"""Kinematic reach bound: a true upper bound, attained by a straight chain, exact distances."""

from __future__ import annotations

from itertools import combinations

import numpy as np
import pinocchio as pin
import pytest
import qpsolvers

from mc_gym.planning import Contact, IKStaticsConfig, solve_ik_statics
from mc_gym.planning.reach_bound import polygon_distance, reach_bound, unreachable_pair
from mc_gym.robots import RobotSurface, load_robot
from mc_gym.scenes import EnvSurface, load_scene


@pytest.mark.parametrize("name", ["g1", "talos"])
def test_no_configuration_exceeds_the_bound(name: str) -> None:
    """Random configurations, inside the joint limits and far beyond: every pair of
    surface origins is at most ``reach_bound`` apart, and the bound is not vacuous."""
    robot = load_robot(name)
    model, data = robot.model, robot.model.createData()
    rng = np.random.default_rng(1)
    names = list(robot.surfaces)
    widest = dict.fromkeys(combinations(names, 2), 0.0)
    lower, upper = model.lowerPositionLimit[7:], model.upperPositionLimit[7:]
    for k in range(400):
        q = robot.q_home.copy()
        q[7:] = rng.uniform(lower, upper) if k % 2 else rng.uniform(-np.pi, np.pi, model.nq - 7)
        pin.framesForwardKinematics(model, data, q)
        origins = {s: robot.surface_placement(data, s).translation for s in names}
        for a, b in widest:
            widest[(a, b)] = max(widest[(a, b)], float(np.linalg.norm(origins[a] - origins[b])))
    for (a, b), distance in widest.items():
        bound = reach_bound(robot, a, b)
        assert distance <= bound + 1e-9, (a, b)
        assert bound == reach_bound(robot, b, a)
    feet = widest[("left_foot", "right_foot")]
    assert feet > 0.6 * reach_bound(robot, "left_foot", "right_foot")


class _ToyRobot:
    """An arm on a free flyer: joints 0.3, 0.2 and 0.1 m apart along x (the second
    optionally prismatic), an end surface 0.05 m beyond the last joint and a base
    surface 0.04 m behind the root."""

    def __init__(self, slide: bool = False) -> None:
        model = pin.Model()
        parent = model.addJoint(0, pin.JointModelFreeFlyer(), pin.SE3.Identity(), "root")
        joints = [pin.JointModelRZ(), pin.JointModelPX() if slide else pin.JointModelRY()]
        joints += [pin.JointModelRZ(), pin.JointModelRY()]
        for k, (length, joint) in enumerate(zip((0.0, 0.3, 0.2, 0.1), joints, strict=True)):
            placement = pin.SE3(np.eye(3), np.array([length, 0.0, 0.0]))
            parent = model.addJoint(parent, joint, placement, f"j{k}")
        for joint, x, frame in ((parent, 0.05, "end"), (1, -0.04, "base")):
            offset = pin.SE3(np.eye(3), np.array([x, 0.0, 0.0]))
            model.addFrame(pin.Frame(frame, joint, offset, pin.FrameType.OP_FRAME))
        square = 0.01 * np.array([[-1, -1, 0], [1, -1, 0], [1, 1, 0], [-1, 1, 0]], dtype=float)
        self.model = model
        self.surfaces = {
            "end": RobotSurface("end", "end", square),
            "base": RobotSurface("base", "base", square),
        }


def _toy_distance(robot: _ToyRobot, joints: np.ndarray) -> float:
    model, data = robot.model, robot.model.createData()
    pin.framesForwardKinematics(model, data, np.concatenate([[0, 0, 0, 0, 0, 0, 1], joints]))
    ends = [data.oMf[model.getFrameId(f)].translation for f in ("end", "base")]
    return float(np.linalg.norm(ends[0] - ends[1]))


def test_a_straight_chain_attains_the_bound() -> None:
    """By hand: 0.04 + (0.3 + 0.2 + 0.1) + 0.05 m, met with every joint at zero (the
    chain straight), never exceeded elsewhere."""
    robot = _ToyRobot()
    assert reach_bound(robot, "end", "base") == pytest.approx(0.69, abs=1e-12)
    assert _toy_distance(robot, np.zeros(4)) == pytest.approx(0.69, abs=1e-12)
    for joints in np.random.default_rng(0).uniform(-3, 3, (50, 4)):
        assert _toy_distance(robot, joints) < 0.69


def test_a_prismatic_joint_has_no_bound() -> None:
    """A joint that translates its child breaks the chain argument: no bound (inf)."""
    assert reach_bound(_ToyRobot(slide=True), "end", "base") == float("inf")


def _square(size: float) -> EnvSurface:
    vertices = size * np.array([[-1, -1, 0], [1, -1, 0], [1, 1, 0], [-1, 1, 0]], dtype=float)
    return EnvSurface("square", vertices, np.array([0.0, 0.0, 1.0]), 0.7)


@pytest.mark.parametrize("grow", [0.0, 0.05])
def test_polygon_distance_matches_a_qp(grow: float) -> None:
    """Distance to the grown polygon against a QP: min ‖x - p‖² over the plane's
    half-planes moved out by ``grow``, in the surface frame."""
    surface = _square(0.5)
    outward, offsets = surface.halfplanes
    rng = np.random.default_rng(2)
    for point in rng.uniform(-1.5, 1.5, (30, 3)):
        xy = qpsolvers.solve_qp(
            np.eye(2), -point[:2], outward, offsets + grow, solver="daqp"
        )  # the surface frame is the world frame here
        expected = np.hypot(np.linalg.norm(xy - point[:2]), point[2])
        assert polygon_distance(surface, point, grow) == pytest.approx(expected, abs=1e-9)


def test_a_far_foot_is_refused_before_any_iteration() -> None:
    """A foot fixed 2 m from the other: refused with no iteration, and the SQP without
    the check fails too (contact geometry)."""
    robot, scene = load_robot("g1"), load_scene("walk")
    feet = {c.robot_surface: c for c in scene.start}
    x, y, yaw = feet["right_foot"].pose
    far = Contact("right_foot", "floor", (x + 2.0, y, yaw))
    contacts = [feet["left_foot"], far]
    found = unreachable_pair(robot, scene, contacts, 1e-4, 1e-4)
    assert found is not None and found[2] > found[3]
    result = solve_ik_statics(robot, scene, contacts, scene.q_start)
    assert not result.success and result.iterations == 0
    assert result.reason.startswith("unreachable: left_foot on floor and right_foot on floor")
    unchecked = IKStaticsConfig(reach_check=False)
    result = solve_ik_statics(robot, scene, contacts, scene.q_start, config=unchecked)
    assert not result.success and "contact geometry" in result.reason


def test_placed_contacts_at_a_configuration_are_never_refused() -> None:
    """Contacts read off any configuration (every surface on a plane through its
    origin) are within reach whatever the configuration: the check refuses none."""
    robot = load_robot("g1")
    model, data = robot.model, robot.model.createData()
    rng = np.random.default_rng(3)
    names = ["left_foot", "right_foot", "left_hand", "right_hand", "left_knee"]
    for _ in range(50):
        q = robot.q_home.copy()
        q[7:] = rng.uniform(model.lowerPositionLimit[7:], model.upperPositionLimit[7:])
        pin.framesForwardKinematics(model, data, q)
        surfaces, contacts = {}, []
        for name in names:
            placement = robot.surface_placement(data, name)
            normal = -placement.rotation[:, 2]
            tangent = placement.rotation[:, 0]
            corners = placement.translation + 0.5 * np.array(
                [
                    s * tangent + t * np.cross(normal, tangent)
                    for s, t in ((-1, -1), (1, -1), (1, 1), (-1, 1))
                ]
            )
            surfaces[name] = EnvSurface(f"plane_{name}", corners, normal, 0.7)
        fake = type("FakeScene", (), {"surfaces": {s.name: s for s in surfaces.values()}})()
        for name in names:
            placement = robot.surface_placement(data, name)
            pose, _, _ = surfaces[name].from_world(placement.translation, placement.rotation)
            kind = "free" if name == "left_hand" else "fixed"
            contacts.append(Contact(name, f"plane_{name}", None if kind == "free" else pose, kind))
        assert unreachable_pair(robot, fake, contacts, 0.0, 0.0) is None
