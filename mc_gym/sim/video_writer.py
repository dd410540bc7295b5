"""MP4 videos of simulations (imageio with the ffmpeg binary of imageio-ffmpeg)."""

from __future__ import annotations

from pathlib import Path
from types import TracebackType
from typing import Any

import numpy as np

from mc_gym.exceptions import McGymError

__all__ = ["VideoWriter"]


class VideoWriter:
    """Write RGB frames to an H.264 MP4 file.

    Use as a context manager::

        with VideoWriter("out/run.mp4", fps=30) as video:
            video.append(sim.render(640, 480))

    Args:
        path: output file; its folder is created.
        fps: frames per second.
    """

    def __init__(self, path: str | Path, fps: float = 30.0) -> None:
        import imageio.v2 as imageio

        self.path = Path(path)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self.fps = float(fps)
        self.frames = 0
        self._writer: Any = imageio.get_writer(
            str(self.path),
            format="FFMPEG",
            fps=self.fps,
            codec="libx264",
            macro_block_size=1,
            quality=7,
        )

    def append(self, frame: np.ndarray) -> None:
        """Add a (H, W, 3) uint8 frame; every frame must have the first one's size."""
        frame = np.asarray(frame)
        if frame.ndim != 3 or frame.shape[2] != 3 or frame.dtype != np.uint8:
            raise McGymError(
                f"a video frame must be (H, W, 3) uint8, got {frame.shape} {frame.dtype}"
            )
        self._writer.append_data(frame)
        self.frames += 1

    def close(self) -> None:
        """Finish the file."""
        self._writer.close()

    def __enter__(self) -> VideoWriter:
        return self

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        traceback: TracebackType | None,
    ) -> None:
        self.close()
