"""Execute a plan in MuJoCo with a progress bar, a recording and optionally a video.

The video is drawn by a second process (:class:`~mc_gym.sim.background_video.BackgroundVideo`)
from the configurations the recording samples, so the simulation keeps its pace.
``speed`` > 1 makes it a time-lapse: ``fps / speed`` frames per simulated second.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from mc_gym.sim.execution_recording import ExecutionRecorder, ExecutionRecording

__all__ = ["execute_recorded", "plan_scene_args"]

RECORDING_RATE = 25.0  # [frames per simulated second] of a recording without a video


def plan_scene_args(plan: Any) -> dict[str, Any]:
    """The :func:`~mc_gym.scenes.load_scene` arguments of a plan's scene."""
    return {
        "name_or_path": plan.scene,
        "seed": plan.seed,
        "robot": plan.robot,
        **plan.parameters,
    }


def execute_recorded(
    sim: Any,
    plan: Any,
    video: str | Path | None = None,
    speed: float = 1.0,
    fps: float = 25.0,
    size: tuple[int, int] = (640, 480),
    progress: bool = True,
) -> tuple[Any, ExecutionRecording]:
    """Execute ``plan`` in ``sim`` (a :class:`~mc_gym.sim.MujocoSim`) with
    :func:`~mc_gym.controllers.execute_plan`'s defaults.

    Args:
        sim: the simulation of the plan's robot and scene.
        plan: the plan.
        video: MP4 file of the ``track`` camera, or None.
        speed: simulated seconds per second of video (1: real time).
        fps: the video's frames per second.
        size: the video's (width, height) [px].
        progress: show a progress bar (steps, move, simulated time, real-time factor)
            and, while the video's last frames are drawn, a second one.

    Returns:
        The ``ExecutionResult`` and the recording (``fps / speed`` frames per simulated
        second with a video, else :data:`RECORDING_RATE`).
    """
    from mc_gym.controllers import execute_plan
    from mc_gym.job_progress import ExecutionProgress
    from mc_gym.sim.background_video import BackgroundVideo

    writer = None if video is None else BackgroundVideo(plan_scene_args(plan), video, fps, size)
    recorder = ExecutionRecorder(
        RECORDING_RATE if writer is None else fps / speed,
        None if writer is None else writer.append,
    )
    bar = ExecutionProgress(len(plan) - 1) if progress else None

    def tick(sim: Any, t: float) -> None:
        recorder(sim, t)
        if bar is not None:
            bar(sim, t)

    try:
        result = execute_plan(sim, plan, on_tick=tick, on_step=None if bar is None else bar.on_step)
    except BaseException:
        if writer is not None:
            writer.abort()
        raise
    finally:
        if bar is not None:
            bar.close()
    if writer is not None:
        _finish(writer, progress)
    return result, recorder.recording()


def _finish(writer: Any, progress: bool) -> None:
    """Wait for the video's last frames, with a bar of the frames drawn."""
    from mc_gym.agents.progress import progress_bar

    if not progress:
        writer.close()
        return
    with progress_bar(writer.frames, f"video {writer.path.name}", unit="frame") as bar:

        def waiting(drawn: int) -> None:
            bar.update(drawn - bar.n)

        waiting(writer.drawn)
        writer.close(waiting=waiting)
        waiting(writer.frames)
