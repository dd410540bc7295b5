"""The height a swing clears: the surfaces under its path, not those over it."""

from __future__ import annotations

import numpy as np
import pytest

from mc_gym.controllers.swing_clearance import swing_clearance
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
