"""Train the feasibility model of each task on its recorded IK-and-statics attempts, the
last quarter of the collection's seeds held out, and print its held-out figures.

    python agents/feasibility.py --tasks mc_gym/Walk-v0 mc_gym/Stairs-v0 --data datasets --out models
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

from mc_gym.agents.demonstrations import load_attempts, make_task
from mc_gym.agents.feasibility import train_feasibility


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--tasks", nargs="+", required=True)
    parser.add_argument("--data", default="datasets", help="collection folder")
    parser.add_argument("--out", default="models", help="folder of <Task>-v0.feasibility.pt")
    parser.add_argument("--heldout", type=float, default=0.25, help="share of seeds held out")
    parser.add_argument("--epochs", type=int, default=40)
    args = parser.parse_args(argv)
    print("| task | attempts (train / held out) | success rate | ROC AUC | precision | recall |")
    print("|---|---|---|---|---|---|")
    for task in args.tasks:
        attempts = load_attempts(task, args.data)
        seeds = np.unique(attempts["seeds"])
        heldout = seeds[len(seeds) - max(1, round(args.heldout * len(seeds))) :]
        env = make_task(task)
        base = env.unwrapped
        moves = int(base.action_space["move"].n)  # type: ignore[index]
        robot = base.robot.name  # type: ignore[attr-defined]
        model = train_feasibility(attempts, task, robot, moves, heldout, epochs=args.epochs)
        env.close()
        path = model.save(Path(args.out) / f"{task.split('/')[-1]}.feasibility.pt")
        m = model.metrics
        trained = len(attempts["seeds"]) - m["examples"]
        auc = "undefined (one class)" if m["roc_auc"] is None else f"{m['roc_auc']:.3f}"
        print(
            f"| `{task}` | {trained} / {m['examples']} (seeds {heldout[0]}–{heldout[-1]}) | "
            f"{m['success_rate']:.2f} | {auc} | {m['precision']:.3f} | "
            f"{m['recall']:.3f} |",
            flush=True,
        )
        print(f"wrote {path}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
