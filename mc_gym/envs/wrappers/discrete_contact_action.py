"""One ``Discrete`` action over moves × a placement grid, masked (MaskablePPO, DQN).

Each add move comes in ``u × v × yaw`` placements, ``where`` on the grid of
``linspace(-1, 1, n)`` per axis (a single point is the centre, 0); each removal is one
action. Actions ``0 … A G - 1`` are adds (add ``i // G`` at grid point ``i % G``), the
rest removals, in the move table's order.
"""

from __future__ import annotations

import itertools
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from mc_gym.exceptions import InvalidActionError

__all__ = ["DiscreteContactAction"]


def _axis(n: int) -> np.ndarray:
    return np.zeros(1) if n == 1 else np.linspace(-1.0, 1.0, n)


class DiscreteContactAction(gym.ActionWrapper):
    """Moves × placements as one ``Discrete`` action, with ``action_masks()``.

    Args:
        env: a contact task.
        grid: points per axis of ``where`` (u, v, yaw), each ≥ 1.
    """

    def __init__(self, env: gym.Env, grid: tuple[int, int, int] = (3, 3, 3)) -> None:
        super().__init__(env)
        if len(grid) != 3 or any(int(n) < 1 for n in grid):
            raise InvalidActionError(f"grid must be three positive counts, got {grid}")
        table = env.get_wrapper_attr("moves")
        self.adds = len(table.robot_surfaces) * table.slots
        self.removes = table.size - self.adds
        self.placements = np.array(
            list(itertools.product(*(_axis(int(n)) for n in grid))), dtype=np.float32
        )
        self.action_space = spaces.Discrete(self.adds * len(self.placements) + self.removes)

    def action(self, action: Any) -> dict[str, Any]:
        """The native action of a discrete one."""
        a = np.asarray(action)
        if a.shape != () or not np.issubdtype(a.dtype, np.integer):
            raise InvalidActionError(f"action must be an integer scalar, got {action!r}")
        index = int(a)
        if not 0 <= index < int(self.action_space.n):  # type: ignore[attr-defined]
            raise InvalidActionError(
                f"action must be in [0, {self.action_space.n}), got {index}"  # type: ignore[attr-defined]
            )
        G = len(self.placements)
        if index < self.adds * G:
            return {"move": np.int64(index // G), "where": self.placements[index % G].copy()}
        return {
            "move": np.int64(index - self.adds * G + self.adds),
            "where": np.zeros(3, np.float32),
        }

    def action_masks(self) -> np.ndarray:
        """(N,) bool: each add's mask repeated over its placements, then the removals'."""
        mask = self.env.get_wrapper_attr("action_masks")()
        return np.concatenate(
            [np.repeat(mask[: self.adds], len(self.placements)), mask[self.adds :]]
        )
