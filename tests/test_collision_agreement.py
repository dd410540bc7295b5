"""The planner's collision model (coal) agrees with MuJoCo's geoms: what IK-and-statics
accepts, the simulator finds free of penetration (issue 18, item 3)."""

from __future__ import annotations

import numpy as np
import pytest

from mc_gym.planning.collision_constraints import CollisionConstraints
from mc_gym.planning.transition import apply_move, moves
from mc_gym.robots import load_robot
from mc_gym.robots.robot import pad_name
from mc_gym.scenes import list_scenes, load_scene
from mc_gym.sim import MujocoSim
from mc_gym.sim.penetration import penetrations
from mc_gym.stance import AddContact, Contact, ContactKind, RemoveContact

DEPTH = 5e-3  # [m] MuJoCo penetration tolerated, pads against their surfaces excepted


def _accepted_transitions(name: str, seed: int, count: int):
    """A random walk of ``count`` moves from the scene's start (adds more often than
    removals, each from the legal ones); the accepted transitions as (move, contacts
    made at the transition configuration, q)."""
    scene = load_scene(name, seed=seed)
    robot = load_robot(scene.robot)
    rng = np.random.default_rng(seed)
    stance, q = scene.start, scene.q_start
    accepted = []
    for _ in range(count):
        legal = moves(stance, scene)
        adds = [m for m in legal if isinstance(m, AddContact)]
        removes = [m for m in legal if isinstance(m, RemoveContact)]
        pool = adds if adds and (rng.random() < 0.6 or not removes) else removes
        move = pool[int(rng.integers(len(pool)))]
        transition = apply_move(robot, scene, stance, q, move)
        if not transition.success:
            continue
        made = transition.stance if isinstance(move, AddContact) else stance
        accepted.append((move, list(made), transition.q))
        stance, q = transition.stance, transition.q
    return robot, scene, accepted


@pytest.mark.parametrize("name", list_scenes())
def test_accepted_transitions_do_not_penetrate_in_mujoco(name: str) -> None:
    """Every transition IK-and-statics accepts along random walks of a scenario has no
    MuJoCo contact deeper than 5 mm but the contacting pads against their surfaces
    (robot-scene and robot-robot)."""
    checked = 0
    for seed in (0, 1):
        robot, scene, accepted = _accepted_transitions(name, seed, 8)
        sim = MujocoSim(robot, scene)
        for move, contacts, q in accepted:
            found = penetrations(sim, q, contacts, DEPTH)
            assert not found, f"{name} seed {seed}, {move}: {found[:3]}"
        checked += len(accepted)
    assert checked > 0


def test_wall_standup_hand_on_floor_keeps_the_wrist_out() -> None:
    """The case of issue 18: adding ``right_hand`` on the floor of ``wall_standup``
    seed 8 once left the wrist 15.7 mm inside the floor; now the solver either refuses
    the move or keeps the wrist out."""
    scene = load_scene("wall_standup", seed=8)
    robot = load_robot(scene.robot)
    transition = apply_move(
        robot, scene, scene.start, scene.q_start, AddContact("right_hand", "floor")
    )
    if transition.success:
        sim = MujocoSim(robot, scene)
        assert not penetrations(sim, transition.q, list(transition.stance), DEPTH)


def test_only_the_pad_is_exempt_against_its_surface() -> None:
    """With ``contact_sink``, a contact's pad has no pair with its surface, the other
    pieces of its link and of the link before it do, with the margin lowered by the
    sink; a grasp's wrist stays exempt (as in MuJoCo); without it, both links are
    exempt whole."""
    scene = load_scene("stairs", seed=0)
    robot = load_robot(scene.robot)
    foot = Contact("right_foot", "floor", None, ContactKind.FREE)
    hand = Contact("right_hand", "handrail", None, ContactKind.FREE)
    constraints = CollisionConstraints(robot, scene, [foot, hand], 0.001, contact_sink=0.003)
    names = [b.name for b in constraints.robot_bodies]
    column = {b.name: j for j, b in enumerate(constraints.env_bodies)}
    pairs = dict(zip(constraints.env_pairs, constraints.margins[~constraints.is_self], strict=True))
    floor, rail = column["floor"], column["handrail"]
    assert (names.index(pad_name(robot.surfaces, "right_foot")), floor) not in pairs
    ankle = robot.model.parents[robot.surface_joints["right_foot"]]
    sunk = [i for i in np.flatnonzero(constraints.joint == ankle)]
    assert sunk and all(pairs[(i, floor)] == pytest.approx(-0.002) for i in sunk)
    wrist = robot.model.parents[robot.surface_joints["right_hand"]]
    assert all((i, rail) not in pairs for i in np.flatnonzero(constraints.joint == wrist))
    elsewhere = names.index(pad_name(robot.surfaces, "left_foot"))
    assert pairs[(elsewhere, floor)] == pytest.approx(0.001)
    legacy = CollisionConstraints(robot, scene, [foot, hand], 0.001)
    legacy_pairs = set(legacy.env_pairs)
    assert all((i, floor) not in legacy_pairs for i in sunk)
    assert np.all(legacy.margins == 0.001)
