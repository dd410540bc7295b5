"""Collect stance-search demonstrations of tasks as Minari datasets.

    python agents/collect.py --tasks mc_gym/Stairs-v0 --seeds 1000:1060 --out datasets

Resumable: a seed already planned under ``--out`` is skipped.
"""

from __future__ import annotations

import argparse
import sys

from mc_gym.agents.demonstrations import collect, pending_seeds
from mc_gym.agents.progress import progress_bar, seed_range


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--tasks", nargs="+", required=True, help="task ids")
    parser.add_argument("--seeds", type=seed_range, required=True, help="scene seeds A:B")
    parser.add_argument("--out", default="datasets", help="collection folder")
    parser.add_argument("--workers", type=int, default=None, help="processes (default: cores)")
    parser.add_argument("--time-limit", type=float, default=60.0, help="search budget [s]")
    args = parser.parse_args(argv)
    for task in args.tasks:
        todo = len(pending_seeds(task, args.seeds, args.out))
        with progress_bar(
            todo, f"collect {task} ({len(args.seeds) - todo} seeds done before)"
        ) as bar:

            def report(done: dict, bar=bar) -> None:
                found = f"{done['moves']} moves" if done["found"] else "no plan"
                bar.set_postfix_str(
                    f"seed {done['seed']}: {found}, {done['ik_calls']:.0f} IK calls, "
                    f"{done['time']:.1f} s"
                )
                bar.update()

            path = collect(task, args.seeds, args.out, args.workers, args.time_limit, report)
        print(f"{task}: wrote {path}", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
