"""``mc-gym view``: a plan (and a recorded execution) in a 3-D viewer in the browser.

Built on viser: the scene's surfaces and obstacles, the robot's visual meshes, a
slider over the plan's stances (contacts highlighted, contact forces as arrows, the COM
and the static-equilibrium polygon of the stance, :func:`stance_statics`) and, with a
recording (:class:`~mc_gym.sim.execution_recording.ExecutionRecording`), its replay
with play/pause and a time slider (the measured contact forces as arrows).
"""

from __future__ import annotations

import threading
import time
from typing import Any

import numpy as np
import pinocchio as pin

from mc_gym.exceptions import McGymError
from mc_gym.planning import AddContact, Plan, RemoveContact
from mc_gym.sim.execution_recording import ExecutionRecording
from mc_gym.viewer.robot_meshes import mesh_poses, robot_meshes
from mc_gym.viewer.stance_statics import StanceStatics, stance_statics

__all__ = ["CONTACT_RGB", "PlanViewer"]

CONTACT_RGB = (40, 200, 80)  # contacts of the stance shown
FORCE_RGB = (220, 40, 40)
COM_RGB = (200, 30, 200)
SUPPORT_RGB = (30, 90, 230)
_SURFACE_RGB = (158, 168, 184)
_GRASPABLE_RGB = (217, 140, 51)
_OBSTACLE_RGB = (140, 115, 97)
_FORCE_LENGTH = 1.0  # [m] of an arrow carrying the robot's whole weight
_LIFT = 0.004  # [m] highlights float this far off their surface
_ROBOT_OPACITY = 0.6  # the COM and the forces along the legs show through the robot
_CAMERA_OFFSET = np.array([1.4, -1.7, 0.5])  # [m] from the start's COM


def _fan(vertices: np.ndarray) -> np.ndarray:
    """Triangles of a convex polygon's fan, (N - 2, 3)."""
    n = len(vertices)
    return np.array([[0, i, i + 1] for i in range(1, n - 1)], dtype=np.uint32)


def _describe(move: AddContact | RemoveContact | None) -> str:
    """A plan's move in words."""
    if move is None:
        return "start"
    if isinstance(move, AddContact):
        return f"add {move.robot_surface} on {move.env_surface}"
    return f"remove {move.robot_surface}"


def _wxyz(rotation: np.ndarray) -> np.ndarray:
    x, y, z, w = pin.Quaternion(np.asarray(rotation)).coeffs()
    return np.array([w, x, y, z])


class PlanViewer:
    """A viser server that shows ``plan`` and, optionally, a recorded execution of it.

    Args:
        plan: the plan (its scene is loaded from its own fields).
        recording: an execution of the plan to replay, or None.
        host: the address to serve on.
        port: the port (0: a free one).
        stance: the stance shown first (the camera looks at its COM).
    """

    def __init__(
        self,
        plan: Plan,
        recording: ExecutionRecording | None = None,
        host: str = "127.0.0.1",
        port: int = 8080,
        stance: int = 0,
    ) -> None:
        import viser

        from mc_gym.recorded_execution import plan_scene_args
        from mc_gym.robots import load_robot
        from mc_gym.scenes import load_scene

        self.plan, self.recording = plan, recording
        self.scene = load_scene(**plan_scene_args(plan))
        self.robot = load_robot(plan.robot)
        if recording is not None and recording.q.shape[1] != self.robot.model.nq:
            raise McGymError(
                f"the recording has configurations of size {recording.q.shape[1]}, "
                f"{plan.robot} has nq = {self.robot.model.nq}"
            )
        if not 0 <= stance < len(plan.stances):
            raise McGymError(f"stance {stance}: the plan has stances 0 to {len(plan.stances) - 1}")
        self._meshes = robot_meshes(self.robot)
        self._statics: dict[int, StanceStatics] = {}
        self._overlays: list[Any] = []
        self._lock = threading.Lock()
        self.playing = False
        self.server = viser.ViserServer(host=host, port=port, verbose=False)
        # Lit by viser's default lights alone: the environment map's HDR image arrives after
        # the first frames, and a page drawn before it is washed out.
        self.server.scene.configure_environment_map(None)
        self.server.scene.configure_default_lights(enabled=True, cast_shadow=False)
        self.server.scene.set_up_direction("+z")
        self._draw_scene()
        poses = mesh_poses(self.robot, self._meshes, plan.configurations[stance])
        self._robot = [
            self.server.scene.add_mesh_simple(
                f"/robot/{i}",
                mesh.vertices,
                mesh.faces,
                color=np.round(255 * np.asarray(mesh.color)).astype(int),
                opacity=_ROBOT_OPACITY,
                position=position,
                wxyz=wxyz,
            )
            for i, (mesh, (position, wxyz)) in enumerate(zip(self._meshes, poses, strict=True))
        ]
        self._build_gui(stance)
        com = self.robot.com(plan.configurations[stance])
        self.server.initial_camera.look_at = com
        self.server.initial_camera.position = com + _CAMERA_OFFSET
        self.show_stance(stance)

    @property
    def url(self) -> str:
        """The page's address."""
        return f"http://{self.server.get_host()}:{self.server.get_port()}"

    # --- the static scene ----------------------------------------------------------------

    def _draw_scene(self) -> None:
        scene = self.server.scene
        for name, surface in self.scene.surfaces.items():
            top = surface.vertices
            bottom = top - surface.thickness * surface.normal
            n = len(top)
            sides = [[i, (i + 1) % n, n + (i + 1) % n] for i in range(n)]
            sides += [[i, n + (i + 1) % n, n + i] for i in range(n)]
            bottom_fan = [[n, n + i + 1, n + i] for i in range(1, n - 1)]
            faces = np.vstack([_fan(top), np.array(sides + bottom_fan, dtype=np.uint32)])
            scene.add_mesh_simple(
                f"/scene/surfaces/{name}",
                np.vstack([top, bottom]).astype(np.float32),
                faces,
                color=_GRASPABLE_RGB if surface.graspable else _SURFACE_RGB,
                flat_shading=True,
                side="double",
            )
        for box in self.scene.obstacles:
            scene.add_box(
                f"/scene/obstacles/{box.name}",
                color=_OBSTACLE_RGB,
                dimensions=2 * box.half_extents,
                position=box.center,
                wxyz=_wxyz(box.rotation),
                opacity=0.6,
            )

    # --- the GUI -------------------------------------------------------------------------

    def _build_gui(self, stance: int) -> None:
        gui = self.server.gui
        last = len(self.plan.stances) - 1
        gui.add_markdown(
            f"**{self.scene.name}** (seed {self.plan.seed}, {self.plan.robot}): {last} transitions"
        )
        self.stance_slider = gui.add_slider(
            "stance", 0, max(last, 1), 1, stance, disabled=last == 0
        )
        self.move_text = gui.add_text("move", "start", disabled=True)
        self.stance_slider.on_update(lambda _: self.show_stance(int(self.stance_slider.value)))
        if self.recording is None:
            return
        frames = len(self.recording.t)
        with gui.add_folder("execution"):
            self.play_button = gui.add_button("play")
            self.pause_button = gui.add_button("pause")
            self.frame_slider = gui.add_slider("frame", 0, max(frames - 1, 1), 1, 0)
            self.time_text = gui.add_text("time", "0.00 s", disabled=True)
        self.play_button.on_click(lambda _: self._play(True))
        self.pause_button.on_click(lambda _: self._play(False))
        self.frame_slider.on_update(lambda _: self.show_frame(int(self.frame_slider.value)))

    def _play(self, playing: bool) -> None:
        self.playing = playing

    # --- what is shown -------------------------------------------------------------------

    def _clear(self) -> None:
        for handle in self._overlays:
            handle.remove()
        self._overlays = []

    def _pose_robot(self, q: np.ndarray) -> None:
        for handle, (position, wxyz) in zip(
            self._robot, mesh_poses(self.robot, self._meshes, q), strict=True
        ):
            handle.position, handle.wxyz = position, wxyz

    def _arrows(self, name: str, forces: list[tuple[np.ndarray, np.ndarray]]) -> None:
        weight = self.robot.mass * 9.81
        points = np.array(
            [[p, p + _FORCE_LENGTH * f / weight] for p, f in forces if np.linalg.norm(f) > 1.0]
        )
        if len(points):
            self._overlays.append(
                self.server.scene.add_arrows(
                    name,
                    points,
                    FORCE_RGB,
                    shaft_radius=0.012,
                    head_radius=0.03,
                    head_length=0.06,
                )
            )

    def _com(self, com: np.ndarray, floor: float) -> None:
        scene = self.server.scene
        self._overlays.append(scene.add_icosphere("/overlay/com", 0.03, COM_RGB, position=com))
        drop = np.array([[com, [com[0], com[1], floor]]])
        self._overlays.append(scene.add_line_segments("/overlay/com_line", drop, COM_RGB))

    def statics(self, index: int) -> StanceStatics:
        """The statics of stance ``index`` at its configuration (computed once)."""
        if index not in self._statics:
            self._statics[index] = stance_statics(
                self.robot, self.scene, self.plan.stances[index], self.plan.configurations[index]
            )
        return self._statics[index]

    def show_stance(self, index: int) -> None:
        """Show stance ``index``: the robot at its configuration, its contacts, forces,
        COM and static-equilibrium polygon."""
        with self._lock:
            self.playing = False
            statics = self.statics(index)
            self._clear()
            self._pose_robot(self.plan.configurations[index])
            scene = self.server.scene
            floor = min(float(p[:, 2].min()) for p in statics.polygons.values())
            on = {c.robot_surface: c.env_surface for c in self.plan.stances[index]}
            for name, polygon in statics.polygons.items():
                normal = self.scene.surfaces[on[name]].normal
                self._overlays.append(
                    scene.add_mesh_simple(
                        f"/overlay/contacts/{name}",
                        (polygon + _LIFT * normal).astype(np.float32),
                        _fan(polygon),
                        color=CONTACT_RGB,
                        side="double",
                    )
                )
            self._arrows("/overlay/forces", list(statics.forces.values()))
            self._com(statics.com, floor)
            support = statics.support
            if support is not None and len(support) >= 3:
                ring = np.column_stack([support, np.full(len(support), floor + _LIFT)])
                segments = np.stack([ring, np.roll(ring, -1, axis=0)], axis=1)
                self._overlays.append(
                    scene.add_line_segments(
                        "/overlay/support", segments, SUPPORT_RGB, thickness=0.01
                    )
                )
            move = self.plan.moves[index - 1] if 0 < index <= len(self.plan.moves) else None
            self.move_text.value = _describe(move)  # type: ignore[misc]  # viser's setter

    def show_frame(self, index: int) -> None:
        """Show frame ``index`` of the recording: the robot, measured forces and COM."""
        if self.recording is None:
            raise McGymError("no execution recording to show")
        with self._lock:
            q = self.recording.q[index]
            self._clear()
            self._pose_robot(q)
            data = self.robot.model.createData()
            pin.framesForwardKinematics(self.robot.model, data, q)
            forces = [
                (self.robot.surface_vertices(data, name).mean(axis=0), force)
                for name, force in zip(
                    self.recording.force_names, self.recording.forces[index], strict=True
                )
            ]
            self._arrows("/overlay/measured_forces", forces)
            com = np.array(pin.centerOfMass(self.robot.model, data, q))
            self._com(com, com[2] - 0.02)
            self.time_text.value = f"{self.recording.t[index]:.2f} s"  # type: ignore[misc]  # viser's setter

    def serve_forever(self, frame_period: float = 1 / 25) -> None:
        """Serve until interrupted; while playing, step the replay in real time."""
        try:
            while True:
                time.sleep(frame_period)
                if self.playing and self.recording is not None:
                    self._advance(frame_period)
        except KeyboardInterrupt:
            pass
        finally:
            self.server.stop()

    def _advance(self, dt: float) -> None:
        """Move the replay on by ``dt`` seconds of simulated time."""
        assert self.recording is not None
        t = self.recording.t
        now = t[int(self.frame_slider.value)] + dt
        index = int(np.searchsorted(t, now))
        if index >= len(t):
            self.playing, index = False, len(t) - 1
        self.frame_slider.value = index  # type: ignore[misc]  # its callback shows the frame
