r"""A learned guide of the stance search: a trained policy and/or the feasibility model
as the search's ``move_prior`` and ``heuristic``.

At a search node (stance, q) the guide sees the task's observation of the node
(:meth:`ContactEnv.observe`) and ranks the node's candidate moves by

.. math::

    r(m) = \log \pi(m \mid s) + \lambda_f \log p_\phi(s, m, w_m)

— :math:`\pi` the policy's softmax over the allowed moves' scores, :math:`p_\phi` the
predicted feasibility (:mod:`mc_gym.agents.feasibility`), :math:`w_m` the policy's
``where`` for an add — keeps the ``top_k`` best, and proposes the policy's ``where`` as
the first target of each add: the moves are tried as the policy would take them, in
its order (its next-best action after a failure), then the adds at the search's own
targets. The priority is the
search's goal distance, optionally minus :math:`\lambda_V V(s)`, the policy's value.

The guide only reorders, prunes and proposes targets: every transition still comes from
:func:`~mc_gym.planning.apply_move`, so a guided plan is as valid as an unguided one.
:meth:`SearchGuide.search_options` adds partial expansion in the guide's order: a
stance's expansion stops at its first new child, which is followed (the policy's
greedy rollout), the stance waiting with its other moves in case it is needed again.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np

from mc_gym.agents.algorithms import ModelCard, check_spaces, load_model, wrap
from mc_gym.agents.demonstrations import make_task
from mc_gym.agents.evaluation import ModelPolicy
from mc_gym.agents.feasibility import FeasibilityModel
from mc_gym.envs.contact_env import ContactEnv
from mc_gym.envs.task_search import action_index
from mc_gym.exceptions import AgentError, InvalidActionError
from mc_gym.planning.stance_search import RankedMoves, goal_distance
from mc_gym.stance import AddContact, Move, Stance

__all__ = ["SearchGuide", "feasibility_path", "guided_task"]


def feasibility_path(model_dir: str | Path, task: str) -> Path:
    """Where a task's feasibility model lies: ``<model_dir>/<Task>-v0.feasibility.pt``."""
    return Path(model_dir) / f"{task.split('/')[-1]}.feasibility.pt"


class SearchGuide:
    """Move prior and heuristic of :class:`~mc_gym.planning.StanceSearch` from learned
    models (see the module docstring).

    Args:
        env: the task the search plans in (its scene, observation and move table).
        policy: the trained policy acting in ``env`` (:class:`ModelPolicy`), or None.
        feasibility: the feasibility model of the task, or None.
        top_k: try the k best-ranked moves of a node first (None: all, reordered).
        defer: keep the moves beyond ``top_k`` as the search's last resort, tried only
            once its queue runs dry (:class:`~mc_gym.planning.stance_search.RankedMoves`),
            instead of pruning them: the search stays complete. The defaults (3, True)
            were chosen on the validation seeds (README).
        feasibility_weight: :math:`\\lambda_f`.
        value_weight: :math:`\\lambda_V` [m per unit of return].
        progress_margin: a child up to this much [m] worse than its stance still ends
            the stance's expansion (the search's ``progress_margin``, negated).

    Attributes:
        stats: ``nodes`` ranked, ``pruned`` and ``deferred`` moves, ``proposed``
            targets.
    """

    def __init__(
        self,
        env: ContactEnv,
        policy: ModelPolicy | None = None,
        feasibility: FeasibilityModel | None = None,
        top_k: int | None = 3,
        defer: bool = True,
        feasibility_weight: float = 1.0,
        value_weight: float = 0.0,
        progress_margin: float = 0.1,
    ) -> None:
        if policy is None and feasibility is None:
            raise AgentError("a guide needs a policy, a feasibility model or both")
        if top_k is not None and top_k < 1:
            raise AgentError(f"top_k must be at least 1, got {top_k}")
        if feasibility is not None:
            _check_feasibility(feasibility, env)
        self.env, self.policy, self.feasibility = env, policy, feasibility
        self.top_k, self.defer, self.feasibility_weight = top_k, defer, feasibility_weight
        self.value_weight, self.progress_margin = value_weight, progress_margin
        self.stats = {"nodes": 0, "pruned": 0, "deferred": 0, "proposed": 0}

    @classmethod
    def load(
        cls,
        env: gym.Env,
        model: str | Path | None = None,
        feasibility: str | Path | None = None,
        **options: Any,
    ) -> SearchGuide:
        """A guide from model files: a policy (``mc-gym train`` / ``clone``) and/or a
        feasibility model (:meth:`FeasibilityModel.save`), for the task ``env``.

        Raises:
            AgentError: a model of another task or robot (the mismatch named), or a
                policy without ``FlatContactAction``.
        """
        base: ContactEnv = env.unwrapped  # type: ignore[assignment]
        task = _task_id(base)
        policy = None
        if model is not None:
            agent, card = load_model(model, task)
            wrapped = wrap(base, card.env_wrapper)
            check_spaces(agent, wrapped, str(model))
            policy = ModelPolicy(agent, wrapped)
            if policy.flat is None:
                raise AgentError(f"{model}: the guide reads FlatContactAction policies")
        learned = None if feasibility is None else FeasibilityModel.load(feasibility, task)
        return cls(base, policy, learned, **options)

    def search_options(self) -> dict[str, Any]:
        """Keywords of :class:`~mc_gym.planning.StanceSearch` (or
        :func:`~mc_gym.envs.task_search.task_search`) that make it guided."""
        return {
            "move_prior": self.move_prior,
            "heuristic": self.heuristic,
            "partial_expansion": True,
            "progress_margin": -self.progress_margin,
            "rank_by_pair": False,
        }

    def move_prior(
        self, stance: Stance, q: np.ndarray, candidates: list[Move]
    ) -> Sequence[Move] | RankedMoves:
        """The candidates ranked by :math:`r(m)`, the ``top_k`` best: first each as
        the policy would take it (an add aimed at the policy's ``where``), then the adds
        again without a target (the search's own targets), in the same order; with
        ``defer``, the others follow as the search's last resort."""
        if not candidates:
            return []
        env = self.env
        view = env.observe(stance, q)
        indices = [action_index(env, m, view.surfaces) for m in candidates]
        kept = [(m, i) for m, i in zip(candidates, indices, strict=True) if i is not None]
        if not kept:
            return []
        moves = np.array([i for _, i in kept])
        rank = np.zeros(len(kept))
        where = np.zeros((len(kept), 3), np.float32)
        if self.policy is not None:
            scores = self.policy.scores(view.observation)[moves]
            rank += scores - np.logaddexp.reduce(scores)
            proposal = self.policy.where
            if proposal is not None:
                adds = [isinstance(m, AddContact) for m, _ in kept]
                where[adds] = proposal
        if self.feasibility is not None and self.feasibility_weight:
            flat = np.asarray(gym.spaces.flatten(env.observation_space, view.observation))
            chance = self.feasibility.predict(flat, moves, where)
            rank += self.feasibility_weight * np.log(chance + 1e-6)
        order = np.argsort(-rank, kind="stable")
        self.stats["nodes"] += 1
        if self.top_k is None:
            return self._as_tried(stance, q, kept, where, order)
        best, rest = order[: self.top_k], order[self.top_k :]
        if not self.defer:
            self.stats["pruned"] += len(rest)
            return self._as_tried(stance, q, kept, where, best)
        self.stats["deferred"] += len(rest)
        return RankedMoves(
            self._as_tried(stance, q, kept, where, best),
            self._as_tried(stance, q, kept, where, rest),
        )

    def _as_tried(
        self,
        stance: Stance,
        q: np.ndarray,
        kept: list[tuple[Move, int]],
        where: np.ndarray,
        order: np.ndarray,
    ) -> list[Move]:
        """The moves ``kept[order]``: first each as the policy would take it (an add
        aimed at its ``where``, as :meth:`ContactEnv.action_for` writes that target),
        then the adds again at the search's own targets."""
        first: list[Move] = []
        then: list[Move] = []
        for j in order:
            move, index = kept[j]
            if isinstance(move, AddContact) and self.policy is not None and move.target is None:
                first.append(self._aimed(stance, q, index, where[j]))
                then.append(move)
                self.stats["proposed"] += 1
            else:
                first.append(move)
        return first + then

    def _aimed(self, stance: Stance, q: np.ndarray, index: int, where: np.ndarray) -> Move:
        """The add ``index`` aimed at the policy's ``where``, its target as the task's
        action of it decodes, so that a plan replays move for move (a ``where`` whose
        target the surface's margin clamps out of the window's box decodes to a target
        :meth:`ContactEnv.action_for` writes at the window's edge); where no action
        reproduces the target (a stone narrower than its margins clamps every
        ``where`` to about its centre), the add as decoded."""
        aimed = self.env.decode_action({"move": np.int64(index), "where": where}, stance, q)
        try:
            action = self.env.action_for(aimed, stance, q)
        except InvalidActionError:
            return aimed
        return self.env.decode_action(action, stance, q)

    def heuristic(self, stance: Stance, q: np.ndarray) -> float:
        """The search's goal distance [m], minus :math:`\\lambda_V V(s)` when weighted."""
        distance = goal_distance(self.env.robot, self.env.scene, stance, q)
        if self.policy is None or not self.value_weight:
            return distance
        return distance - self.value_weight * self.policy.value(
            self.env.observe(stance, q).observation
        )


def _task_id(env: ContactEnv) -> str:
    spec = env.spec
    if spec is None:
        raise AgentError("the guide needs a task made by gymnasium.make (its id)")
    return spec.id


def _check_feasibility(model: FeasibilityModel, env: ContactEnv) -> None:
    task = _task_id(env)
    if model.task != task:
        raise AgentError(f"a feasibility model of {model.task}, not of {task}")
    if model.robot != env.robot.name:
        raise AgentError(
            f"a feasibility model of robot {model.robot!r}, the task has {env.robot.name!r}"
        )
    moves = env.moves.size
    if model.moves != moves:
        raise AgentError(f"a feasibility model of {model.moves} moves, the task has {moves}")


def guided_task(
    model: str | Path, seed: int | None, scene: str | None = None, robot: str | None = None
) -> tuple[gym.Env, SearchGuide]:
    """The task of a model file on scene seed ``seed`` and its guide: a policy
    (``.zip``, with the feasibility model beside it when there is one) or a feasibility
    model (``.pt``) alone.

    Raises:
        AgentError: the model's task plays another scene than ``scene``, or another
            robot than ``robot``.
    """
    path = Path(model)
    policy: Path | None
    feasibility: Path | None
    if path.suffix == ".pt":
        task = FeasibilityModel.load(path).task
        env, policy, feasibility = make_task(task), None, path
    else:
        card = ModelCard.load(path)
        beside = path.with_suffix(".feasibility.pt")
        env, policy, feasibility = card.make_env(), path, beside if beside.exists() else None
    env.reset(seed=seed, options={"scene_seed": seed})
    base: ContactEnv = env.unwrapped  # type: ignore[assignment]
    task = _task_id(base)
    if scene is not None and scene != base.scene.name:
        raise AgentError(
            f"{model}: a model of {task}, whose scene is {base.scene.name}, not {scene}"
        )
    if robot is not None and robot != base.robot.name:
        raise AgentError(f"{model}: a model of {task} on robot {base.robot.name!r}, not {robot!r}")
    return env, SearchGuide.load(env, policy, feasibility)
