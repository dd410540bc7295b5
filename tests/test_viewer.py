"""The 3-D viewer: robot meshes, stance statics, recordings, and the page in Chromium."""

from __future__ import annotations

import shutil
import subprocess
import threading
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

from mc_gym.exceptions import McGymError
from mc_gym.planning import Plan
from mc_gym.robots import load_robot
from mc_gym.scenes import load_scene
from mc_gym.sim.execution_recording import ExecutionRecorder, ExecutionRecording
from mc_gym.viewer import mesh_poses, robot_meshes, stance_statics


@pytest.fixture(scope="module")
def walk():  # type: ignore[no-untyped-def]
    scene = load_scene("walk", seed=0)
    return load_robot(scene.robot), scene


def test_robot_meshes_sit_where_mujoco_has_their_links(walk) -> None:  # type: ignore[no-untyped-def]
    """Every visual mesh of G1's URDF is loaded (its origins are identities), and each
    mesh's world pose is its link's body pose in MuJoCo, built from the same URDF."""
    from mc_gym.sim import MujocoSim

    robot, scene = walk
    meshes = robot_meshes(robot)
    assert len(meshes) == 35 and all(len(m.faces) > 10 for m in meshes)
    q = scene.q_start.copy()
    q[7:] += 0.3 * np.sin(np.arange(len(q) - 7))  # a posture off the start's
    q[7:] = np.clip(q[7:], robot.model.lowerPositionLimit[7:], robot.model.upperPositionLimit[7:])
    sim = MujocoSim(robot, scene)
    sim.set_configuration(q)
    for mesh, (position, wxyz) in zip(meshes, mesh_poses(robot, meshes, q), strict=True):
        assert mesh.origin.isIdentity()
        body = sim.model.body(robot.model.frames[mesh.frame].name).id
        np.testing.assert_allclose(position, sim.data.xpos[body], atol=1e-9)
        rotation = pin.Quaternion(wxyz[0], *wxyz[1:]).toRotationMatrix()
        np.testing.assert_allclose(rotation, sim.data.xmat[body].reshape(3, 3), atol=1e-9)
    sim.close()


def test_stance_statics_hold_the_weight(walk) -> None:  # type: ignore[no-untyped-def]
    """On two feet at the start, the contact forces sum to the weight and their moments
    about the COM cancel; the COM lies in the static-equilibrium polygon."""
    robot, scene = walk
    statics = stance_statics(robot, scene, scene.start, scene.q_start)
    assert statics.balanced and set(statics.forces) == {"left_foot", "right_foot"}
    total = sum(force for _, force in statics.forces.values())
    np.testing.assert_allclose(total, [0, 0, robot.mass * 9.81], atol=1e-3 * robot.mass)
    moment = sum(np.cross(p - statics.com, f) for p, f in statics.forces.values())
    # Forces act at the vertices; the arrows start at each polygon's centroid.
    assert abs(moment[2]) < 1.0
    polygon = statics.support
    assert polygon is not None and len(polygon) >= 3
    edges = np.roll(polygon, -1, axis=0) - polygon
    to_com = statics.com[:2] - polygon
    assert np.all(edges[:, 0] * to_com[:, 1] - edges[:, 1] * to_com[:, 0] > 0)  # CCW inside


class _Sim:
    """A stand-in for MujocoSim with the two reads a recorder makes."""

    def __init__(self, q: np.ndarray) -> None:
        self.q = q

    def configuration(self) -> np.ndarray:
        return self.q.copy()

    def surface_forces(self) -> dict[str, np.ndarray]:
        return {"left_foot": np.array([0.0, 0.0, 100.0]), "right_foot": np.zeros(3)}


def test_recorder_samples_at_its_rate_and_round_trips(tmp_path: Path) -> None:
    """A recorder at 25 Hz over 1 s of 2 ms ticks keeps the first tick and then one
    frame per 0.04 s grid point; saved and loaded, the recording is the same."""
    recorder = ExecutionRecorder(25.0)
    sim = _Sim(np.arange(36.0))
    for tick in range(1, 501):
        recorder(sim, tick * 0.002)
    recording = recorder.recording()
    np.testing.assert_allclose(recording.t, [0.002, *np.arange(1, 26) * 0.04], atol=1e-9)
    loaded = ExecutionRecording.load(recording.save(tmp_path / "run.npz"))
    np.testing.assert_array_equal(loaded.q, recording.q)
    assert loaded.force_names == ("left_foot", "right_foot")
    assert loaded.forces[3, 0, 2] == 100.0


def test_recording_shapes_are_checked() -> None:
    """A recording whose forces do not match its frames names the shapes."""
    with pytest.raises(McGymError, match=r"a recording needs \(F, S, 3\) forces, F = 2, S = 1"):
        ExecutionRecording(np.array([0.0, 0.1]), np.zeros((2, 36)), ("seat",), np.zeros((2, 3)))


def test_viewer_page_draws_the_scene_in_chromium(walk, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    """`PlanViewer` serves a page that headless Chromium draws with WebGL: the floor,
    the robot in its neutral greys, the COM and its line (not a blank or error page)."""
    chromium = shutil.which("chromium")
    if chromium is None:
        pytest.skip("Debian's chromium is missing: make system-deps (as root) installs it")
    from mc_gym.viewer import PlanViewer

    _, scene = walk
    plan = Plan("walk", 0, "g1", [scene.start], [scene.q_start])
    viewer = PlanViewer(plan, port=0)  # a free port
    server = threading.Thread(target=viewer.serve_forever, daemon=True)
    server.start()
    try:
        # The scene reaches the page over a websocket in real time, while Chromium's
        # budget is virtual time: on a loaded machine the first screenshot can predate
        # the last messages (the COM's), so up to three are taken, each budget longer.
        for attempt, budget in enumerate((10_000, 20_000, 40_000)):
            shot = tmp_path / f"page{attempt}.png"
            subprocess.run(
                [chromium, "--headless=new", "--no-sandbox", "--use-angle=swiftshader",
                 "--enable-unsafe-swiftshader", "--window-size=1024,700",
                 f"--virtual-time-budget={budget}", f"--screenshot={shot}", viewer.url],
                check=True, capture_output=True, timeout=240, cwd=tmp_path,
            )  # fmt: skip
            drawn, floor, robot_grey, com = _page_parts(shot)
            if com.sum() > 20:
                break
    finally:
        viewer.server.stop()
    assert drawn.mean() > 0.2
    assert floor.mean() > 0.1
    assert robot_grey.sum() > 1000
    assert com.sum() > 20


def _page_parts(shot: Path) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Masks of a screenshot's centre: anything drawn, the floor, the robot's greys and
    the COM's magenta."""
    import matplotlib.pyplot as plt

    picture = (plt.imread(shot)[..., :3] * 255).astype(int)
    centre = picture[150:650, 300:700]  # clear of the GUI panel and the notices
    r, g, b = centre[..., 0], centre[..., 1], centre[..., 2]
    drawn = np.abs(centre - 255).max(axis=-1) > 30  # the page's background is white
    floor = b - r > 12  # the surfaces' blue-grey
    robot_grey = (centre.max(axis=-1) - centre.min(axis=-1) <= 8) & (centre.max(axis=-1) < 200)
    com = (r > g + 60) & (b > g + 60)  # COM_RGB, magenta, through the robot
    return drawn, floor, robot_grey, com
