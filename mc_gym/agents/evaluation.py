"""Evaluation of a trained model on scene seeds: one episode each, greedy actions.

The policy acts greedily among the unmasked actions, with the stance search's two
rules against going round in circles (Algorithm 1): a move that failed leaves the robot
where it was (the same observation), so the greedy action would repeat it — the
policy takes its next-best action in that stance instead; an action whose stance the
episode has already visited (contacts and poses on the search's grid,
:func:`~mc_gym.planning.stance_search.stance_key`; an add's pose its target) is passed
over while another one is left; and an action that failed, or that led back to a
visited stance, is not taken again from the stance it was taken in (when every way on
leads round in circles, the circles are forgotten).
"""

from __future__ import annotations

import csv
import time
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np

from mc_gym.agents.algorithms import ModelCard, load_model
from mc_gym.agents.behaviour_cloning import _find, _heads
from mc_gym.envs.wrappers import DiscreteContactAction, FlatContactAction
from mc_gym.planning.stance_search import stance_key
from mc_gym.stance import Contact, RemoveContact

__all__ = ["EpisodeResult", "ModelPolicy", "evaluate", "write_csv"]


@dataclass
class EpisodeResult:
    """One evaluation episode (the CSV row)."""

    seed: int
    success: bool
    moves: int
    failed_moves: int
    episode_return: float
    wall_time: float
    decisions: int  # each one IK-and-statics solve (the policy picks no masked action)
    inference_time: float

    def row(self) -> dict[str, Any]:
        """The CSV row (``return`` for the episode's return)."""
        row = asdict(self)
        row["return"] = round(row.pop("episode_return"), 6)
        return row


class ModelPolicy:
    """Greedy masked actions of an SB3 model in its wrapped task, with the next-best
    action after a failure (see the module docstring).

    Args:
        model: the SB3 model (or an rsl_rl actor, :func:`~mc_gym.agents.algorithms.load_model`).
        env: the task inside the model's action wrapper.
    """

    def __init__(self, model: Any, env: gym.Env) -> None:
        self.model, self.env = model, env
        self.discrete = _find(env, DiscreteContactAction)
        self.flat = _find(env, FlatContactAction)
        if self.discrete is None and self.flat is None:
            raise TypeError("ModelPolicy needs DiscreteContactAction or FlatContactAction")
        self.failed: set[tuple[tuple, int]] = set()  # (stance key, action) known to fail
        self.circled: set[tuple[tuple, int]] = set()  # ... that led back to a visited stance
        self.visited: set[tuple] = set()
        self.inference_time = 0.0
        import torch

        # One state's forward pass: more intra-op threads only add their overhead.
        torch.set_num_threads(1)

    def scores(self, observation: dict[str, np.ndarray]) -> np.ndarray:
        """The policy's preference of each action (logits or mean move scores)."""
        import torch

        started = time.perf_counter()
        moves = 0 if self.flat is None else self.flat.moves
        if not hasattr(self.model, "policy"):  # an rsl_rl actor: the flat action's mean
            action = self.model(observation)
            self.inference_time += time.perf_counter() - started
            self._where = action[moves:].clip(-1, 1)
            return action[:moves]
        with torch.no_grad():
            obs = {k: torch.as_tensor(v)[None] for k, v in observation.items()}
            logits, where = _heads(self.model.policy, obs, self.discrete is not None, moves)
        self.inference_time += time.perf_counter() - started
        self._where = None if where is None else where[0].numpy().clip(-1, 1)
        return logits[0].numpy()

    def value(self, observation: dict[str, np.ndarray]) -> float:
        """The critic's value of an observation (an SB3 actor-critic's)."""
        import torch

        if not hasattr(self.model, "policy") or not hasattr(self.model.policy, "predict_values"):
            raise TypeError("this model has no value function")
        with torch.no_grad():
            obs = {k: torch.as_tensor(v)[None] for k, v in observation.items()}
            return float(self.model.policy.predict_values(obs)[0, 0])

    @property
    def where(self) -> np.ndarray | None:
        """The ``where`` of the last :meth:`scores` (None for a discrete action)."""
        return self._where

    def mask(self) -> np.ndarray:
        wrapper = self.discrete if self.discrete is not None else self.env
        return np.asarray(wrapper.get_wrapper_attr("action_masks")(), bool)

    def __call__(self, observation: dict[str, np.ndarray]) -> Any | None:
        """The next action of the wrapped task, or None when every allowed one is
        known to fail here (when all the others lead round in circles, the circles
        are forgotten)."""
        here = stance_key(self.env.unwrapped.stance)  # type: ignore[attr-defined]
        self.visited.add(here)
        scores = self.scores(observation)
        mask = self.mask()
        mask[[c for s, c in self.failed if s == here]] = False
        if not mask.any():
            return None
        allowed = mask.copy()
        allowed[[c for s, c in self.circled if s == here]] = False
        if not allowed.any():  # every way on circles: forget the circles, go round once more
            self.circled.clear()
            self.visited = {here}
            allowed = mask
        order = np.argsort(-np.where(allowed, scores, -np.inf), kind="stable")
        candidates = [int(c) for c in order[: int(allowed.sum())]]
        choice = next((c for c in candidates if not self._revisits(c)), candidates[0])
        self._decision = (here, choice)
        return self._action(choice)

    def _action(self, choice: int) -> Any:
        if self.discrete is not None:
            return np.int64(choice)
        return self.flat.encode(choice, self._where.astype(np.float32))

    def _native(self, choice: int) -> dict[str, Any]:
        if self.discrete is not None:
            return self.discrete.action(np.int64(choice))
        return {"move": np.int64(choice), "where": self._where.astype(np.float32)}

    def _revisits(self, choice: int) -> bool:
        """Whether the action's stance (an add's pose its target) was visited."""
        base = self.env.unwrapped
        move = base.decode_action(self._native(choice))  # type: ignore[attr-defined]
        stance = base.stance  # type: ignore[attr-defined]
        if isinstance(move, RemoveContact):
            after = stance.removed(move.robot_surface)
        else:
            after = stance.added(Contact(move.robot_surface, move.env_surface, move.target))
        return stance_key(after) in self.visited

    def observe(self, failed: bool) -> None:
        """After the step: a failed action, or one that led back to a visited stance,
        is not taken again in the stance it was taken in."""
        reached = stance_key(self.env.unwrapped.stance)  # type: ignore[attr-defined]
        if failed:
            self.failed.add(self._decision)
        elif not failed and reached in self.visited:
            self.circled.add(self._decision)
        self.visited.add(reached)


def run_episode(
    model: Any,
    card: ModelCard,
    seed: int,
    on_step: Callable[[Any], None] | None = None,
    **env_kwargs: Any,
) -> EpisodeResult:
    """One greedy episode of a model on scene seed ``seed`` (``on_step``: called with
    the task after the reset and after each move that did not fail)."""
    env = card.make_env(**env_kwargs)
    policy = ModelPolicy(model, env)
    started = time.perf_counter()
    observation, info = env.reset(seed=seed, options={"scene_seed": seed})
    if on_step is not None:
        on_step(env.unwrapped)
    total, moves, failed, decisions, done = 0.0, 0, 0, 0, False
    while not done:
        action = policy(observation)
        if action is None:
            break
        observation, reward, terminated, truncated, info = env.step(action)
        decisions += 1
        total += float(reward)
        failed += bool(info["failure"])
        moves += not info["failure"]
        policy.observe(bool(info["failure"]))
        if on_step is not None and not info["failure"]:
            on_step(env.unwrapped)
        done = terminated or truncated
    result = EpisodeResult(
        seed,
        bool(info.get("is_success", False)),
        moves,
        failed,
        total,
        time.perf_counter() - started,
        decisions,
        policy.inference_time,
    )
    env.close()
    return result


def evaluate(
    model_path: str | Path,
    seeds: Sequence[int],
    task: str | None = None,
    low_level: str = "statics",
    progress: Callable[[EpisodeResult], None] | None = None,
) -> list[EpisodeResult]:
    """One episode per scene seed (see :func:`run_episode`)."""
    model, card = load_model(model_path, task)
    results = []
    for seed in seeds:
        result = run_episode(model, card, seed, low_level=low_level)
        results.append(result)
        if progress is not None:
            progress(result)
    return results


def write_csv(results: Sequence[EpisodeResult], path: str | Path) -> Path:
    """One row per episode: seed, success, moves, failed_moves, return, wall_time, …"""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    rows = [r.row() for r in results]
    columns = ["seed", "success", "moves", "failed_moves", "return", "wall_time"]
    columns += [c for c in rows[0] if c not in columns] if rows else []
    with path.open("w", newline="") as file:
        writer = csv.DictWriter(file, fieldnames=columns)
        writer.writeheader()
        writer.writerows(rows)
    return path
