"""A recorded execution: configurations and measured contact forces at a fixed rate."""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from mc_gym.exceptions import McGymError

__all__ = ["ExecutionRecorder", "ExecutionRecording"]


@dataclass(frozen=True)
class ExecutionRecording:
    """What an execution looked like, frame by frame (for videos and the viewer).

    Attributes:
        t: (F,) simulated time of each frame [s], increasing.
        q: (F, nq) configurations in pinocchio's convention.
        force_names: the robot surfaces whose forces are recorded.
        forces: (F, S, 3) world force [N] the scene exerts on each of those surfaces'
            links and the links before them (:meth:`~mc_gym.sim.MujocoSim.surface_forces`).
    """

    t: np.ndarray
    q: np.ndarray
    force_names: tuple[str, ...]
    forces: np.ndarray

    def __post_init__(self) -> None:
        frames = len(self.t)
        if self.q.ndim != 2 or len(self.q) != frames:
            raise McGymError(f"a recording needs (F, nq) configurations for F = {frames} times")
        if self.forces.shape != (frames, len(self.force_names), 3):
            raise McGymError(
                f"a recording needs (F, S, 3) forces, F = {frames}, S = "
                f"{len(self.force_names)}; got {self.forces.shape}"
            )
        if frames and not np.all(np.diff(self.t) > 0):
            raise McGymError("a recording's times must increase")

    def save(self, path: str | Path) -> Path:
        """Write the recording as a NumPy ``.npz`` file; returns its path."""
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        with path.open("wb") as stream:  # np.savez would append .npz to other names
            np.savez_compressed(
                stream, t=self.t, q=self.q, forces=self.forces, force_names=self.force_names
            )
        return path

    @classmethod
    def load(cls, path: str | Path) -> ExecutionRecording:
        """Read a file written by :meth:`save`."""
        try:
            with np.load(path) as data:
                return cls(
                    data["t"], data["q"], tuple(str(n) for n in data["force_names"]), data["forces"]
                )
        except (OSError, KeyError, ValueError) as error:
            raise McGymError(f"{path}: not an execution recording ({error})") from None


class ExecutionRecorder:
    """An ``on_tick`` callback of :func:`~mc_gym.controllers.execute_plan` that samples
    the simulation every ``1 / rate`` simulated seconds.

    Args:
        rate: frames per simulated second.
        on_frame: also called with each sampled configuration (e.g. a video).
    """

    def __init__(self, rate: float, on_frame: Callable[[np.ndarray], Any] | None = None) -> None:
        if not rate > 0:
            raise McGymError(f"a recording rate must be positive, got {rate}")
        self.rate, self.on_frame = float(rate), on_frame
        self._t: list[float] = []
        self._q: list[np.ndarray] = []
        self._forces: list[dict[str, np.ndarray]] = []
        self._next = 0.0

    def __call__(self, sim: Any, t: float) -> None:
        if t < self._next:
            return
        q = sim.configuration()
        self._t.append(t)
        self._q.append(q)
        self._forces.append(sim.surface_forces())
        self._next = (math.floor(t * self.rate) + 1) / self.rate  # the next grid point
        if self.on_frame is not None:
            self.on_frame(q)

    def recording(self) -> ExecutionRecording:
        """The frames sampled so far."""
        names = tuple(self._forces[0]) if self._forces else ()
        forces = np.array([[f[n] for n in names] for f in self._forces]).reshape(-1, len(names), 3)
        nq = len(self._q[0]) if self._q else 0
        return ExecutionRecording(
            np.array(self._t), np.array(self._q).reshape(-1, nq), names, forces
        )
