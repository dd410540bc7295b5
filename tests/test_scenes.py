"""The scenario library: every scene loads, its start makes its contacts, in equilibrium."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest
import yaml

from mc_gym.contact import ContactPatch, in_static_equilibrium
from mc_gym.exceptions import SceneError
from mc_gym.robots import Robot, load_robot
from mc_gym.scenes import Scene, list_scenes, load_scene

SCENES = [
    "car_ingress",
    "cargo_bay",
    "crawl",
    "ladder",
    "stairs",
    "stepping_stones",
    "tilted_spiral",
    "walk",
    "wall_standup",
]


def test_the_nine_scenarios_are_listed() -> None:
    """list_scenes() names the nine scenarios of the design."""
    assert list_scenes() == SCENES


def _start_patches(robot: Robot, scene: Scene, inside: bool = True) -> list[ContactPatch]:
    """The start contacts' world polygons from pinocchio, each checked on its surface's
    plane (mm) and, with ``inside``, within its polygon."""
    data = robot.model.createData()
    pin.framesForwardKinematics(robot.model, data, scene.q_start)
    patches = []
    for contact in scene.start:
        surface = scene.surfaces[contact.env_surface]
        vertices = robot.surface_vertices(data, contact.robot_surface)
        offsets = (vertices - surface.center) @ surface.normal
        assert np.abs(offsets).max() < 5e-3
        assert surface.contains(vertices) or not inside
        bilateral = robot.surfaces[contact.robot_surface].bilateral and surface.graspable
        on_plane = vertices - np.outer(offsets, surface.normal)
        patches.append(ContactPatch(on_plane, surface.normal, surface.mu, bilateral))
    return patches


@pytest.mark.parametrize("seed", [0, 1, 7])
@pytest.mark.parametrize("name", SCENES)
def test_start_makes_its_contacts_in_static_equilibrium(name: str, seed: int) -> None:
    """q_start puts each start robot polygon on its surface (mm) and the COM is supported.

    The check is independent of the loader: world polygons from pinocchio, the
    plane distance of every vertex, and an LP for static equilibrium.
    """
    scene = load_scene(name, seed=seed)
    robot = load_robot(scene.robot)
    assert in_static_equilibrium(_start_patches(robot, scene), robot.com(scene.q_start))
    for contact in scene.start:
        assert (contact.robot_surface, contact.env_surface) in scene.allowed_pairs
    assert not scene.goal_reached(scene.start, scene.q_start)
    lo, hi = robot.model.lowerPositionLimit[7:], robot.model.upperPositionLimit[7:]
    assert np.all((scene.q_start[7:] >= lo - 1e-9) & (scene.q_start[7:] <= hi + 1e-9))


# Their files' unsupported_robots: no floor sit for Talos, no grasp onto a rung from
# above, a car of G1's size, no all_fours start on the rolling pads.
TALOS_REFUSED = {"wall_standup", "ladder", "car_ingress", "crawl"}


@pytest.mark.parametrize("name", SCENES)
def test_every_scenario_loads_for_talos_or_refuses_it(name: str) -> None:
    """Each scenario loads for Talos (start contacts on their surfaces, the COM
    supported), except those whose file refuses Talos, with a SceneError that says
    why."""
    if name in TALOS_REFUSED:
        with pytest.raises(SceneError) as error:
            load_scene(name, seed=0, robot="talos")
        assert f"unsupported_robots.talos: {name} is not available for talos: " in str(error.value)
        return
    for seed in (0, 1):
        scene = load_scene(name, seed=seed, robot="talos")
        robot = load_robot("talos")
        assert scene.robot == "talos" and scene.q_start.shape == (robot.model.nq,)
        patches = _start_patches(robot, scene, inside=False)
        assert in_static_equilibrium(patches, robot.com(scene.q_start))


@pytest.mark.parametrize("name", SCENES)
def test_surfaces_are_well_formed(name: str) -> None:
    """Unit normals, counter-clockwise vertices about them, goal surfaces that exist."""
    scene = load_scene(name, seed=3)
    for surface in scene.surfaces.values():
        assert np.isclose(np.linalg.norm(surface.normal), 1.0)
        v = surface.vertices
        turns = (
            np.cross(np.roll(v, -1, 0) - v, np.roll(v, -2, 0) - np.roll(v, -1, 0)) @ surface.normal
        )
        assert np.all(turns > 0)
    assert set(scene.goal.surfaces) <= set(scene.surfaces)
    assert scene.allowed_pairs


def test_seeds_draw_different_scenes_reproducibly() -> None:
    """The same seed gives the same stairs; another seed other rises."""

    def rises(seed: int) -> list[float]:
        scene = load_scene("stairs", seed=seed)
        return [s.center[2] for n, s in sorted(scene.surfaces.items()) if n.startswith("step_")]

    assert rises(4) == rises(4)
    assert rises(4) != rises(5)


def test_parameters_override_and_unknown_ones_are_refused() -> None:
    """Scenario parameters are keyword arguments; a misspelt one is a SceneError."""
    assert len([n for n in load_scene("ladder", rungs=4).surfaces if n.startswith("rung_")]) == 4
    with pytest.raises(
        SceneError,
        match=r"parameters.rungz: unknown field; did you mean 'rungs'\? \(accepted: distance",
    ):
        load_scene("ladder", rungz=4)


def _write(tmp_path: Path, scene: dict) -> Path:
    path = tmp_path / "scene.yaml"
    path.write_text(yaml.safe_dump(scene))
    return path


def _valid_scene() -> dict:
    return {
        "name": "mine",
        "robot": "g1",
        "surfaces": [
            {
                "name": "floor",
                "polygon": [[-1, -1, 0], [2, -1, 0], [2, 1, 0], [-1, 1, 0]],
                "tags": ["walkable"],
            },
            {
                "name": "block",
                "box": {"center": [1.0, 0.0, 0.1], "size": [0.4, 0.6, 0.1]},
                "tags": ["walkable"],
            },
        ],
        "start": {
            "posture": "stand",
            "contacts": [
                {"robot": "left_foot", "env": "floor", "position": [0.0, 0.1]},
                {"robot": "right_foot", "env": "floor"},
            ],
        },
        "goal": {"robot_surfaces": ["left_foot", "right_foot"], "surfaces": ["block"]},
        "allowed_pairs": [{"robot": ["left_foot", "right_foot"], "tags": ["walkable"]}],
    }


def test_a_user_scene_file_loads(tmp_path: Path) -> None:
    """A hand-written scene file in the documented format loads like a built-in one."""
    scene = load_scene(_write(tmp_path, _valid_scene()))
    assert scene.name == "mine"
    assert ("left_foot", "block") in scene.allowed_pairs
    assert scene.start.robot_surfaces == ("left_foot", "right_foot")


@pytest.mark.parametrize(
    ("edit", "message"),
    [
        (lambda s: s.pop("goal"), "goal: missing field"),
        (
            lambda s: s["surfaces"][0].update(
                polygon=[[0, 0, 0], [2, 0, 0], [1, 0.2, 0], [2, 2, 0], [0, 2, 0]]
            ),
            "surfaces[0] (floor): ContactPatch.vertices must form a strictly convex polygon, "
            "the turn at vertex 2 goes the wrong way",
        ),
        (
            lambda s: s["surfaces"][0].update(
                polygon=[[-1, -1, 0], [2, -1, 0], [2, 1, 0.2], [-1, 1, 0]]
            ),
            # the normal is the best fit of the winding (Newell), so every vertex is off it
            "surfaces[0] (floor): ContactPatch.vertices must be coplanar in the plane orthogonal "
            "to the normal, vertex 0 is +0.049910 m off it",
        ),
        (
            lambda s: s["allowed_pairs"][0].update(robot=["left_foot", "tail"]),
            "allowed_pairs[0].robot[1]: unknown robot surface 'tail' (accepted: left_foot, "
            "left_foot_arch, left_forearm, left_hand, left_knee, right_foot, right_foot_arch, "
            "right_forearm, right_hand, right_knee, seat)",
        ),
        (
            lambda s: s["start"]["contacts"][1].update(env="lava"),
            "start.contacts[1].env: unknown surface 'lava' (accepted: block, floor)",
        ),
        (
            lambda s: s["surfaces"][1]["box"].pop("size"),
            "surfaces[1] (block).box.size: missing field",
        ),
    ],
)
def test_bad_scene_files(tmp_path: Path, edit, message: str) -> None:
    """Each malformed scene file raises a SceneError naming the file, the field and the value."""
    scene = _valid_scene()
    edit(scene)
    path = _write(tmp_path, scene)
    with pytest.raises(SceneError) as error:
        load_scene(path)
    assert str(error.value) == f"{path}: {message}"


def test_unknown_scene_name() -> None:
    """An unknown scenario name lists the available ones."""
    with pytest.raises(
        SceneError, match=r"^unknown scene 'moon' \(accepted: car_ingress, cargo_bay"
    ):
        load_scene("moon")


@pytest.mark.parametrize("name", SCENES)
def test_each_scene_renders(name: str) -> None:
    """The overview picture of every scenario, robot at its start, is not blank."""
    from mc_gym.sim import MujocoSim

    scene = load_scene(name)
    sim = MujocoSim(load_robot(scene.robot), scene)
    picture = sim.render(96, 72, camera=sim.overview_camera())
    sim.close()
    assert picture.std() > 10


def test_stairs_carry_a_guide_path() -> None:
    """Milestones (§3.1): the standing posture above each step, climbing, then on top."""
    scene = load_scene("stairs", seed=2)
    steps = [n for n in scene.surfaces if n.startswith("step_")]
    assert len(scene.milestones) == len(steps) + 1
    heights = [q[2] for q in scene.milestones]
    assert heights == sorted(heights) and heights[-1] > scene.q_start[2]
    robot = load_robot(scene.robot)
    assert all(np.allclose(q[7:], robot.postures["stand"][7:]) for q in scene.milestones)


def test_the_spiral_carries_a_guide_path_along_its_turn() -> None:
    """Milestones (§3.1): standing over each step, facing along the spiral (the step's
    own yaw), climbing, then on the landing."""
    from mc_gym.scenes.base_heading import base_heading

    scene = load_scene("tilted_spiral", seed=4)
    robot = load_robot(scene.robot)
    steps = [n for n in scene.surfaces if n.startswith("step_")]
    assert len(scene.milestones) == len(steps) + 1
    assert all(np.allclose(q[7:], robot.postures["stand"][7:]) for q in scene.milestones)
    for name, q in zip([*steps, "landing"], scene.milestones, strict=True):
        surface = scene.surfaces[name]
        assert np.linalg.norm(robot.com(q)[:2] - surface.center[:2]) < 0.08, name
        heading = base_heading(pin.Quaternion(q[6], q[3], q[4], q[5]).matrix())
        step_yaw = np.arctan2(surface.rotation[1, 0], surface.rotation[0, 0])
        assert abs(np.angle(np.exp(1j * (heading - step_yaw)))) < 0.3, name
    heights = [q[2] for q in scene.milestones]
    assert heights == sorted(heights)


def test_the_crawl_carries_a_guide_path_to_the_goal() -> None:
    """Milestones (§3.1): the start posture moved ahead under the table, at most 0.3 m
    apart, the last one's COM at the goal's."""
    scene = load_scene("crawl", seed=2)
    robot = load_robot(scene.robot)
    coms = [robot.com(q)[:2] for q in [scene.q_start, *scene.milestones]]
    gaps = np.diff(np.array(coms)[:, 0])
    assert np.all(gaps > 0.0) and np.all(gaps <= 0.3 + 1e-9)
    assert np.linalg.norm(coms[-1] - scene.goal.com_center) < 0.05
    assert all(np.allclose(q[7:], robot.postures["all_fours"][7:]) for q in scene.milestones)


def test_the_crawl_starts_facing_the_table() -> None:
    """On all fours the base is pitched past vertical on G1: the start still faces +x,
    the table's way, its hands or forearms ahead of its knees."""
    scene = load_scene("crawl", seed=1)
    robot = load_robot(scene.robot)
    data = robot.model.createData()
    pin.framesForwardKinematics(robot.model, data, scene.q_start)
    x = {
        c.robot_surface: robot.surface_placement(data, c.robot_surface).translation[0]
        for c in scene.start
    }
    knees = max(x[n] for n in x if n.endswith("_knee"))
    arms = min(x[n] for n in x if not n.endswith("_knee"))
    assert arms > knees + 0.1


def test_base_heading_of_pitched_and_turned_bases() -> None:
    """Standing, the heading is the forward axis's yaw; pitched forward past vertical
    (104°), it stays the way the body leans, not the reverse."""
    from mc_gym.scenes.base_heading import base_heading

    for yaw in (0.0, 1.0, -2.5):
        turn = pin.rpy.rpyToMatrix(0.0, 0.0, yaw)
        for pitch in (0.0, 0.5, 1.81, 2.2):
            heading = base_heading(turn @ pin.rpy.rpyToMatrix(0.0, pitch, 0.0))
            assert np.isclose(np.cos(heading - yaw), 1.0), (yaw, pitch, heading)


def test_cargo_bay_carries_a_crouched_guide_path() -> None:
    """Milestones (§3.1) crouched under the ceiling, before the entry and over each
    panel, for G1 and Talos (each has a ``crouch`` posture)."""
    for robot_name in ("g1", "talos"):
        scene = load_scene("cargo_bay", seed=3, robot=robot_name)
        robot = load_robot(robot_name)
        panels = [n for n in scene.surfaces if n.startswith("panel_")]
        assert len(scene.milestones) == len(panels) + 1
        assert all(np.allclose(q[7:], robot.postures["crouch"][7:]) for q in scene.milestones)
        xs = [q[0] for q in scene.milestones]
        assert xs == sorted(xs)
    ceiling = next(o for o in scene.obstacles if o.name == "ceiling")
    g1 = load_robot("g1")
    data = g1.model.createData()
    for q in load_scene("cargo_bay", seed=3).milestones:
        pin.framesForwardKinematics(g1.model, data, q)
        top = max(data.oMf[i].translation[2] for i in range(g1.model.nframes))
        assert top < ceiling.center[2] - ceiling.half_extents[2]
