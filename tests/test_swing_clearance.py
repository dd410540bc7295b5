"""The height a swing clears (the surfaces under its path, not those over it), and the
bodies that come down over their target (longer than it along the swing)."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from mc_gym.controllers.swing_clearance import overhangs, swing_clearance
from mc_gym.robots import load_robot
from mc_gym.scenes import load_scene

_UP = np.array([0.0, 0.0, 1.0])


def test_a_step_over_a_stair_clears_the_stair_between() -> None:
    """From the floor to the second tread, the straight path runs through the first
    tread's slab: the swing clears its top."""
    scene = load_scene("stairs", seed=0)
    step_1, step_2 = scene.surfaces["step_1"].center, scene.surfaces["step_2"].center
    start = np.append(2.0 * step_1[:2] - step_2[:2], 0.0)  # on the floor before step 1
    height = swing_clearance(scene, start, step_2, _UP, width=0.1)
    assert height >= step_1[2] - 1e-9


def test_a_hand_reaching_a_rung_passes_under_the_rungs_above() -> None:
    """A hand rising to the ladder's second rung from beside the hip: the rungs above it
    and the platform are thin slabs wholly over the path and do not lift the swing (they
    did: its waypoint went over the ladder's top and the grasp timed out); the target
    rung itself is still cleared."""
    scene = load_scene("ladder", seed=0)
    rung = scene.surfaces["rung_2"].center
    start = np.array([rung[0] - 0.2, rung[1] + 0.2, 0.6 * rung[2]])
    height = swing_clearance(scene, start, rung, _UP, width=0.05)
    assert height == pytest.approx(rung[2] - start[2])


@pytest.mark.parametrize(
    ("name", "surface", "body", "longer"),
    [
        ("ladder", "rung_1", "left_foot_arch", True),  # a 3 cm arch, its 21 cm sole
        ("stairs", "step_1", "left_foot", False),
        ("stairs", "step_1", "left_foot_arch", False),
    ],
)
def test_a_sole_onto_a_rung_is_longer_than_its_target(
    name: str, surface: str, body: str, longer: bool
) -> None:
    """A G1 sole facing the ladder, its arch set on a 4 cm rung, reaches past it front
    and back (its arch counts its whole sole): it comes down over the rung; onto a
    stair's tread, deeper than a foot, it does not (nor for a swing straight up)."""
    scene = load_scene(name, seed=0)
    robot = load_robot(scene.robot)
    data = robot.model.createData()
    pin.framesForwardKinematics(robot.model, data, scene.q_start)
    facing = robot.surface_placement(data, body).rotation  # flat, facing +x
    target = pin.SE3(facing, scene.surfaces[surface].center)
    start = target.translation - np.array([0.3, 0.0, 0.2])
    assert overhangs(robot, body, scene.surfaces[surface], target, start) is longer
    below = target.translation - np.array([0.0, 0.0, 0.2])
    assert not overhangs(robot, body, scene.surfaces[surface], target, below)
