r"""One ``Box(-1, 1)`` action for continuous-action agents (PPO, SAC, TD3, rsl_rl).

The action :math:`a \in [-1, 1]^{M + 3}` holds a score per move and ``where``: the move
is the best-scoring one the mask allows, :math:`m = \arg\max_{m : \text{mask}_m = 1} a_m`,
and ``where`` :math:`= a_{M:M+3}`.
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from mc_gym.exceptions import InvalidActionError

__all__ = ["FlatContactAction"]


class FlatContactAction(gym.ActionWrapper):
    """Masked argmax over move scores, then ``where``: a flat float32 ``Box`` action.

    Args:
        env: a contact task (its ``action_masks()`` is read at every step).
    """

    def __init__(self, env: gym.Env) -> None:
        super().__init__(env)
        self.moves = int(env.action_space["move"].n)  # type: ignore[index]
        self.action_space = spaces.Box(-1.0, 1.0, (self.moves + 3,), dtype=np.float32)

    def action(self, action: Any) -> dict[str, Any]:
        """The native action of a flat one."""
        a = np.asarray(action)
        if a.shape != (self.moves + 3,) or not np.issubdtype(a.dtype, np.floating):
            raise InvalidActionError(
                f"action must be {self.moves + 3} floats, got shape {a.shape} and dtype {a.dtype}"
            )
        if not np.all(np.isfinite(a)):
            raise InvalidActionError("action must be finite, got NaN or inf")
        if np.any(np.abs(a) > 1.0):
            raise InvalidActionError(f"action must lie in [-1, 1], got max |a| = {np.abs(a).max()}")
        mask = self.env.get_wrapper_attr("action_masks")()
        scores = np.where(mask, a[: self.moves], -np.inf)
        move = int(np.argmax(scores)) if mask.any() else int(np.argmax(a[: self.moves]))
        return {"move": np.int64(move), "where": a[self.moves :].astype(np.float32)}

    def encode(self, move: int, where: np.ndarray) -> np.ndarray:
        """A flat action that selects ``move`` with ``where`` (e.g. to replay a plan)."""
        action = np.full(self.moves + 3, -1.0, dtype=np.float32)
        action[move] = 1.0
        action[self.moves :] = where
        return action
