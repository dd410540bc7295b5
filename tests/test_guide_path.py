"""Guide path (§3.1): an RRT for the robot floating in a posture near the surfaces."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from mc_gym.planning import GuidePathConfig, GuidePathError, StanceSearch, plan_guide_path
from mc_gym.robots import load_robot
from mc_gym.scenes import load_scene
from tests.test_ik_statics import mujoco_penetration
from tests.test_stance_search import verify_plan


def _near(surface, point: np.ndarray, proximity: float) -> bool:
    """Whether a point lies above a surface and within ``proximity`` of its polygon,
    by sampling the polygon densely (independent of the planner's exact distance)."""
    if (point - surface.center) @ surface.normal < 0:
        return False
    weights = np.random.default_rng(0).dirichlet(np.ones(len(surface.vertices)), 4000)
    samples = np.vstack([weights @ surface.vertices, surface.vertices])
    return bool(np.linalg.norm(samples - point, axis=1).min() <= proximity + 1e-3)


@pytest.mark.parametrize(("name", "seed"), [("stairs", 0), ("stepping_stones", 1), ("crawl", 2)])
def test_path_floats_near_the_surfaces_to_the_goal(name: str, seed: int) -> None:
    """Every milestone is free of the scene in MuJoCo, in the start's posture, with a
    support near a surface it may touch; edges are short; the last is over the goal."""
    scene = load_scene(name, seed=seed)
    robot = load_robot(scene.robot)
    config = GuidePathConfig()
    path = plan_guide_path(robot, scene, config, seed=seed)
    assert len(path) >= 3
    data = robot.model.createData()
    supports = {c.robot_surface for c in scene.start}
    previous = scene.q_start
    for q in path:
        assert mujoco_penetration(robot, scene, [], q) == 0.0
        np.testing.assert_allclose(q[7:], scene.q_start[7:])  # frozen posture
        # The base moves by at most one step (position + weighted heading).
        step = pin.difference(robot.model, previous, q)
        assert np.linalg.norm(step[:3]) <= config.step + 2 * config.clearance + 1e-9
        previous = q
        pin.framesForwardKinematics(robot.model, data, q)
        centres = {s: robot.surface_placement(data, s).translation for s in supports}
        allowed = {(r, e) for r, e in scene.allowed_pairs}
        assert any(
            _near(surface, centres[s], config.proximity)
            for s in supports
            for surface in scene.surfaces.values()
            if (s, surface.name) in allowed
        )
    goal = [scene.surfaces[name] for name in scene.goal.surfaces]
    for name in scene.goal.robot_surfaces:
        assert any(_near(surface, centres[name], config.proximity) for surface in goal)


def test_same_seed_same_path() -> None:
    scene = load_scene("walk", distance=1.0)
    robot = load_robot(scene.robot)
    first, again = plan_guide_path(robot, scene, seed=3), plan_guide_path(robot, scene, seed=3)
    assert len(first) == len(again)
    assert all(np.array_equal(a, b) for a, b in zip(first, again, strict=True))
    other = plan_guide_path(robot, scene, seed=4)
    assert len(other) != len(first) or not np.allclose(other[0], first[0])


def test_bad_requests() -> None:
    scene = load_scene("walk", distance=1.0)
    robot = load_robot(scene.robot)
    with pytest.raises(GuidePathError, match="unknown posture 'cartwheel'"):
        plan_guide_path(robot, scene, GuidePathConfig(posture="cartwheel"))
    with pytest.raises(GuidePathError, match="does not float free"):
        # Sitting at the origin of the base sinks the legs into the floor.
        plan_guide_path(robot, scene, GuidePathConfig(posture="sit"))
    with pytest.raises(GuidePathError, match="no guide path in"):
        plan_guide_path(robot, scene, GuidePathConfig(max_samples=2))


def test_search_follows_an_rrt_guide() -> None:
    """The stance search plans a walk with the RRT's milestones as its α guide."""
    scene = load_scene("walk", distance=1.0)
    robot = load_robot(scene.robot)
    milestones = plan_guide_path(robot, scene)
    search = StanceSearch(robot, scene, milestones=milestones)
    assert all(np.array_equal(a, b) for a, b in zip(search.milestones, milestones, strict=True))
    plan = search.plan(time_limit=60.0)
    assert plan is not None, search.stats
    verify_plan(robot, scene, plan)
