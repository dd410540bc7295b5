"""The learned policy beside the stance search on held-out scene seeds, same seeds, same
run: success and wall time per instance, as a CSV (a row as each instance finishes; a
rerun skips the rows already there) and a Markdown table.

    python agents/heldout.py --task mc_gym/Stairs-v0 --model models/Stairs-v0.zip \\
        --seeds 5000:5050 --out results/heldout
"""

from __future__ import annotations

import argparse
import csv
import sys
import time
from concurrent.futures import ProcessPoolExecutor, as_completed
from pathlib import Path

from mc_gym.agents.algorithms import load_model
from mc_gym.agents.demonstrations import make_task
from mc_gym.agents.evaluation import run_episode
from mc_gym.agents.progress import progress_bar, seed_range
from mc_gym.envs.task_search import task_search

COLUMNS = ["planner", "task", "seed", "success", "wall_time", "ik_calls", "moves"]


def instance(planner: str, task: str, seed: int, model: str, time_limit: float) -> dict:
    """One planner on one scene seed."""
    if planner == "policy":
        agent, card = load_model(model, task)
        result = run_episode(agent, card, seed)
        return {"planner": planner, "task": task, "seed": seed, "success": result.success,
                "wall_time": result.wall_time, "ik_calls": result.decisions,
                "moves": result.moves}  # fmt: skip
    env = make_task(task)
    env.reset(seed=seed, options={"scene_seed": seed})
    started = time.perf_counter()
    search = task_search(env.unwrapped)
    plan = search.plan(time_limit=time_limit)
    return {"planner": planner, "task": task, "seed": seed, "success": plan is not None,
            "wall_time": time.perf_counter() - started, "ik_calls": search.stats["ik_calls"],
            "moves": 0 if plan is None else len(plan)}  # fmt: skip


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--task", required=True)
    parser.add_argument("--model", required=True)
    parser.add_argument("--seeds", type=seed_range, required=True)
    parser.add_argument("--out", default="results/heldout")
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--time-limit", type=float, default=60.0, help="search budget [s]")
    args = parser.parse_args(argv)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    table = out / f"{args.task.split('/')[-1]}.csv"
    done = set()
    if table.exists():
        done = {(r["planner"], int(r["seed"])) for r in csv.DictReader(table.open())}
    else:
        table.write_text(",".join(COLUMNS) + "\n")
    todo = [(p, s) for s in args.seeds for p in ("policy", "search") if (p, s) not in done]
    with ProcessPoolExecutor(args.workers) as pool, progress_bar(len(todo), args.task) as bar:
        futures = [
            pool.submit(instance, p, args.task, s, args.model, args.time_limit) for p, s in todo
        ]
        for future in as_completed(futures):
            row = future.result()
            with table.open("a", newline="") as file:
                csv.DictWriter(file, fieldnames=COLUMNS).writerow(row)
            bar.update()
    rows = [r for r in csv.DictReader(table.open()) if int(r["seed"]) in set(args.seeds)]
    print("| planner | success | wall time per solved instance [s] | IK calls per instance |")
    print("|---|---|---|---|")
    for planner in ("search", "policy"):
        mine = [r for r in rows if r["planner"] == planner]
        solved = [r for r in mine if r["success"] == "True"]
        wall = sum(float(r["wall_time"]) for r in mine) / max(len(solved), 1)
        calls = sum(float(r["ik_calls"]) for r in mine) / max(len(mine), 1)
        print(f"| {planner} | {len(solved)}/{len(mine)} | {wall:.2f} | {calls:.0f} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
