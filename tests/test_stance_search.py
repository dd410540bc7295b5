"""Moves, transitions, plans and the best-first stance search (Algorithm 1)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

from mc_gym.contact import StaticEquilibriumRegion
from mc_gym.exceptions import InvalidStanceError
from mc_gym.planning import (
    AddContact,
    IKStaticsConfig,
    Plan,
    RemoveContact,
    SearchError,
    StanceSearch,
    apply_move,
    moves,
)
from mc_gym.planning.transition import hanging_feet
from mc_gym.robots import load_robot
from mc_gym.scenes import load_scene
from tests.conftest import on_surface_points, support_patch


@pytest.fixture(scope="module")
def short_walk():
    scene = load_scene("walk", distance=1.0)
    return load_robot(scene.robot), scene


def test_moves_follow_the_allowed_pairs(short_walk) -> None:
    """No add for a surface in contact, a remove per contact, none when one contact is left."""
    _, scene = short_walk
    both = moves(scene.start, scene)
    assert sorted(m.robot_surface for m in both if isinstance(m, RemoveContact)) == [
        "left_foot",
        "right_foot",
    ]
    assert not any(isinstance(m, AddContact) for m in both)  # both feet are down already
    one = scene.start.removed("left_foot")
    assert moves(one, scene) == [AddContact("left_foot", "floor")]


def test_apply_move_removes_then_adds(short_walk) -> None:
    """Removing a foot gives a one-foot stance; adding it back places it on the floor."""
    robot, scene = short_walk
    removed = apply_move(robot, scene, scene.start, scene.q_start, RemoveContact("left_foot"))
    assert removed.success, removed.reason
    assert removed.stance.robot_surfaces == ("right_foot",)
    added = apply_move(robot, scene, removed.stance, removed.q, AddContact("left_foot", "floor"))
    assert added.success, added.reason
    assert added.stance.robot_surfaces == ("left_foot", "right_foot")
    with pytest.raises(
        InvalidStanceError,
        match=r"^left_foot \(or another surface of its body\) is already in contact: it cannot be added$",
    ):
        apply_move(robot, scene, scene.start, scene.q_start, AddContact("left_foot", "floor"))
    with pytest.raises(InvalidStanceError, match=r"^the last contact cannot be removed$"):
        apply_move(robot, scene, removed.stance, removed.q, RemoveContact("right_foot"))


def test_a_hanging_foot_is_not_swung_by_a_hand_move() -> None:
    """From one foot on the stairs, the IK places a hand on the rail by swinging the
    hanging foot 0.4 m (a counterweight): without ``hanging_foot_travel`` (None)
    the move succeeds and the foot's travel (from the frames, here) is over 0.25 m;
    bounded at 0.25 m the move fails, the foot and its travel named. A foot on its arch
    or with its knee down does not hang; a lone sole leaves the other foot hanging."""
    robot, scene = load_robot("g1"), load_scene("stairs", seed=44)
    lifted = apply_move(robot, scene, scene.start, scene.q_start, RemoveContact("right_foot"))
    assert lifted.success, lifted.reason
    grasp = AddContact("left_hand", "handrail")
    free = apply_move(
        robot,
        scene,
        lifted.stance,
        lifted.q,
        grasp,
        config=IKStaticsConfig(hanging_foot_travel=None),
    )
    assert free.success, free.reason
    data = robot.model.createData()
    ends = []
    for q in (lifted.q, free.q):
        pin.framesForwardKinematics(robot.model, data, q)
        ends.append(robot.surface_placement(data, "right_foot").translation.copy())
    travel = float(np.linalg.norm(ends[1] - ends[0]))
    assert travel > 0.25
    bounded = apply_move(
        robot,
        scene,
        lifted.stance,
        lifted.q,
        grasp,
        config=IKStaticsConfig(hanging_foot_travel=0.25),
    )
    assert not bounded.success and bounded.stance == lifted.stance
    assert bounded.reason.startswith(
        f"hanging foot: right_foot moved {travel:.3f} m, more than hanging_foot_travel (0.250 m)"
    )
    assert hanging_feet(robot, {"left_foot"}) == ["right_foot"]
    assert hanging_feet(robot, {"left_foot_arch", "right_knee"}) == []
    assert hanging_feet(robot, {"left_hand", "right_hand"}) == ["left_foot", "right_foot"]


def test_a_foot_arch_stands_on_a_ladder_rung() -> None:
    """Hands on a rung, the sole lifted: its arch, not the sole while it is down, goes on
    the first rung, and the whole arch lies on the 4 cm deep rung."""
    scene = load_scene("ladder", seed=0)
    robot = load_robot(scene.robot)
    stance, q = scene.start, scene.q_start
    assert not any(m.robot_surface == "left_foot_arch" for m in moves(stance, scene))
    with pytest.raises(InvalidStanceError, match=r"^left_foot_arch \(or another surface"):
        apply_move(robot, scene, stance, q, AddContact("left_foot_arch", "rung_1"))
    for move in (
        AddContact("left_hand", "rung_3"),
        AddContact("right_hand", "rung_3"),
        RemoveContact("left_foot"),
        AddContact("left_foot_arch", "rung_1"),
    ):
        transition = apply_move(robot, scene, stance, q, move)
        assert transition.success, (move, transition.reason)
        stance, q = transition.stance, transition.q
    assert AddContact("left_foot", "floor") not in moves(stance, scene)
    rung = scene.surfaces["rung_1"]
    data = robot.model.createData()
    pin.framesForwardKinematics(robot.model, data, q)
    local = (robot.surface_vertices(data, "left_foot_arch") - rung.center) @ rung.rotation
    corners = (rung.vertices - rung.center) @ rung.rotation
    assert np.abs(local[:, 2]).max() < 2e-3
    assert np.all(np.abs(local[:, :2]) <= np.abs(corners[:, :2]).max(axis=0) + 2e-3)


def test_the_search_aims_a_foot_arch_at_a_rungs_middle_line() -> None:
    """A rung (4 cm deep) is narrower than the disc a foot's arch turns in (radius
    4.1 cm): the search's targets for the arch lie on the rung's middle line, and the
    first is reached. (Shrunk by the whole disc, the rung was empty and the targets fell
    outside it: the ladder's search never put a foot on a rung.)"""
    scene = load_scene("ladder", seed=0)
    robot = load_robot(scene.robot)
    stance, q = scene.start, scene.q_start
    for move in (
        AddContact("left_hand", "rung_3"),
        AddContact("right_hand", "rung_3"),
        RemoveContact("left_foot"),
    ):
        transition = apply_move(robot, scene, stance, q, move)
        assert transition.success, (move, transition.reason)
        stance, q = transition.stance, transition.q
    targets = StanceSearch(robot, scene)._targets(q, AddContact("left_foot_arch", "rung_1"))
    assert targets
    outward, offsets = scene.surfaces["rung_1"].halfplanes
    for target, _ in targets:
        assert np.max(outward @ np.array(target[:2]) - offsets) == pytest.approx(-offsets.min())
    add = AddContact("left_foot_arch", "rung_1", targets[0][0])
    transition = apply_move(robot, scene, stance, q, add)
    assert transition.success, transition.reason


def verify_plan(robot, scene, plan: Plan) -> None:
    """Independently of the planner: one contact changes per step, each transition
    configuration makes both stances' contacts and balances on the shared ones."""
    assert plan.stances[0] == scene.start
    assert scene.goal_reached(plan.stances[-1], plan.configurations[-1])
    data = robot.model.createData()
    for before, after, q in zip(
        plan.stances, plan.stances[1:], plan.configurations[1:], strict=False
    ):
        assert abs(len(after) - len(before)) == 1
        assert len(set(before.contacts) ^ set(after.contacts)) == 1
        pin.framesForwardKinematics(robot.model, data, q)
        for contact in before.contacts | after.contacts:
            surface = scene.surfaces[contact.env_surface]
            points = on_surface_points(robot, data, contact.robot_surface)
            assert np.abs((points - surface.center) @ surface.normal).max() < 2e-3
        shared = before.contacts & after.contacts
        patches = [
            support_patch(robot, data, c.robot_surface, scene.surfaces[c.env_surface])
            for c in shared
        ]
        # within 0.1 mm: the solver's balance tolerance (1e-5 m g) allows that much
        assert StaticEquilibriumRegion(patches, tol=1e-4).contains(robot.com(q))


def test_search_plans_a_short_walk(short_walk, tmp_path: Path) -> None:
    """Algorithm 1 walks 1 m; the plan passes the verifier and survives a JSON round trip."""
    robot, scene = short_walk
    search = StanceSearch(robot, scene)
    plan = search.plan(time_limit=60.0)
    assert plan is not None, search.stats
    verify_plan(robot, scene, plan)
    assert plan.stats["ik_calls"] >= len(plan) and plan.stats["expanded"] >= 1
    path = tmp_path / "plan.json"
    plan.save(path)
    loaded = Plan.load(path)
    assert loaded.stances == plan.stances
    assert np.allclose(np.array(loaded.configurations), np.array(plan.configurations), atol=1e-8)
    assert '"robot_surface": "left_foot"' in path.read_text()


def test_partial_expansion_plans_a_short_walk(short_walk) -> None:
    """Expanding a stance move by move, back to the queue after a child a step better,
    still walks 1 m with a verified plan, in no more IK-and-statics calls than the
    moves of all the stances it expands."""
    robot, scene = short_walk
    search = StanceSearch(robot, scene, partial_expansion=True)
    plan = search.plan(time_limit=60.0)
    assert plan is not None, search.stats
    verify_plan(robot, scene, plan)
    assert len(plan) <= plan.stats["ik_calls"] <= 20 * plan.stats["expanded"]


@pytest.mark.parametrize("partial", [False, True])
def test_lunges_are_tried_once_nothing_shorter_is_left(short_walk, partial: bool) -> None:
    """With a longest step below zero every add's target is a lunge: the stances' other
    moves (the removes) are all tried first, the queue runs dry, and the lunges are
    tried then — the walk is still planned and verified."""
    robot, scene = short_walk
    search = StanceSearch(robot, scene, longest_step=-1.0, partial_expansion=partial)
    plan = search.plan(time_limit=60.0)
    assert plan is not None, search.stats
    verify_plan(robot, scene, plan)


def test_a_target_the_body_would_travel_far_to_is_a_lunge(short_walk) -> None:
    """An add's targets (a full step, half a step, none) are lunges exactly where the
    body would travel farther than ``longest_swing`` from where it is."""
    from mc_gym.stance import AddContact

    robot, scene = short_walk
    q = scene.q_start
    search = StanceSearch(robot, scene, longest_swing=0.2)
    targets = search._targets(q, AddContact("left_foot", "floor"))
    data = robot.model.createData()
    pin.framesForwardKinematics(robot.model, data, q)
    here = robot.surface_placement(data, "left_foot").translation
    floor = scene.surfaces["floor"]
    travel = [
        float(np.linalg.norm(floor.center + floor.rotation[:, :2] @ t[:2] - here))
        for t, _ in targets
    ]
    assert [lunge for _, lunge in targets] == [d > 0.2 for d in travel]
    assert max(travel) > 0.2 > min(travel)  # the full step goes 0.25 m, the others less
    unbounded = StanceSearch(robot, scene, longest_swing=10.0)
    assert not any(lunge for _, lunge in unbounded._targets(q, AddContact("left_foot", "floor")))


def test_an_added_sole_turns_towards_the_milestone_heading(short_walk) -> None:
    """With a guide turned by ψ, a sole's targets turn by ψ (less the start's small
    offset), at most π/8 a step; without a guide, or with milestones passed in (an
    RRT's) unless asked, they keep the sole's yaw."""
    robot, scene = short_walk
    q = scene.q_start
    data = robot.model.createData()
    pin.framesForwardKinematics(robot.model, data, q)
    floor = scene.surfaces["floor"]
    placement = robot.surface_placement(data, "left_foot")
    (_, _, yaw_now), _, _ = floor.from_world(placement.translation, placement.rotation)
    add = AddContact("left_foot", "floor")

    def turned(heading: float | None, face: bool | None = True) -> list[float]:
        guide = None
        if heading is not None:
            milestone = q.copy()
            rotation = (
                pin.rpy.rpyToMatrix(0.0, 0.0, heading)
                @ pin.Quaternion(q[6], q[3], q[4], q[5]).matrix()
            )
            milestone[3:7] = pin.Quaternion(rotation).coeffs()
            milestone[0] += 0.5
            guide = [milestone]
        search = StanceSearch(robot, scene, milestones=guide, face_milestones=face)
        return [float(np.angle(np.exp(1j * (t[2] - yaw_now)))) for t, _ in search._targets(q, add)]

    assert np.allclose(turned(None), 0.0, atol=1e-6)
    assert np.allclose(turned(1.2, face=None), 0.0, atol=1e-6)
    small = turned(0.2)
    assert np.allclose(small, small[0]) and abs(small[0] - 0.2) < 0.02  # the start's offset
    assert np.allclose(turned(1.2), np.pi / 8, atol=1e-6)
    assert np.allclose(turned(-1.2), -np.pi / 8, atol=1e-6)


def test_the_milestone_guide_passes_milestones_the_com_skipped(short_walk) -> None:
    """κ advances past a milestone the COM came within the radius of, and past every one
    before it; a COM near none leaves κ; past the last, no guide."""
    from mc_gym.planning.milestone_guide import MilestoneGuide

    robot, scene = short_walk
    steps = []
    for dx in (0.4, 0.8, 1.2):
        q = scene.q_start.copy()
        q[0] += dx
        steps.append(q)
    guide = MilestoneGuide.build(robot, steps, radius=0.1)
    coms = [robot.com(q) for q in steps]
    assert guide.advance(0, coms[0]) == 1
    assert guide.advance(0, coms[1]) == 2  # the first one skipped
    assert guide.advance(1, coms[2] + [0.05, 0.0, 0.0]) == 3
    assert guide.guide(3) is None and guide.aim(3) is None
    assert guide.advance(1, coms[0]) == 1  # behind κ: no way back
    assert guide.advance(0, coms[0] + [0.0, 0.2, 0.0]) == 0


def test_a_crawl_milestone_turns_no_knee() -> None:
    """On all fours the base's forward axis points down: the crawl's milestones face
    nothing, and an added knee of a body turned off the milestones' heading keeps its
    yaw (its body's nominal frame the base's)."""
    scene = load_scene("crawl", seed=1)
    robot = load_robot(scene.robot)
    q = scene.q_start.copy()
    turn = pin.rpy.rpyToMatrix(0.0, 0.0, 0.3)
    q[3:7] = pin.Quaternion(turn @ pin.Quaternion(q[6], q[3], q[4], q[5]).matrix()).coeffs()
    data = robot.model.createData()
    pin.framesForwardKinematics(robot.model, data, q)
    floor = scene.surfaces["floor"]
    placement = robot.surface_placement(data, "left_knee")
    (_, _, yaw_now), _, _ = floor.from_world(placement.translation, placement.rotation)
    search = StanceSearch(robot, scene)
    assert search.face_milestones and search.milestones
    targets = search._targets(q, AddContact("left_knee", "floor"))
    turns = [np.angle(np.exp(1j * (t[2] - yaw_now))) for t, _ in targets]
    assert targets and np.allclose(turns, 0.0, atol=1e-6)


def test_a_lifted_goal_surface_costs_its_distance_to_the_goal_surface() -> None:
    """Crawling, a knee lifted off the floor (a goal surface) adds about its height to
    the priority, not its distance to the floor's centre."""
    from mc_gym.planning import goal_distance

    scene = load_scene("crawl", seed=1)
    robot = load_robot(scene.robot)
    q = scene.q_start.copy()
    on_all_fours = goal_distance(robot, scene, scene.start, q)
    lifted = goal_distance(robot, scene, scene.start.removed("left_knee"), q)
    assert 0.0 <= lifted - on_all_fours < 0.01


def test_out_of_time_returns_none_with_stats(short_walk) -> None:
    """A search that runs out of time returns None; its statistics stay readable."""
    robot, scene = short_walk
    search = StanceSearch(robot, scene)
    assert search.plan(time_limit=1e-3) is None
    assert search.stats["time"] > 0 and search.stats["expanded"] <= 1


def test_bad_search_requests(short_walk) -> None:
    """Non-positive time limits and goals no allowed pair can reach are SearchErrors."""
    from dataclasses import replace

    robot, scene = short_walk
    with pytest.raises(SearchError, match=r"^time_limit must be positive, got 0$"):
        StanceSearch(robot, scene).plan(time_limit=0)
    unreachable = replace(scene, goal=replace(scene.goal, robot_surfaces=("seat",)))
    with pytest.raises(SearchError, match=r"^goal: no allowed pair puts seat on floor$"):
        StanceSearch(robot, unreachable)
    from mc_gym.stance import Stance

    unsupported = replace(scene, start=Stance(c.with_kind("zero_force") for c in scene.start))
    with pytest.raises(SearchError, match=r"^the start stance is not in static equilibrium: "):
        StanceSearch(robot, unsupported)
