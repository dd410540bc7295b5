"""A progress bar of SB3 training that a log can read (SB3's own bar draws with rich)."""

from __future__ import annotations

from typing import Any

import numpy as np
from stable_baselines3.common.callbacks import BaseCallback

from mc_gym.agents.progress import progress_bar

__all__ = ["TrainingProgress"]


class TrainingProgress(BaseCallback):
    """A bar over the decisions to train, with the recent training episodes' mean return
    and length (SB3's ``ep_info_buffer``: the last 100 episodes).

    Args:
        total: decisions this ``learn`` call trains.
        description: in front of the bar.
    """

    def __init__(self, total: int, description: str) -> None:
        super().__init__()
        self.total, self.description = total, description
        self.bar: Any = None
        self._start = 0

    def _on_training_start(self) -> None:
        self._start = self.num_timesteps
        self.bar = progress_bar(self.total, self.description, unit="decision")

    def _on_step(self) -> bool:
        self.bar.update(min(self.num_timesteps - self._start, self.total) - self.bar.n)
        episodes = self.model.ep_info_buffer
        if episodes:
            returns = np.mean([e["r"] for e in episodes])
            lengths = np.mean([e["l"] for e in episodes])
            self.bar.set_postfix_str(
                f"return {returns:+.2f}, {lengths:.0f} decisions an episode "
                f"(last {len(episodes)} episodes)",
                refresh=False,
            )
        return True

    def _on_training_end(self) -> None:
        self.bar.close()
