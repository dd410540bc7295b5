"""Demonstrations: the stance search's plans over scene seeds, replayed through a task
and stored as a Minari dataset, with every IK-and-statics attempt of the search.

A collection folder holds, per task (``<Task>-v0`` without the namespace):

* ``plans/seed-<N>.json`` — the plan of scene seed N (a :class:`~mc_gym.planning.Plan`),
  or ``seed-<N>.none.json`` with the search's statistics when none was found in time;
* ``attempts/seed-<N>.npz`` — each IK-and-statics call of the search at a node: the
  task's flattened observation of the node, the move index and ``where`` that express
  it, and whether it succeeded (the examples of a feasibility model);
* ``minari/`` — the Minari datasets (``MINARI_DATASETS_PATH``), one per task and robot:
  each plan replayed through the task (:meth:`ContactEnv.action_for`), the actions
  the native ``Dict`` ones, the infos ``action_mask``, ``move`` (index) and
  ``failure`` (empty on every demonstrated step).

A seed already planned is skipped, so an interrupted collection resumes where it was;
the dataset is rebuilt from the plans at the end (replays are exact and cheap).
"""

from __future__ import annotations

import json
import os
import shutil
import warnings
import zipfile
from collections.abc import Callable, Iterable, Sequence
from concurrent.futures import ProcessPoolExecutor, as_completed
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np

from mc_gym.envs.contact_env import ContactEnv
from mc_gym.envs.task_search import task_search
from mc_gym.exceptions import AgentError
from mc_gym.planning.plan import Plan
from mc_gym.planning.transition import Transition
from mc_gym.schema import FieldReader
from mc_gym.stance import Stance

__all__ = [
    "collect",
    "dataset_id",
    "load_attempts",
    "load_demonstrations",
    "make_task",
    "plan_scene",
    "replay_plan",
    "task_folder",
]

STATICS = {"low_level": "statics"}


def make_task(task: str, **env_kwargs: Any) -> gym.Env:
    """``gymnasium.make(task)`` with ``low_level="statics"`` unless said otherwise; an
    unknown task id is a :class:`AgentError` naming the registered ones."""
    from mc_gym.envs import TASK_IDS

    if task not in TASK_IDS:
        raise AgentError(f"unknown task {task!r}; the tasks are {', '.join(TASK_IDS)}")
    return gym.make(task, **{**STATICS, **env_kwargs})


def task_folder(root: str | Path, task: str) -> Path:
    """The collection folder of a task: ``root/<Task>-v0``."""
    return Path(root) / task.split("/")[-1]


def dataset_id(task: str, robot: str) -> str:
    """The Minari id of a task's demonstrations: ``mc_gym/<task>/search-<robot>-v0``."""
    name = task.split("/")[-1].removesuffix("-v0").lower()
    return f"mc_gym/{name}/search-{robot}-v0"


def plan_scene(
    task: str, seed: int, time_limit: float, env_kwargs: dict[str, Any] | None = None
) -> dict[str, Any]:
    """Plan scene seed ``seed`` of a task with :func:`task_search` (a worker's job).

    Returns:
        ``seed``, ``plan`` (its JSON payload, or None), ``stats`` and ``attempts``
        (arrays ``observations`` (N, D), ``moves`` (N,), ``where`` (N, 3), ``success``).
    """
    env = make_task(task, **(env_kwargs or {}))
    base: ContactEnv = env.unwrapped  # type: ignore[assignment]
    base.reset(seed=seed, options={"scene_seed": seed})
    space = base.observation_space
    rows: dict[str, list] = {"observations": [], "moves": [], "where": [], "success": []}

    def record(stance: Stance, q: np.ndarray, transition: Transition) -> None:
        action = base.action_for(transition.move, stance, q)
        observation = base.observe(stance, q).observation
        rows["observations"].append(gym.spaces.flatten(space, observation))
        rows["moves"].append(int(action["move"]))
        rows["where"].append(action["where"])
        rows["success"].append(transition.success)

    search = task_search(base)
    plan = search.plan(time_limit=time_limit, on_transition=record)
    env.close()
    width = gym.spaces.flatdim(space)
    attempts = {
        "observations": np.array(rows["observations"], np.float32).reshape(-1, width),
        "moves": np.array(rows["moves"], np.int64),
        "where": np.array(rows["where"], np.float32).reshape(-1, 3),
        "success": np.array(rows["success"], bool),
    }
    payload = None if plan is None else plan.to_json()
    return {"seed": seed, "plan": payload, "stats": dict(search.stats), "attempts": attempts}


def _write(folder: Path, result: dict[str, Any]) -> None:
    """Store one seed's result; the plan file last, so that it marks the seed done."""
    seed = result["seed"]
    (folder / "attempts").mkdir(parents=True, exist_ok=True)
    (folder / "plans").mkdir(parents=True, exist_ok=True)
    np.savez_compressed(folder / "attempts" / f"seed-{seed}.npz", **result["attempts"])
    name = f"seed-{seed}.json" if result["plan"] else f"seed-{seed}.none.json"
    body = result["plan"] or {"seed": seed, "stats": result["stats"]}
    partial = folder / "plans" / f".{name}.part"
    partial.write_text(json.dumps(body, indent=1))
    partial.rename(folder / "plans" / name)


def pending_seeds(task: str, seeds: Iterable[int], root: str | Path) -> list[int]:
    """The seeds of ``seeds`` not yet planned in a collection folder."""
    done = _done(task_folder(root, task))
    return [s for s in seeds if s not in done]


def _done(folder: Path) -> set[int]:
    done: set[int] = set()
    for path in (folder / "plans").glob("seed-*.json"):
        done.add(_file_seed(path))
    return done


def plan_files(folder: Path, seeds: Iterable[int] | None = None) -> list[tuple[int, Path]]:
    """(seed, plan file) of the found plans in a task folder, by seed."""
    wanted = None if seeds is None else set(seeds)
    found = []
    for path in (folder / "plans").glob("seed-*.json"):
        if path.name.endswith(".none.json"):
            continue
        seed = _file_seed(path)
        if wanted is None or seed in wanted:
            found.append((seed, path))
    return sorted(found)


def collect(
    task: str,
    seeds: Sequence[int],
    root: str | Path,
    workers: int | None = None,
    time_limit: float = 60.0,
    progress: Callable[[dict[str, Any]], None] | None = None,
) -> Path:
    """Plan every seed not yet planned in worker processes, then (re)build the task's
    Minari dataset from all its plans in ``seeds``.

    Args:
        task: task id.
        seeds: scene seeds.
        root: collection folder (see the module docstring).
        workers: processes (default: the cores).
        time_limit: search budget per seed [s].
        progress: called with each seed's summary (``seed``, ``found``, ``moves``,
            ``ik_calls``, ``time``) as it finishes.

    Returns:
        The path of the Minari dataset.
    """
    make_task(task).close()  # an unknown task fails here, before any worker starts
    folder = task_folder(root, task)
    folder.mkdir(parents=True, exist_ok=True)
    todo = pending_seeds(task, seeds, root)
    workers = workers or os.cpu_count() or 1
    with ProcessPoolExecutor(max_workers=min(workers, max(len(todo), 1))) as pool:
        futures = [pool.submit(plan_scene, task, seed, time_limit) for seed in todo]
        for future in as_completed(futures):
            result = future.result()
            _write(folder, result)
            if progress is not None:
                plan = result["plan"]
                progress(
                    {
                        "seed": result["seed"],
                        "found": plan is not None,
                        "moves": 0 if plan is None else len(plan["stances"]) - 1,
                        "ik_calls": result["stats"]["ik_calls"],
                        "time": result["stats"]["time"],
                    }
                )
    return build_dataset(task, folder, seeds)


def replay_plan(env: gym.Env, plan: Plan) -> Iterable[dict[str, Any]]:
    """Replay a plan through a task, move by move (a generator of the step infos).

    Raises:
        AgentError: a move the task refuses, or an episode that does not succeed.
    """
    base: ContactEnv = env.unwrapped  # type: ignore[assignment]
    if plan.seed is None:
        raise AgentError("a plan without a scene seed cannot be replayed")
    env.reset(seed=plan.seed, options={"scene_seed": plan.seed})
    info: dict[str, Any] = {}
    for step, move in enumerate(plan.moves, 1):
        _, _, terminated, truncated, info = env.step(base.action_for(move))
        if info["failure"]:
            raise AgentError(
                f"seed {plan.seed}, move {step} ({info['move']}): {info['failure']}, {info['reason']}"
            )
        yield info
        if (terminated or truncated) and step < len(plan.moves):
            raise AgentError(f"seed {plan.seed}: the episode ended at move {step}")
    if not info.get("is_success"):
        raise AgentError(f"seed {plan.seed}: the replay did not reach the goal")


@contextmanager
def _datasets_path(path: Path) -> Any:
    old = os.environ.get("MINARI_DATASETS_PATH")
    os.environ["MINARI_DATASETS_PATH"] = str(path.resolve())
    try:
        yield
    finally:
        if old is None:
            os.environ.pop("MINARI_DATASETS_PATH", None)
        else:
            os.environ["MINARI_DATASETS_PATH"] = old


def build_dataset(task: str, folder: Path, seeds: Iterable[int] | None = None) -> Path:
    """The task's Minari dataset made anew from its plans (those of ``seeds``)."""
    import minari

    env = make_task(task)
    robot = env.unwrapped.robot.name  # type: ignore[attr-defined]
    identifier = dataset_id(task, robot)
    plans = plan_files(folder, seeds)
    if not plans:
        raise AgentError(f"{folder}: no plan to store")
    with _datasets_path(folder / "minari"):
        target = Path(folder / "minari" / identifier)
        if target.exists():
            shutil.rmtree(target)
        collector = minari.DataCollector(
            env,
            step_data_callback=_minari_step_class(),
            record_infos=True,
        )
        for _, path in plans:
            for _ in replay_plan(collector, Plan.load(path)):
                pass
        with warnings.catch_warnings():  # Minari's advice on author and links
            warnings.simplefilter("ignore", UserWarning)
            collector.create_dataset(
                dataset_id=identifier,
                eval_env=task,
                algorithm_name="StanceSearch (Algorithm 1) replayed by ContactEnv.action_for",
                author="mc_gym",
                description=f"{len(plans)} stance-search plans of {task} ({robot}), statics",
            )
        collector.close()
    return target


def _minari_step_class() -> type:
    import minari

    class MinariStep(minari.StepDataCallback):
        """Minari's step record, the infos cut to arrays (strings and name lists are
        not): the action mask, whether the move failed, and success."""

        def __call__(self, env: gym.Env, obs: Any, info: dict[str, Any], **step: Any) -> Any:
            data = super().__call__(env, obs, info, **step)
            data["info"] = {
                "action_mask": np.asarray(info["action_mask"], np.int8),
                "failure": np.int8(bool(info.get("failure"))),
                "is_success": np.bool_(info.get("is_success", False)),
            }
            return data

    return MinariStep


def load_demonstrations(task: str, root: str | Path, robot: str = "g1") -> Any:
    """The task's Minari dataset in a collection folder."""
    import minari

    folder = task_folder(root, task)
    with _datasets_path(folder / "minari"):
        try:
            return minari.load_dataset(dataset_id(task, robot))
        except FileNotFoundError as error:
            raise AgentError(f"{folder}: no dataset of {task} ({error})") from None


ATTEMPT_FIELDS = ("observations", "moves", "where", "success")


def load_attempts(task: str, root: str | Path) -> dict[str, np.ndarray]:
    """Every recorded IK-and-statics attempt of a task's collection, seeds concatenated
    (plus ``seeds``, the scene seed of each).

    Raises:
        AgentError: no attempt file, or one with a missing or malformed array (naming
            the file, the array and what is wrong).
    """
    files = sorted((task_folder(root, task) / "attempts").glob("seed-*.npz"))
    if not files:
        raise AgentError(f"{task_folder(root, task)}: no recorded attempts")
    parts = [_read_attempts(f) for f in files]
    widths = {p["observations"].shape[1] for p in parts}
    if len(widths) > 1:
        raise AgentError(f"{files[0].parent}: observations: files of widths {sorted(widths)}")
    merged = {key: np.concatenate([p[key] for p in parts]) for key in ATTEMPT_FIELDS}
    merged["seeds"] = np.concatenate(
        [np.full(len(p["moves"]), _file_seed(f)) for f, p in zip(files, parts, strict=True)]
    )
    return merged


def _file_seed(path: Path) -> int:
    """N of a collection's ``seed-N.*`` file."""
    seed = path.name.removeprefix("seed-").split(".")[0]
    if not seed.isdigit():
        raise AgentError(f"{path}: file: the name is not seed-N, got {path.name!r}")
    return int(seed)


def _read_attempts(path: Path) -> dict[str, np.ndarray]:
    """One seed's attempt arrays, checked: the four of one length, finite observations
    (N, W), move indices >= 0, ``where`` (N, 3) in [-1, 1], boolean successes."""
    reader = FieldReader(AgentError, str(path))
    try:
        with np.load(path) as stored:
            arrays = {key: stored[key] for key in stored.files}
    except (OSError, ValueError, zipfile.BadZipFile) as error:
        raise reader.error("file", f"cannot read: {error}") from None
    reader.mapping(arrays, "", ATTEMPT_FIELDS)
    length = len(reader.get(arrays, "moves", ""))
    shapes = {"observations": 2, "moves": 1, "where": 2, "success": 1}
    for key, dims in shapes.items():
        array = reader.get(arrays, key, "")
        if array.ndim != dims or len(array) != length:
            raise reader.error(
                key, f"must have {dims} dimensions and {length} rows, got {array.shape}"
            )
    observations, moves, where = arrays["observations"], arrays["moves"], arrays["where"]
    if not np.issubdtype(observations.dtype, np.floating) or not np.all(np.isfinite(observations)):
        raise reader.error("observations", "must be finite numbers")
    if not np.issubdtype(moves.dtype, np.integer) or np.any(moves < 0):
        raise reader.error("moves", f"must be move indices >= 0, got {moves[:5].tolist()}...")
    if where.shape[1:] != (3,) or not np.all(np.abs(where) <= 1.0):
        raise reader.error("where", f"must be (N, 3) in [-1, 1], got shape {where.shape}")
    if arrays["success"].dtype != bool:
        raise reader.error("success", f"must be booleans, got {arrays['success'].dtype}")
    return arrays
