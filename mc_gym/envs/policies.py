"""Reference policies of the contact tasks: uniform among the allowed moves, and the
stance search's plan replayed move by move."""

from __future__ import annotations

from typing import Any

import numpy as np

from mc_gym.envs.contact_env import ContactEnv
from mc_gym.planning.plan import Plan
from mc_gym.planning.stance_search import StanceSearch
from mc_gym.stance import AddContact, Move, RemoveContact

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
    """The best-first stance search (Algorithm 1) plans at reset; its moves are then
    replayed, each aimed at the plan's contact pose. A move that fails is tried once
    more, then the policy gives up (returns None).

    Args:
        time_limit: search budget [s].
        search_options: keywords of :class:`~mc_gym.planning.StanceSearch`.
    """

    def __init__(self, time_limit: float = 60.0, **search_options: Any) -> None:
        self.time_limit, self.search_options = time_limit, search_options
        self.plan: Plan | None = None

    def reset(self, env: ContactEnv) -> None:
        """Plan from the episode's start."""
        search = StanceSearch(env.robot, env.scene, **self.search_options)
        self.plan = search.plan(time_limit=self.time_limit)
        self.stats = search.stats
        self._step, self._tries = 1, 0

    def __call__(self, env: ContactEnv, info: dict[str, Any]) -> dict[str, Any] | None:
        """The plan's next move as an action, or None (no plan, done, or stuck)."""
        if self.plan is None:
            return None
        stances = self.plan.stances
        while self._step < len(stances) and _same(env, stances[self._step]):
            self._step, self._tries = self._step + 1, 0
        if self._step >= len(stances) or self._tries >= 2:
            return None
        self._tries += 1
        return env.action_for(_move(stances[self._step - 1], stances[self._step]))


def _same(env: ContactEnv, stance: Any) -> bool:
    """The env's stance has the plan stance's contacts (robot and env surfaces)."""
    pairs = {(c.robot_surface, c.env_surface) for c in stance}
    return pairs == {(c.robot_surface, c.env_surface) for c in env.stance}


def _move(before: Any, after: Any) -> Move:
    added = set(after.contacts) - set(before.contacts)
    if added:
        contact = next(iter(added))
        return AddContact(contact.robot_surface, contact.env_surface, contact.pose)
    removed = next(iter(set(before.contacts) - set(after.contacts)))
    return RemoveContact(removed.robot_surface)
