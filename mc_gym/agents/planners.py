"""The planners of the comparison, each on one scene seed of a task, each giving a
:class:`~mc_gym.planning.Plan` (or none) and its IK-and-statics calls:

* ``search``: the best-first stance search (:func:`~mc_gym.envs.task_search.task_search`);
* ``guided``: the same search guided by the task's policy and feasibility model, or
  by the feasibility model alone where the task has no policy
  (:class:`~mc_gym.agents.guide.SearchGuide`);
* ``policy``: the trained policy's greedy episode (:func:`~mc_gym.agents.evaluation.run_episode`),
  its stances as the plan;
* ``random``: uniform moves among the allowed ones (:class:`~mc_gym.envs.policies.RandomPolicy`).

A policy decision is one IK-and-statics solve, as a search's expansion try is.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import gymnasium as gym

from mc_gym.agents.algorithms import load_model
from mc_gym.agents.demonstrations import make_task
from mc_gym.agents.evaluation import run_episode
from mc_gym.agents.guide import SearchGuide, feasibility_path
from mc_gym.envs.contact_env import ContactEnv
from mc_gym.envs.policies import RandomPolicy
from mc_gym.envs.task_search import task_search
from mc_gym.exceptions import AgentError
from mc_gym.planning.plan import Plan
from mc_gym.scenes import scene_reference

__all__ = ["PLANNERS", "PlannerResult", "StanceRecorder", "model_path", "run_planner"]

PLANNERS = ("search", "guided", "policy", "random")


@dataclass
class PlannerResult:
    """What a planner gave on one instance."""

    plan: Plan | None
    ik_calls: int
    wall_time: float  # [s]


def model_path(model_dir: str | Path, task: str) -> Path:
    """A task's policy in the model folder: ``<model_dir>/<Task>-v0.zip``."""
    return Path(model_dir) / f"{task.split('/')[-1]}.zip"


class StanceRecorder:
    """Called with the task after its reset and each move that did not fail: the
    stances and configurations of the episode, as a plan once the goal is reached."""

    def __init__(self) -> None:
        self.stances: list[Any] = []
        self.configurations: list[Any] = []
        self.env: ContactEnv | None = None

    def __call__(self, env: ContactEnv) -> None:
        self.env = env
        self.stances.append(env.stance)
        self.configurations.append(env.q.copy())

    def plan(self, stats: dict[str, Any]) -> Plan | None:
        """The episode's plan when its last stance reaches the goal, else None."""
        env = self.env
        if env is None or not env.scene.goal_reached(self.stances[-1], self.configurations[-1]):
            return None
        scene = env.scene
        return Plan(
            scene_reference(scene),
            scene.seed,
            env.robot.name,
            list(self.stances),
            list(self.configurations),
            stats,
            dict(scene.parameters),
        )


def run_planner(
    planner: str,
    task: str,
    seed: int,
    model_dir: str | Path = "models",
    time_limit: float = 60.0,
    guide_options: dict[str, Any] | None = None,
) -> PlannerResult:
    """One planner on scene seed ``seed`` of ``task`` (``time_limit`` [s]: the searches'
    budget and the random walk's).

    Raises:
        AgentError: an unknown planner, or a model missing from ``model_dir``.
    """
    if planner not in PLANNERS:
        raise AgentError(f"unknown planner {planner!r}; the planners are {', '.join(PLANNERS)}")
    started = time.perf_counter()
    if planner == "policy":
        agent, card = load_model(_existing(model_path(model_dir, task)), task)
        recorder = StanceRecorder()
        result = run_episode(agent, card, seed, on_step=recorder)
        stats = {"ik_calls": result.decisions, "time": result.wall_time}
        plan = recorder.plan(stats) if result.success else None
        return PlannerResult(plan, result.decisions, time.perf_counter() - started)
    if planner == "random":
        return _random_walk(task, seed, time_limit, started)
    if planner == "search":
        env = make_task(task)
        env.reset(seed=seed, options={"scene_seed": seed})
        search = task_search(env.unwrapped)  # type: ignore[arg-type]
    else:
        env, guide = _guide(task, seed, model_dir, guide_options or {})
        search = task_search(env.unwrapped, **guide.search_options())  # type: ignore[arg-type]
    plan = search.plan(time_limit=time_limit)
    env.close()
    return PlannerResult(plan, int(search.stats["ik_calls"]), time.perf_counter() - started)


def _guide(
    task: str, seed: int, model_dir: str | Path, options: dict[str, Any]
) -> tuple[gym.Env, SearchGuide]:
    """The task on scene seed ``seed`` and its guide: the policy of ``model_dir`` with
    the feasibility model beside it when there is one, else the feasibility model alone
    (a task with no trained policy, guided by its recorded attempts)."""
    policy, feasibility = model_path(model_dir, task), feasibility_path(model_dir, task)
    trained = policy if policy.exists() else None
    learned = feasibility if feasibility.exists() else None
    if trained is not None:
        _, card = load_model(trained, task)
        env = card.make_env()
    elif learned is not None:
        env = make_task(task)
    else:
        raise AgentError(
            f"{policy}: no such model, nor {feasibility.name} beside it "
            "(train one with mc-gym train or clone, or agents/feasibility.py)"
        )
    env.reset(seed=seed, options={"scene_seed": seed})
    guide = SearchGuide.load(env, trained, learned, **options)
    return env, guide


def _existing(path: Path) -> Path:
    if not path.exists():
        raise AgentError(f"{path}: no such model (train one with mc-gym train or clone)")
    return path


def _random_walk(task: str, seed: int, time_limit: float, started: float) -> PlannerResult:
    """Uniform allowed moves until the episode ends or ``time_limit`` passes."""
    env = make_task(task)
    base: ContactEnv = env.unwrapped  # type: ignore[assignment]
    policy = RandomPolicy(seed)
    recorder = StanceRecorder()
    _, info = env.reset(seed=seed, options={"scene_seed": seed})
    policy.reset(base)
    recorder(base)
    decisions, done = 0, False
    while not done and time.perf_counter() - started < time_limit:
        action = policy(base, info)
        if action is None:
            break
        _, _, terminated, truncated, info = env.step(action)
        decisions += 1
        if not info["failure"]:
            recorder(base)
        done = terminated or truncated
    wall = time.perf_counter() - started
    plan = recorder.plan({"ik_calls": decisions, "time": wall}) if info["is_success"] else None
    env.close()
    return PlannerResult(plan, decisions, wall)
