"""Plans found and plans executed in MuJoCo per scenario, default settings (issue 18).

Each scenario is planned on ten seeds with :class:`~mc_gym.planning.StanceSearch`'s
defaults (the scene's milestones) within the scenario's time limit, and each plan
found is executed by :func:`~mc_gym.controllers.execute_plan` (FSM, whole-body QP,
centroidal MPC) — nothing set for the demo or the benchmark. The instances run in
worker processes (``MC_GYM_BENCH_WORKERS``, default 2); ``MC_GYM_BENCH_SEEDS`` (default
10) and ``MC_GYM_BENCH_SCENES`` (comma-separated, default all) make a shorter run.
"""

from __future__ import annotations

import os
from collections import Counter
from concurrent.futures import ProcessPoolExecutor

from benchmarks.search_benchmarks import TIME_LIMITS
from benchmarks.timing import Row
from mc_gym.controllers import execute_plan
from mc_gym.exceptions import McGymError
from mc_gym.planning import StanceSearch
from mc_gym.robots import load_robot
from mc_gym.scenes import load_scene
from mc_gym.sim import MujocoSim

# Targets of issue 18: plans executed (of those found) and plans found (of the seeds).
EXECUTED_GOAL = {"walk", "stairs", "stepping_stones", "tilted_spiral", "car_ingress"}


def plan_and_execute(robot_name: str, name: str, seed: int) -> dict[str, object]:
    """One instance: ``found``, ``executed``, ``steps`` and ``plan_length``, and ``reason``
    (why no plan, or why the execution stopped: the step, the move and the constraint)."""
    limit = TIME_LIMITS[name]
    row: dict[str, object] = {"scene": name, "seed": seed, "found": False, "executed": False}
    try:
        scene = load_scene(name, seed=seed, robot=robot_name)
        robot = load_robot(scene.robot)
        search = StanceSearch(robot, scene)
        plan = search.plan(time_limit=limit)
    except McGymError as error:
        return {**row, "reason": f"not planned: {error}"}
    if plan is None:
        spent, calls = search.stats["time"], int(search.stats["ik_calls"])
        if spent < limit - 1.0:
            why = f"no stance left to expand after {spent:.0f} s"
            return {**row, "reason": f"no plan: {why} ({calls} IK calls)"}
        return {**row, "reason": f"no plan in {limit:.0f} s ({calls} IK calls)"}
    result = execute_plan(MujocoSim(robot, scene), plan)
    return {
        **row,
        "found": True,
        "executed": result.success,
        "steps": result.steps,
        "plan_length": len(plan),
        "relaxed_ticks": sum(bool(families) for families in result.log["relaxed"]),
        "reason": result.reason,
    }


def execution_rows(robot_name: str = "g1", seed_count: int | None = None) -> list[Row]:
    """Per scenario: plans found over the seeds, and plans executed over those found,
    with the failures' reasons (the most frequent first)."""
    seeds = range(seed_count or int(os.environ.get("MC_GYM_BENCH_SEEDS", "10")))
    chosen = os.environ.get("MC_GYM_BENCH_SCENES")
    scenes = chosen.split(",") if chosen else list(TIME_LIMITS)
    workers = int(os.environ.get("MC_GYM_BENCH_WORKERS", "2"))
    jobs = [(robot_name, name, seed) for name in scenes for seed in seeds]
    with ProcessPoolExecutor(workers) as pool:
        results = list(pool.map(plan_and_execute, *zip(*jobs, strict=True)))
    rows = []
    for name in scenes:
        mine = [r for r in results if r["scene"] == name]
        found = [r for r in mine if r["found"]]
        executed = [r for r in found if r["executed"]]
        failures = Counter(
            f"seed {r['seed']}: {r['reason']}" if r["found"] else str(r["reason"])
            for r in mine
            if not r["executed"]
        )
        note = f"{len(found)}/{len(mine)} found, {len(executed)}/{len(found)} executed"
        if failures:
            note += "; " + "; ".join(
                f"{k}" + (f" (×{n})" if n > 1 else "") for k, n in failures.most_common(3)
            )
        goal = "≥ 90 % executed" if name in EXECUTED_GOAL else "≥ 1 executed"
        rate = len(executed) / max(len(found), 1)
        rows.append(Row(f"execute {name} plans, {robot_name}", rate, None, "", goal, note, ""))
    return rows
