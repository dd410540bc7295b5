"""MuJoCo model from the same URDF: masses, COM, surface frames, state round trips."""

from __future__ import annotations

import mujoco
import numpy as np
import pinocchio as pin
import pytest

from mc_gym.exceptions import InvalidConfigurationError
from mc_gym.robots import load_robot
from mc_gym.scenes import load_scene
from mc_gym.sim import MujocoSim


@pytest.fixture(scope="module", params=["g1", "talos"])
def sim(request: pytest.FixtureRequest) -> MujocoSim:
    return MujocoSim(load_robot(request.param))


def _random_configuration(robot, rng: np.random.Generator) -> np.ndarray:
    low = np.maximum(robot.model.lowerPositionLimit, -np.pi)
    high = np.minimum(robot.model.upperPositionLimit, np.pi)
    q = pin.randomConfiguration(robot.model, low, high)
    q[:3] = rng.uniform(-1, 1, 3)
    return q


def test_total_mass_matches(sim: MujocoSim) -> None:
    """MuJoCo's robot bodies weigh what pinocchio's model weighs (1e-6 kg)."""
    assert sim.model.body_mass.sum() == pytest.approx(sim.robot.mass, abs=1e-6)


def test_com_and_surface_frames_match(sim: MujocoSim) -> None:
    """At random configurations, COM and every robot surface frame agree to 1e-4 m."""
    robot = sim.robot
    data = robot.model.createData()
    rng = np.random.default_rng(0)
    for _ in range(5):
        q = _random_configuration(robot, rng)
        sim.set_configuration(q)
        pin.framesForwardKinematics(robot.model, data, q)
        assert np.allclose(sim.com(), robot.com(q), atol=1e-4)
        for name in robot.surfaces:
            position, rotation = sim.surface_pose(name)
            placement = robot.surface_placement(data, name)
            assert np.allclose(position, placement.translation, atol=1e-4), name
            assert np.allclose(rotation, placement.rotation, atol=1e-4), name


def test_a_rolling_pad_is_a_sphere_touching_at_its_centre(sim: MujocoSim) -> None:
    """A knee's and a forearm's pad (``rolling``) is a MuJoCo sphere whose lowest point,
    seen along the surface's normal, is the surface frame's origin (the point contact),
    and which stays under the polygon; a sole's pad is a box."""
    robot = sim.robot
    data = robot.model.createData()
    q = _random_configuration(robot, np.random.default_rng(1))
    sim.set_configuration(q)
    pin.framesForwardKinematics(robot.model, data, q)
    for name in ("left_knee", "right_forearm"):
        geom = sim.model.geom(f"pad_{name}")
        assert geom.type[0] == mujoco.mjtGeom.mjGEOM_SPHERE
        placement = robot.surface_placement(data, name)
        radius = float(geom.size[0])
        lowest = sim.data.geom(f"pad_{name}").xpos + radius * placement.rotation[:, 2]
        np.testing.assert_allclose(lowest, placement.translation, atol=1e-6)
        half = 0.5 * np.ptp(robot.surfaces[name].local_polygon(), axis=0)
        assert radius <= half.min() + 1e-12
    assert sim.model.geom("pad_left_foot").type[0] == mujoco.mjtGeom.mjGEOM_BOX


def test_configuration_and_velocity_round_trip(sim: MujocoSim) -> None:
    """set/get of q and v in pinocchio's conventions are inverse; the base twist is local."""
    robot = sim.robot
    q = _random_configuration(robot, np.random.default_rng(1))
    sim.set_configuration(q)
    assert np.allclose(sim.configuration(), q, atol=1e-12)
    v = np.random.default_rng(2).normal(size=robot.model.nv)
    sim.set_velocity(v)
    assert np.allclose(sim.velocity(), v, atol=1e-12)
    # MuJoCo's free-joint linear velocity is the world-frame velocity of the base origin.
    rotation = pin.Quaternion(q[6], q[3], q[4], q[5]).matrix()
    assert np.allclose(sim.data.qvel[:3], rotation @ v[:3])


def test_bad_configurations_are_refused(sim: MujocoSim) -> None:
    """Wrong size, NaN, non-unit quaternion: InvalidConfigurationError naming the problem."""
    nq = sim.robot.model.nq
    with pytest.raises(InvalidConfigurationError) as error:
        sim.set_configuration(np.zeros(nq - 1))
    assert str(error.value) == f"q must have shape ({nq},) for {sim.robot.name}, got ({nq - 1},)"
    q = sim.robot.q_home
    q[9] = np.nan
    with pytest.raises(InvalidConfigurationError) as error:
        sim.set_configuration(q)
    assert str(error.value) == "q must be finite, got nan at index 9"
    q = sim.robot.q_home
    q[3:7] = [0, 0, 0, 2]
    with pytest.raises(
        InvalidConfigurationError, match=r"unit quaternion \(x y z w\), got norm 2.000000"
    ):
        sim.set_configuration(q)


def test_torques_beyond_limits_are_refused(sim: MujocoSim) -> None:
    """step() never clamps: a torque over the effort limit raises; zero torque steps."""
    n = len(sim.robot.joint_names)
    sim.set_configuration(sim.robot.q_home)
    sim.step(np.zeros(n))
    tau = np.zeros(n)
    tau[0] = 1e4
    with pytest.raises(InvalidConfigurationError, match=r"beyond its limit"):
        sim.step(tau)


def test_render_is_not_blank(sim: MujocoSim) -> None:
    """A headless picture of the robot has the requested size and varied pixels."""
    sim.set_configuration(sim.robot.q_home)
    picture = sim.render(96, 72)
    assert picture.shape == (72, 96, 3) and picture.dtype == np.uint8
    assert picture.std() > 10


def test_video_writer_writes_every_frame(sim: MujocoSim, tmp_path) -> None:
    """A short MP4 of rendered frames reads back with the same frame count and size."""
    import imageio.v2 as imageio

    from mc_gym.sim import VideoWriter

    path = tmp_path / "clip.mp4"
    with VideoWriter(path, fps=10) as video:
        for _ in range(5):
            sim.step(np.zeros(len(sim.robot.joint_names)), steps=5)
            video.append(sim.render(64, 48))
    reader = imageio.get_reader(str(path), format="FFMPEG")
    assert reader.count_frames() == 5  # (len() of this reader is inf: no list())
    assert reader.get_data(0).shape == (48, 64, 3)


def _body_contacts(sim: MujocoSim, body: str) -> set[str]:
    """Names of the geoms in contact with a body's geoms (after ``mj_forward``)."""
    model, data = sim.model, sim.data
    own = model.body(body).id
    touched = set()
    for contact in data.contact[: data.ncon]:
        bodies = model.geom_bodyid[[contact.geom1, contact.geom2]]
        if own in bodies:
            other = contact.geom2 if bodies[0] == own else contact.geom1
            touched.add(model.geom(other).name)
    return touched


def test_a_grippers_wrist_passes_through_the_bars_it_grasps_only() -> None:
    """As in the planner's collision model, the link before a gripper's (its wrist,
    whose hull reaches past the palm) makes no MuJoCo contact with a graspable bar,
    while it still collides with the ladder's rails, and the hand with the bar."""
    scene = load_scene("ladder", seed=0)
    robot = load_robot(scene.robot)
    sim = MujocoSim(robot, scene)
    wrist, hand = "right_wrist_pitch_link", "right_wrist_yaw_link"
    for target, wrist_touches in (
        (scene.surfaces["rung_3"].center, False),
        (next(b for b in scene.obstacles if b.name == "rail_right").center, True),
    ):
        q = scene.q_start.copy()
        sim.set_configuration(q)
        q[:3] += target - sim.data.body(wrist).xpos
        sim.set_configuration(q)
        touched = _body_contacts(sim, wrist)
        bar = "surface_rung_3" if not wrist_touches else "obstacle_rail_right"
        assert (bar in touched) is wrist_touches, touched
    q = scene.q_start.copy()
    sim.set_configuration(q)
    q[:3] += scene.surfaces["rung_3"].center - sim.data.body(hand).xpos
    sim.set_configuration(q)
    assert "surface_rung_3" in _body_contacts(sim, hand)


@pytest.mark.parametrize("robot_name", ["g1", "talos"])
def test_no_link_pushes_another_from_rest(robot_name: str) -> None:
    """Links whose meshes overlap at the start (Talos' base and thighs, 8 cm deep)
    are excluded from contact: lifted into the air at the walk's start with no torque,
    the robot's joints barely accelerate (before: 3 400 rad/s² on Talos' hips, the
    start of every Talos execution a kick), as pinocchio's forward dynamics have it."""
    scene = load_scene("walk", seed=0, robot=robot_name)
    robot = load_robot(robot_name)
    sim = MujocoSim(robot, scene)
    assert sim._overlapping_links(scene.q_start) == []
    lifted = scene.q_start.copy()
    lifted[2] += 2.0
    sim.set_configuration(lifted)
    mujoco.mj_forward(sim.model, sim.data)
    expected = pin.aba(
        robot.model,
        robot.model.createData(),
        lifted,
        np.zeros(robot.model.nv),
        np.zeros(robot.model.nv),
    )
    assert np.abs(sim.data.qacc[6:]).max() < 1.0
    assert np.abs(expected[6:]).max() < 1.0


# Cargo bay seed 7 at 704721a, step 14 (the left hand onto panel_1), where the hand
# stopped: the palm's centre 1.4 mm over the panel, MuJoCo's contacts the wrist's.
_PROPPED_PALM = np.array(
    """
    0.508252 0.00625 0.403665 -0.169616 0.658688 0.03668 0.73213 -1.128809
    -0.355944 0.27502 2.150324 -0.801397 0.025912 -2.499329 -0.047433 -0.502042
    1.936936 -0.862732 -0.147054 -0.223826 -0.272416 0.448587 -0.672103 -0.087496
    1.277127 -0.411072 -0.636165 0.671671 1.339804 0.183003 -0.352522 -0.062043
    1.206596 0.00403 -0.005086 -0.020766
    """.split(),
    dtype=float,
)


def test_a_palm_lands_on_its_wrist() -> None:
    """G1's wrist pitch link reaches 4.6 mm past the palm's face: put on a panel, the
    palm rests on the wrist's end cap, and the hand's surface force is the wrist's (the
    rubber hand itself touches nothing); the foot's is its own link's, and the seat (on
    the base, with no link before it) has none."""
    scene = load_scene("cargo_bay", seed=7)
    robot = load_robot(scene.robot)
    sim = MujocoSim(robot, scene)
    sim.set_configuration(_PROPPED_PALM)
    mujoco.mj_forward(sim.model, sim.data)
    touching = {robot.model.names[joint] for joint, _, _ in sim.scene_contacts()}
    assert touching == {"left_wrist_pitch_joint", "right_ankle_roll_joint"}
    normal = scene.surfaces["panel_1"].normal
    forces = {name: float(force @ normal) for name, force in sim.surface_forces().items()}
    assert forces["left_hand"] > 16.0  # the FSM's touchdown: 0.05 m g
    assert forces["right_foot"] > 16.0 and forces["seat"] == forces["left_knee"] == 0.0


def test_a_loaded_sole_holds_on_a_tilted_slab() -> None:
    """With the simulation's contact settings, a sole-sized box of 16 kg (half G1's
    weight) on a slab tilted 15° (tangential over normal 0.27, μ 0.8) creeps less than
    0.2 mm/s: MuJoCo's soft friction cannot account for the executions' slides of 1 cm/s."""
    opt = MujocoSim(load_robot("g1"), load_scene("tilted_spiral", seed=0)).model.opt
    cone = "elliptic" if opt.cone == mujoco.mjtCone.mjCONE_ELLIPTIC else "pyramidal"
    geom = 'friction="0.8 0.005 0.0001"'
    xml = f"""
    <mujoco>
      <option timestep="{opt.timestep}" cone="{cone}" impratio="{opt.impratio}"
              noslip_iterations="{opt.noslip_iterations}"/>
      <worldbody>
        <body euler="0 15 0"><geom type="box" size="1 1 0.05" pos="0 0 -0.05" {geom}/></body>
        <body name="sole" pos="0 0 0.002" euler="0 15 0"><freejoint/>
          <geom type="box" size="0.1 0.0377 0.001" mass="16" {geom}/></body>
      </worldbody>
    </mujoco>"""
    model = mujoco.MjModel.from_xml_string(xml)
    data = mujoco.MjData(model)
    mujoco.mj_step(model, data, nstep=int(1.0 / opt.timestep))  # settle
    start = data.body("sole").xpos.copy()
    mujoco.mj_step(model, data, nstep=int(5.0 / opt.timestep))
    assert np.linalg.norm(data.body("sole").xpos - start) / 5.0 < 2e-4
