"""Robot models: G1 and Talos from example-robot-data, their surfaces and postures."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from mc_gym.contact import ContactPatch, in_static_equilibrium
from mc_gym.exceptions import RobotError
from mc_gym.robots import ROBOT_SURFACE_NAMES, RobotSurface, list_robots, load_robot
from mc_gym.robots.robot import padded_surfaces


@pytest.mark.parametrize(("name", "nv", "mass"), [("g1", 35, 33.34), ("talos", 38, 90.3)])
def test_models_have_a_free_flyer_and_every_surface(name: str, nv: int, mass: float) -> None:
    """Free-flyer root, the URDF's mass and DoF, all nine surfaces on existing frames."""
    robot = load_robot(name)
    assert robot.model.joints[1].shortname() == "JointModelFreeFlyer"
    assert robot.model.nv == nv
    assert robot.mass == pytest.approx(mass, abs=0.05)
    assert set(robot.surfaces) == set(ROBOT_SURFACE_NAMES)
    assert robot.surfaces["left_hand"].bilateral and not robot.surfaces["left_foot"].bilateral
    assert robot.collision_model.ngeoms > 10
    assert np.all(robot.model.effortLimit[6:] > 0)


@pytest.mark.parametrize("name", ["g1", "talos"])
def test_postures_rest_flat_on_their_contacts_in_equilibrium(name: str) -> None:
    """Each posture's contact polygons are coplanar, face one way, and hold the COM."""
    robot = load_robot(name)
    data = robot.model.createData()
    assert "stand" in robot.posture_contacts
    for posture, contacts in robot.posture_contacts.items():
        q = robot.postures[posture]
        lo, hi = robot.model.lowerPositionLimit[7:], robot.model.upperPositionLimit[7:]
        assert np.all((q[7:] >= lo) & (q[7:] <= hi)), posture
        pin.framesForwardKinematics(robot.model, data, q)
        normals = np.array([robot.surface_placement(data, c).rotation[:, 2] for c in contacts])
        vertices = np.vstack([robot.surface_vertices(data, c) for c in contacts])
        down = normals.mean(axis=0) / np.linalg.norm(normals.mean(axis=0))
        assert np.degrees(np.arccos(np.clip(normals @ down, -1, 1))).max() < 2.0, posture
        heights = (vertices - vertices.mean(axis=0)) @ down
        assert np.ptp(heights) < 4e-3, posture
        # Express in a frame whose z is the floor normal (-down) and check equilibrium.
        R = pin.Quaternion.FromTwoVectors(-down, np.array([0.0, 0.0, 1.0])).matrix()
        patches = []
        for contact in contacts:
            world = robot.surface_vertices(data, contact) @ R.T
            world[:, 2] = 0.0
            patches.append(ContactPatch(world, [0, 0, 1], 0.7))
        assert in_static_equilibrium(patches, R @ robot.com(q)), posture


def test_unknown_robot_lists_the_known_ones() -> None:
    """load_robot of an unknown name raises RobotError naming the available robots."""
    assert list_robots() == ["g1", "talos"]
    with pytest.raises(RobotError) as error:
        load_robot("atlas")
    assert str(error.value) == "unknown robot 'atlas'; available: g1, talos"


def test_robot_surface_frame_and_validation() -> None:
    """The surface frame sits at the centroid with n the winding's normal; bad polygons fail."""
    surface = RobotSurface(
        "sole", "foot", [[0.1, 0.05, 0], [0.1, -0.05, 0], [-0.1, -0.05, 0], [-0.1, 0.05, 0]]
    )
    assert np.allclose(surface.placement.translation, 0.0)
    assert np.allclose(surface.placement.rotation[:, 2], [0, 0, -1])
    assert np.allclose(sorted(np.abs(surface.local_polygon()).max(axis=0)), [0.05, 0.1])
    with pytest.raises(
        RobotError, match=r"^robot surface 'bad': ContactPatch.vertices must form a strictly convex"
    ):
        RobotSurface("bad", "foot", [[0, 0, 0], [2, 0, 0], [1, 0.2, 0], [2, 2, 0], [0, 2, 0]])


def test_g1_hand_variant_has_palm_surfaces() -> None:
    """The G1 variant with dexterous hands loads, its hands on the palm links, bilateral."""
    robot = load_robot("g1", hands=True)
    assert robot.model.nq > load_robot("g1").model.nq
    assert robot.surfaces["left_hand"].frame == "left_hand_palm_link"
    assert robot.surfaces["right_hand"].bilateral


@pytest.mark.parametrize("name", ["g1", "talos"])
def test_a_foot_arch_is_a_strip_of_its_sole_on_the_same_body(name: str) -> None:
    """Each arch lies in its sole's plane, inside it, 3 cm long, under the ankle; sole and
    arch are body mates, and only the sole has a contact pad."""
    robot = load_robot(name)
    for side in ("left", "right"):
        sole, arch = robot.surfaces[f"{side}_foot"], robot.surfaces[f"{side}_foot_arch"]
        assert arch.frame == sole.frame
        assert np.allclose(arch.vertices[:, 2], sole.vertices[0, 2])
        assert np.ptp(arch.vertices[:, 0]) == pytest.approx(0.03)
        assert arch.vertices[:, 0].mean() == pytest.approx(0.0)
        assert np.allclose(np.ptp(arch.vertices[:, 1]), np.ptp(sole.vertices[:, 1]))
        assert robot.body_mates[f"{side}_foot"] == {f"{side}_foot_arch"}
        assert robot.body_mates[f"{side}_foot_arch"] == {f"{side}_foot"}
    assert robot.body_mates["left_hand"] == frozenset()
    assert set(padded_surfaces(robot.surfaces)) == set(robot.surfaces) - {
        "left_foot_arch",
        "right_foot_arch",
    }
