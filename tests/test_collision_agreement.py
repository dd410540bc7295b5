"""The planner's collision model (coal) agrees with MuJoCo's geoms: what IK-and-statics
accepts, the simulator finds free of penetration (issue 18, item 3), and its links keep
the planner's collision margin from the scene (the collision dampers' security distance
and a slack), or no less than they had at the transition's start."""

from __future__ import annotations

import itertools

import mujoco
import numpy as np
import pytest

from mc_gym.planning import IKStaticsConfig
from mc_gym.planning.collision_constraints import HOLD_CREEP, CollisionConstraints
from mc_gym.planning.transition import apply_move, moves
from mc_gym.robots import load_robot
from mc_gym.robots.robot import pad_name
from mc_gym.scenes import list_scenes, load_scene
from mc_gym.sim import MujocoSim
from mc_gym.sim.penetration import penetrations
from mc_gym.stance import AddContact, Contact, ContactKind, Move, RemoveContact

DEPTH = 5e-3  # [m] MuJoCo penetration tolerated, pads against their surfaces excepted
HULLS = 1e-3  # [m] coal's and MuJoCo's convex hulls of a mesh, and the solver's tolerance


def _accepted_transitions(name: str, seed: int, count: int):
    """A random walk of ``count`` moves from the scene's start (adds more often than
    removals, each from the legal ones); the accepted transitions as (move, contacts
    made at the transition configuration, the warm start, q)."""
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
        accepted.append((move, list(made), q, transition.q))
        stance, q = transition.stance, transition.q
    return robot, scene, accepted


def _pairs(
    sim: MujocoSim, constraints: CollisionConstraints, contacts: list[Contact], move: Move
) -> tuple[list, np.ndarray, np.ndarray]:
    """The MuJoCo collision geoms of each pair of bodies the planner keeps apart: two
    links it pairs, and each link with each scene body, but a contact's link and the
    one before it with the contact's surface (their pieces may sink into it); which
    pairs are of a link and the scene; and which have a body an add places (its link
    and the one before it)."""
    model = sim.model
    solid = (model.geom_contype != 0) | (model.geom_conaffinity != 0)

    def body(piece: int) -> int:  # a pad is a named geom; a hull ``<link>_<k>``
        name = constraints.robot_bodies[piece].name
        geom = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, name)
        if geom >= 0:
            return int(model.geom_bodyid[geom])
        return model.body(name.rsplit("_", 1)[0]).id

    links = {body(a) for a in range(len(constraints.robot_bodies))}
    pairs = {tuple(sorted((body(a), body(b)))) for a, b in constraints.self_pairs}
    scenery = {model.body(f"surface_{name}").id for name in sim.scene.surfaces}

    def limb(surface: str) -> set[int]:  # the link of a robot surface and its parent
        pad = mujoco.mj_name2id(
            model, mujoco.mjtObj.mjOBJ_GEOM, pad_name(sim.robot.surfaces, surface)
        )
        link = int(model.geom_bodyid[pad])
        return {link, int(model.body_parentid[link])}

    exempt = {
        (link, model.body(f"surface_{c.env_surface}").id)
        for c in contacts
        for link in limb(c.robot_surface)
    }
    placed = limb(move.robot_surface) if isinstance(move, AddContact) else set()
    scene_pairs = {(a, b) for a in links for b in scenery if (a, b) not in exempt}
    geoms = {b: np.flatnonzero(solid & (model.geom_bodyid == b)) for b in links | scenery}
    ordered = sorted(pairs) + sorted(scene_pairs)
    with_scene = np.arange(len(ordered)) >= len(pairs)
    moving = np.array([a in placed or b in placed for a, b in ordered])
    return [(geoms[a], geoms[b]) for a, b in ordered], with_scene, moving


def _distances(sim: MujocoSim, q: np.ndarray, pairs: list) -> np.ndarray:
    """MuJoCo's smallest distance [m] between the geoms of each pair of bodies (up to
    5 cm): an independent computation of the planner's distances."""
    sim.set_configuration(q)
    fromto = np.zeros(6)
    return np.array(
        [
            min(
                mujoco.mj_geomDistance(sim.model, sim.data, int(g), int(h), 0.05, fromto)
                for g, h in itertools.product(first, second)
            )
            for first, second in pairs
        ]
    )


@pytest.mark.parametrize("name", list_scenes())
def test_accepted_transitions_do_not_penetrate_in_mujoco(name: str) -> None:
    """Every transition IK-and-statics accepts along random walks of a scenario has no
    MuJoCo contact deeper than 5 mm but the contacting pads against their surfaces
    (robot-scene and robot-robot), and, measured by MuJoCo, its links keep the planner's
    collision margin (the dampers' security distance and a slack) from the scene, or,
    closer at the warm start, no less than they had there but the creep allowed, and
    the self-collision margin from each other; the body an add places keeps the
    collision margin from the scene and the other links, wherever it was."""
    checked = 0
    config = IKStaticsConfig()
    for seed in (0, 1):
        robot, scene, accepted = _accepted_transitions(name, seed, 8)
        sim = MujocoSim(robot, scene)
        constraints = CollisionConstraints(robot, scene, list(scene.start))
        for move, contacts, q_start, q in accepted:
            found = penetrations(sim, q, contacts, DEPTH)
            assert not found, f"{name} seed {seed}, {move}: {found[:3]}"
            pairs, with_scene, moving = _pairs(sim, constraints, contacts, move)
            before, after = _distances(sim, q_start, pairs), _distances(sim, q, pairs)
            margin = np.where(
                with_scene | moving, config.collision_margin, config.self_collision_margin
            )
            held = np.where(moving, margin, np.maximum(before - HOLD_CREEP, 0.0))
            floor = np.minimum(margin, held) - HULLS
            worst = int(np.argmin(after - floor))
            assert after[worst] >= floor[worst], (
                f"{name} seed {seed}, {move}: pair {worst} at {after[worst]:.4f} m, "
                f"{before[worst]:.4f} m at the warm start"
            )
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
    pieces of its link and of the link before it do, each allowed the sink's depth
    into it whatever the margin; a grasp's wrist stays exempt (as in MuJoCo); without
    it, both links are exempt whole."""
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
    assert sunk and all(pairs[(i, floor)] == pytest.approx(-0.003) for i in sunk)
    wrist = robot.model.parents[robot.surface_joints["right_hand"]]
    assert all((i, rail) not in pairs for i in np.flatnonzero(constraints.joint == wrist))
    elsewhere = names.index(pad_name(robot.surfaces, "left_foot"))
    assert pairs[(elsewhere, floor)] == pytest.approx(0.001)
    legacy = CollisionConstraints(robot, scene, [foot, hand], 0.001)
    legacy_pairs = set(legacy.env_pairs)
    assert all((i, floor) not in legacy_pairs for i in sunk)
    assert np.all(legacy.margins == 0.001)


def test_a_placed_link_keeps_the_margin_from_other_limbs_only() -> None:
    """A contact being placed keeps the collision margin between its links and another
    limb (a sole from the other leg) but only the links' own margin (``self_margin``)
    from the links of its chain: a seat, on the pelvis, from the hip links, which a
    seated G1 has 2 mm from its pelvis (with the margin of 1 cm there, every seat add of
    the car's search failed, the hips kept from flexing)."""
    import pinocchio as pin

    scene = load_scene("car_ingress", seed=0)
    robot = load_robot(scene.robot)
    cfg = IKStaticsConfig()
    margin, own = cfg.collision_margin, cfg.self_collision_margin
    assert own < margin

    def self_margins(free: str) -> tuple[CollisionConstraints, dict[tuple[str, str], float]]:
        contacts = [*scene.start, Contact(free, "seat", None, ContactKind.FREE)]
        constraints = CollisionConstraints(
            robot, scene, contacts, margin, contact_sink=cfg.contact_sink, self_margin=own
        )
        names = [b.name for b in constraints.robot_bodies]
        margins = constraints.margins[constraints.is_self]
        pairs = zip(constraints.self_pairs, margins, strict=True)
        return constraints, {frozenset((names[a], names[b])): m for (a, b), m in pairs}

    seat, seated = self_margins("seat")
    hip = frozenset(("pelvis_contour_link_0", "left_hip_roll_link_0"))
    assert seated[hip] == own
    sitting = robot.postures["sit"].copy()
    sitting[2] += 3.0  # clear of the car
    data = robot.model.createData()
    pin.forwardKinematics(robot.model, data, sitting)
    near = seat.witnesses(data)
    names = [b.name for b in seat.robot_bodies]
    rows = {
        frozenset((names[seat.first[r]], names[seat.second[r]])): d
        for r, d in zip(near.pair, near.distance, strict=True)
    }
    assert 0.0 < rows[hip] < margin
    _, foot = self_margins("right_foot")
    assert foot[frozenset(("right_ankle_roll_link_0", "left_ankle_roll_link_0"))] == margin
    assert foot[frozenset(("right_ankle_roll_link_0", "pelvis_contour_link_0"))] == own
