"""Reference policies of the contact tasks: uniform among the allowed moves, and the
stance search's plan replayed move by move."""

from __future__ import annotations

from typing import Any

import numpy as np

from mc_gym.envs.contact_env import ContactEnv
from mc_gym.envs.task_search import task_search
from mc_gym.planning.plan import Plan
from mc_gym.stance import Stance

__all__ = ["RandomPolicy", "SearchPolicy"]


class RandomPolicy:
    """A move drawn uniformly among the unmasked ones, ``where`` uniform in [-1, 1]³."""

    def __init__(self, seed: int | None = None) -> None:
        self.rng = np.random.default_rng(seed)

    def reset(self, env: ContactEnv) -> None:
        """A new episode (nothing to prepare)."""

    def __call__(self, env: ContactEnv, info: dict[str, Any]) -> dict[str, Any] | None:
        """The next action."""
        move = int(self.rng.choice(np.flatnonzero(info["action_mask"])))
        return {"move": np.int64(move), "where": self.rng.uniform(-1, 1, 3).astype(np.float32)}


class SearchPolicy:
    """The best-first stance search (Algorithm 1) plans at reset; the plan's moves are
    then replayed, each as the search made it (an add aimed at the search's target,
    :meth:`ContactEnv.action_for`), so the task solves the same IK-and-statics problems
    and reaches the plan's stances. The policy gives up (returns None) once the env's
    stance leaves the plan's.

    Args:
        time_limit: search budget [s].
        search_options: keywords of :class:`~mc_gym.planning.StanceSearch` (the
            task's settings are set by :func:`~mc_gym.envs.task_search.task_search`).
    """

    def __init__(self, time_limit: float = 60.0, **search_options: Any) -> None:
        self.time_limit, self.search_options = time_limit, search_options
        self.plan: Plan | None = None

    def reset(self, env: ContactEnv) -> None:
        """Plan from the episode's start."""
        search = task_search(env, **self.search_options)
        self.plan = search.plan(time_limit=self.time_limit)
        self.stats = search.stats
        self._step = 0

    def __call__(self, env: ContactEnv, info: dict[str, Any]) -> dict[str, Any] | None:
        """The plan's next move as an action, or None (no plan, done, or off the plan)."""
        if self.plan is None or self._step >= len(self.plan.moves):
            return None
        if self._step > 0 and not _same(env.stance, self.plan.stances[self._step]):
            return None
        self._step += 1
        return env.action_for(self.plan.moves[self._step - 1])


def _same(stance: Stance, other: Stance) -> bool:
    """The two stances have the same contacts (robot and env surfaces)."""
    return {(c.robot_surface, c.env_surface) for c in stance} == {
        (c.robot_surface, c.env_surface) for c in other
    }
