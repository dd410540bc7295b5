"""Learning curves of training runs: the validation success rate (greedy episodes on the
validation seeds) and the training episodes' mean return, against decisions.

    python agents/plot_curves.py runs/ppo-*-s0 -o docs/learning_curves.png
"""

from __future__ import annotations

import argparse
import csv
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
from tensorboard.backend.event_processing.event_accumulator import EventAccumulator


def _returns(run: Path) -> tuple[list[int], list[float]]:
    steps: list[int] = []
    values: list[float] = []
    for events in sorted((run / "tb").rglob("events.out.tfevents.*")):
        accumulator = EventAccumulator(str(events))
        accumulator.Reload()
        if "rollout/ep_rew_mean" in accumulator.Tags()["scalars"]:
            for event in accumulator.Scalars("rollout/ep_rew_mean"):
                steps.append(event.step)
                values.append(event.value)
    return steps, values


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("runs", nargs="+", type=Path, help="run folders (mc-gym train)")
    parser.add_argument("-o", "--output", default="docs/learning_curves.png")
    args = parser.parse_args(argv)
    figure, (success, returns) = plt.subplots(1, 2, figsize=(11, 4))
    for run in args.runs:
        label = run.name
        rows = (
            list(csv.DictReader((run / "evaluations.csv").open()))
            if (run / "evaluations.csv").exists()
            else []
        )
        if rows:
            success.plot([int(r["timesteps"]) for r in rows],
                         [100 * float(r["success_rate"]) for r in rows], marker="o", label=label)  # fmt: skip
        steps, values = _returns(run)
        if steps:
            returns.plot(steps, values, label=label)
    success.set(xlabel="training decisions", ylabel="validation success [%]", ylim=(0, 105),
                title="greedy episodes, validation seeds 4900-4909")  # fmt: skip
    returns.set(
        xlabel="training decisions", ylabel="mean episode return", title="training episodes"
    )
    for axis in (success, returns):
        axis.grid(alpha=0.3)
        axis.legend(fontsize=7)
    figure.tight_layout()
    Path(args.output).parent.mkdir(parents=True, exist_ok=True)
    figure.savefig(args.output, dpi=110)
    print(f"wrote {args.output}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
