"""The stance search in agreement with a task: the same IK-and-statics settings, reach,
yaw range, milestones and masks, so that each plan replays move for move through it."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import gymnasium as gym
import numpy as np

from mc_gym.envs.contact_env import ContactEnv
from mc_gym.planning.stance_search import MovePrior, RankedMoves, StanceSearch
from mc_gym.stance import Move, RemoveContact, Stance

__all__ = ["action_index", "episode_length", "task_move_prior", "task_search"]


def action_index(env: ContactEnv, move: Move, surfaces: Sequence[str]) -> int | None:
    """The move table's index of ``move`` with the env surfaces ``surfaces`` in the
    slots (None: its surface is in no slot)."""
    if isinstance(move, RemoveContact):
        return env.moves.remove_index(move.robot_surface)
    if move.env_surface not in surfaces:
        return None
    return env.moves.add_index(move.robot_surface, list(surfaces).index(move.env_surface))


def task_move_prior(env: ContactEnv, then: MovePrior | None = None) -> MovePrior:
    """A search's ``move_prior`` that keeps the moves the task admits at a node (its
    surface in a slot, unmasked), then applies ``then``."""

    def prior(
        stance: Stance, q: np.ndarray, candidates: list[Move]
    ) -> Sequence[Move] | RankedMoves:
        view = env.observe(stance, q)
        kept = []
        for move in candidates:
            index = action_index(env, move, view.surfaces)
            if index is not None and view.action_mask[index]:
                kept.append(move)
        return kept if then is None else then(stance, q, kept)

    return prior


def episode_length(env: ContactEnv) -> int | None:
    """The registered ``max_episode_steps`` of the task (None: no limit, or an env
    not made by ``gymnasium.make``). The base env does not see its ``TimeLimit``."""
    if env.spec is None:
        return None
    return gym.spec(env.spec.id).max_episode_steps


def task_search(env: ContactEnv, **options: Any) -> StanceSearch:
    """A :class:`StanceSearch` of the env's scene whose every move the task admits and
    solves alike, its plans no longer than the task's episode (``options``: other
    keywords of the search, ``max_depth`` included; a ``move_prior`` runs after the
    task's mask)."""
    cfg = env.config
    settings: dict[str, Any] = {
        "config": cfg.ik,
        "reach": cfg.reach,
        "yaw_range": cfg.yaw_range,
        "milestone_radius": cfg.milestone_radius,
    }
    clash = sorted(set(settings) & set(options))
    if clash:
        raise TypeError(f"task_search takes {', '.join(clash)} from the task's config")
    options.setdefault("max_depth", episode_length(env))
    prior = task_move_prior(env, options.pop("move_prior", None))
    return StanceSearch(env.robot, env.scene, move_prior=prior, **settings, **options)
