"""The comparison harness: planners × tasks × scene seeds, in worker processes or as
Ray tasks, each finished instance written at once.

Into the output folder:

* ``results.csv`` — a row per instance as it finishes: ``planner``, ``task``, ``seed``,
  ``success``, ``ik_calls``, ``wall_time`` [s], ``plan_length``, ``executed`` (empty
  unless asked), ``error`` (what an instance raised; the sweep goes on);
* ``plans/<planner>-<Task>-v0-<seed>.json`` — each plan found;
* ``summary.md`` and the plots (:mod:`mc_gym.agents.comparison_report`).

A rerun into the same folder runs only the instances without a row, so a killed sweep
resumes without redoing or duplicating rows.
"""

from __future__ import annotations

import csv
import json
import os
import socket
import traceback
from collections.abc import Callable, Iterable, Iterator, Sequence
from concurrent.futures import ProcessPoolExecutor, as_completed
from concurrent.futures.process import BrokenProcessPool
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from mc_gym.agents.planners import PLANNERS, run_planner
from mc_gym.exceptions import AgentError

__all__ = ["COLUMNS", "CompareConfig", "compare", "read_rows", "run_instance"]

COLUMNS = [
    "planner",
    "task",
    "seed",
    "success",
    "ik_calls",
    "wall_time",
    "plan_length",
    "executed",
    "error",
]


@dataclass(frozen=True)
class CompareConfig:
    """What every instance shares.

    Attributes:
        model_dir: the folder of ``<Task>-v0.zip`` policies and their feasibility models.
        time_limit: the searches' budget per instance [s].
        execute: execute each found plan in MuJoCo under the whole-body controller.
        guide_options: keywords of :class:`~mc_gym.agents.guide.SearchGuide`.
    """

    model_dir: str = "models"
    time_limit: float = 60.0
    execute: bool = False
    guide_options: dict[str, Any] = field(default_factory=dict)


def run_instance(planner: str, task: str, seed: int, config: CompareConfig) -> dict[str, Any]:
    """One planner on one scene seed: the CSV row, with the plan's JSON under ``plan``
    (None without one). What it raises becomes the row's ``error``."""
    row: dict[str, Any] = {"planner": planner, "task": task, "seed": seed, "plan": None}
    try:
        result = run_planner(
            planner, task, seed, config.model_dir, config.time_limit, config.guide_options
        )
        plan = result.plan
        row.update(
            success=plan is not None,
            ik_calls=result.ik_calls,
            wall_time=round(result.wall_time, 4),
            plan_length=0 if plan is None else len(plan),
            executed="",
            error="",
        )
        if plan is not None:
            row["plan"] = plan.to_json()
            if config.execute:
                row["executed"] = _executes(plan)
    except Exception as error:  # an instance's bug or solver crash is a row, not the end
        last = traceback.extract_tb(error.__traceback__)[-1]
        where = f"{Path(last.filename).name}:{last.lineno}"
        row.update(success=False, ik_calls="", wall_time="", plan_length="", executed="")
        row["error"] = f"{type(error).__name__}: {error} ({where})".replace("\n", " ")
    return row


def _executes(plan: Any) -> bool:
    """Whether the plan executes in MuJoCo under the whole-body controller."""
    os.environ.setdefault("MUJOCO_GL", "egl")
    from mc_gym.controllers import execute_plan
    from mc_gym.robots import load_robot
    from mc_gym.scenes import load_scene
    from mc_gym.sim import MujocoSim

    scene = load_scene(plan.scene, seed=plan.seed, robot=plan.robot, **plan.parameters)
    sim = MujocoSim(load_robot(plan.robot), scene)
    try:
        return bool(execute_plan(sim, plan).success)
    finally:
        sim.close()


def read_rows(out: str | Path) -> list[dict[str, str]]:
    """The rows of ``out/results.csv`` (none when there is no file)."""
    path = Path(out) / "results.csv"
    if not path.exists():
        return []
    with path.open(newline="") as file:
        return list(csv.DictReader(file))


def _key(planner: str, task: str, seed: int | str) -> tuple[str, str, int]:
    return planner, task, int(seed)


def plan_file(out: str | Path, planner: str, task: str, seed: int) -> Path:
    """``out/plans/<planner>-<Task>-v0-<seed>.json``."""
    return Path(out) / "plans" / f"{planner}-{task.split('/')[-1]}-{seed}.json"


def _write(out: Path, row: dict[str, Any]) -> None:
    """The plan file first, then the row: a row marks its instance done."""
    plan = row.pop("plan")
    if plan is not None:
        path = plan_file(out, row["planner"], row["task"], row["seed"])
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(json.dumps(plan, indent=1))
    table = out / "results.csv"
    new = not table.exists()
    with table.open("a", newline="") as file:
        writer = csv.DictWriter(file, fieldnames=COLUMNS)
        if new:
            writer.writeheader()
        writer.writerow(row)
        file.flush()
        os.fsync(file.fileno())


def compare(
    tasks: Sequence[str],
    seeds: Sequence[int],
    planners: Sequence[str],
    out: str | Path,
    config: CompareConfig | None = None,
    workers: int = 2,
    ray_address: str | None = None,
    progress: Callable[[dict[str, Any]], None] | None = None,
) -> list[dict[str, str]]:
    """Run every (planner, task, seed) without a row in ``out/results.csv``, task by
    task, and write each row as it finishes.

    Args:
        tasks: task ids.
        seeds: scene seeds.
        planners: of :data:`~mc_gym.agents.planners.PLANNERS`.
        out: the output folder (see the module docstring).
        config: the shared settings.
        workers: worker processes (ignored with ``ray_address``).
        ray_address: run the instances as Ray tasks on that cluster (``"auto"``: a
            local one with ``workers`` CPUs).
        progress: called with each row as it is written.

    Returns:
        All rows of ``out/results.csv``.

    Raises:
        AgentError: an unknown planner, no instance, or a Ray address that does not answer.
    """
    config = config or CompareConfig()
    unknown = sorted(set(planners) - set(PLANNERS))
    if unknown:
        raise AgentError(f"unknown planners {unknown}; the planners are {', '.join(PLANNERS)}")
    if not tasks or not seeds or not planners:
        raise AgentError("a comparison needs at least one task, seed and planner")
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    done = {_key(r["planner"], r["task"], r["seed"]) for r in read_rows(out)}
    todo = [(p, t, s) for t in tasks for s in seeds for p in planners if _key(p, t, s) not in done]
    rows = _ray_rows(todo, config, ray_address, workers) if ray_address else None
    for row in rows if rows is not None else _process_rows(todo, config, workers):
        _write(out, row)
        if progress is not None:
            progress(row)
    return read_rows(out)


def _process_rows(
    todo: list[tuple[str, str, int]], config: CompareConfig, workers: int
) -> Iterator[dict[str, Any]]:
    if not todo:
        return
    with ProcessPoolExecutor(max_workers=max(1, min(workers, len(todo)))) as pool:
        futures = [pool.submit(run_instance, p, t, s, config) for p, t, s in todo]
        for future in as_completed(futures):
            try:
                row = future.result()
            except BrokenProcessPool:
                raise AgentError(
                    "a worker process died (killed, or a crash in native code); the rows "
                    "written so far stand, a rerun resumes from them"
                ) from None
            yield row


def check_ray_address(address: str, timeout: float = 3.0) -> None:
    """Refuse, within ``timeout`` [s], a Ray address (``host:port`` or
    ``ray://host:port``) where nothing answers.

    Raises:
        AgentError: a malformed address or no answer.
    """
    host, _, port = address.removeprefix("ray://").rpartition(":")
    if not host or not port.isdigit():
        raise AgentError(f"a Ray address is host:port, ray://host:port or auto, got {address!r}")
    try:
        socket.create_connection((host, int(port)), timeout=timeout).close()
    except OSError as error:
        raise AgentError(f"no Ray cluster answers at {address} ({error})") from None


def _ray_rows(
    todo: list[tuple[str, str, int]], config: CompareConfig, address: str, workers: int
) -> Iterable[dict[str, Any]]:
    """The rows of the instances run as Ray tasks (one CPU each)."""
    try:
        import ray
    except ImportError:
        raise AgentError("--ray needs Ray: pip install 'mc_gym[cluster]'") from None
    if address != "auto":
        check_ray_address(address)
    if not ray.is_initialized():
        if address == "auto":
            ray.init(num_cpus=workers, include_dashboard=False, log_to_driver=False)
        else:
            ray.init(address=address, log_to_driver=False)
    return _ray_results(ray, todo, config)


def _ray_results(
    ray: Any, todo: list[tuple[str, str, int]], config: CompareConfig
) -> Iterator[dict[str, Any]]:
    remote = ray.remote(num_cpus=1, max_retries=0)(run_instance)
    pending = [remote.remote(p, t, s, config) for p, t, s in todo]
    while pending:
        ready, pending = ray.wait(pending, num_returns=1)
        for ref in ready:
            try:
                yield ray.get(ref)
            except ray.exceptions.RayError as error:
                raise AgentError(
                    f"a Ray worker died ({type(error).__name__}); the rows written so far "
                    "stand, a rerun resumes from them"
                ) from None
