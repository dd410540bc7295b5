"""An MP4 rendered in a second process while the first one simulates.

Software rendering of the robot's meshes costs a frame several times what a control
tick costs: drawn in the simulating process it set the pace of a whole execution
(real-time factor 0.17 against 2 without a video). Here the simulation sends each
frame's configuration through a queue, and a worker process with its own copy of the
model draws and encodes them on the other core.
"""

from __future__ import annotations

import multiprocessing
import queue
import time
from collections.abc import Callable
from pathlib import Path
from types import TracebackType
from typing import Any

import numpy as np

from mc_gym.exceptions import McGymError

__all__ = ["BackgroundVideo"]


def _render(
    scene_args: dict[str, Any],
    path: str,
    fps: float,
    size: tuple[int, int],
    frames: Any,
    drawn: Any,
    done: Any,
) -> None:
    """The worker: draw every configuration from ``frames`` until None (counting them
    in ``drawn``), then report."""
    from mc_gym.robots import load_robot
    from mc_gym.scenes import load_scene
    from mc_gym.sim.mujoco_sim import MujocoSim
    from mc_gym.sim.video_writer import VideoWriter

    try:
        scene = load_scene(**scene_args)
        sim = MujocoSim(load_robot(scene.robot), scene)
        # No 4x multisampling: in Mesa's software renderer it triples a frame's cost
        # (265 against 90 CPU-ms at 640 x 480, G1 on the stairs).
        sim.model.vis.quality.offsamples = 0
        with VideoWriter(path, fps=fps) as writer:
            while (q := frames.get()) is not None:
                sim.set_configuration(q)
                writer.append(sim.render(*size, camera="track", shadows=False))
                drawn.value += 1
        sim.close()
        done.put(("ok", writer.frames))
    except Exception as error:  # reported to the parent, which raises it
        done.put(("error", f"{type(error).__name__}: {error}"))


class BackgroundVideo:
    """Configurations in, an MP4 of the ``track`` camera out, drawn by a worker process.

    Use as a context manager; :meth:`close` waits for the last frame::

        with BackgroundVideo({"name_or_path": "stairs"}, "out/demo.mp4", fps=25) as video:
            video.append(sim.configuration())

    Args:
        scene_args: keyword arguments of :func:`~mc_gym.scenes.load_scene` for the
            worker's copy of the scene (its robot is the scene's).
        path: output MP4 file.
        fps: frames per second of the video.
        size: (width, height) [px].
    """

    def __init__(
        self,
        scene_args: dict[str, Any],
        path: str | Path,
        fps: float = 25.0,
        size: tuple[int, int] = (640, 480),
    ) -> None:
        context = multiprocessing.get_context("spawn")  # no forked EGL or BLAS state
        self.path = Path(path)
        self.frames = 0
        self._frames: Any = context.Queue()
        self._done: Any = context.Queue()
        self._drawn: Any = context.Value("i", 0)
        self._worker = context.Process(
            target=_render,
            args=(scene_args, str(self.path), fps, size, self._frames, self._drawn, self._done),
            daemon=True,
        )
        self._worker.start()
        self._closed = False

    def append(self, q: np.ndarray) -> None:
        """Queue a configuration (pinocchio's convention) as the next frame."""
        self._frames.put(np.asarray(q, dtype=float))
        self.frames += 1

    @property
    def drawn(self) -> int:
        """Frames the worker has drawn so far."""
        return int(self._drawn.value)

    def close(
        self, timeout: float | None = None, waiting: Callable[[int], Any] | None = None
    ) -> int:
        """Wait until every frame is drawn and the file written; returns the frame count.

        Args:
            timeout: most seconds to wait.
            waiting: called with :attr:`drawn` every half second while waiting.

        Raises:
            McGymError: the worker failed (its error is named) or took over ``timeout`` [s].
        """
        if self._closed:
            return self.frames
        self._closed = True
        self._frames.put(None)
        deadline = None if timeout is None else time.monotonic() + timeout
        try:
            while True:
                try:
                    status, value = self._done.get(timeout=0.5)
                    break
                except queue.Empty:
                    if not self._worker.is_alive():
                        raise McGymError(f"{self.path}: the video worker died") from None
                    if deadline is not None and time.monotonic() > deadline:
                        self._worker.kill()
                        raise McGymError(
                            f"{self.path}: the video worker took over {timeout} s"
                        ) from None
                    if waiting is not None:
                        waiting(self.drawn)
        finally:
            self._worker.join(timeout=10)
        if status != "ok":
            raise McGymError(f"{self.path}: the video worker failed: {value}")
        return int(value)

    def __enter__(self) -> BackgroundVideo:
        return self

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        traceback: TracebackType | None,
    ) -> None:
        if exc_type is None:
            self.close()
        else:  # an error in the simulation: do not wait for the video
            self.abort()

    def abort(self) -> None:
        """Stop the worker without waiting for its frames (the file is left unfinished)."""
        self._closed = True
        self._worker.kill()
        self._worker.join(timeout=10)
