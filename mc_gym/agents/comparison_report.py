"""The comparison's report: ``summary.md`` (per task and planner: success, median IK
calls, wall time and plan length; the guided search beside the unguided one) and two
plots (success per planner and task, the distribution of IK calls)."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from mc_gym.agents.planners import PLANNERS

__all__ = ["GUIDED_TARGET", "summarise", "write_report"]

GUIDED_TARGET = 5.0  # the guided search's goal: this many times fewer IK calls (median)


def _ordered(values: Sequence[str], order: Sequence[str]) -> list[str]:
    present = list(dict.fromkeys(values))
    return [v for v in order if v in present] + [v for v in present if v not in order]


def _median(rows: list[dict[str, str]], column: str) -> float:
    values = [float(r[column]) for r in rows if r[column] not in ("", None)]
    return float(np.median(values)) if values else float("nan")


def _number(value: float) -> str:
    """A median as the table shows it: rounded, or — when there is none."""
    return "—" if np.isnan(value) else f"{value:.0f}"


def summarise(rows: list[dict[str, str]]) -> list[dict[str, Any]]:
    """One entry per (task, planner): ``instances``, ``solved``, ``executed`` (None when
    not asked), ``errors``, median ``ik_calls``, ``wall_time`` [s] (over every instance)
    and ``plan_length`` (over the solved ones)."""
    tasks = list(dict.fromkeys(r["task"] for r in rows))
    planners = _ordered([r["planner"] for r in rows], PLANNERS)
    entries = []
    for task in tasks:
        for planner in planners:
            mine = [r for r in rows if r["task"] == task and r["planner"] == planner]
            if not mine:
                continue
            solved = [r for r in mine if r["success"] == "True"]
            asked = [r for r in solved if r.get("executed") not in ("", None)]
            entries.append(
                {
                    "task": task,
                    "planner": planner,
                    "instances": len(mine),
                    "solved": len(solved),
                    "executed": sum(r["executed"] == "True" for r in asked) if asked else None,
                    "errors": sum(bool(r.get("error")) for r in mine),
                    "ik_calls": _median(mine, "ik_calls"),
                    "wall_time": _median(mine, "wall_time"),
                    "plan_length": _median(solved, "plan_length"),
                }
            )
    return entries


def _guided_lines(entries: list[dict[str, Any]]) -> list[str]:
    """The guided search against the unguided one, task by task."""
    lines = []
    for task in dict.fromkeys(str(e["task"]) for e in entries):
        by = {e["planner"]: e for e in entries if e["task"] == task}
        if "search" not in by or "guided" not in by:
            continue
        search, guided = by["search"], by["guided"]
        ratio = float(search["ik_calls"]) / max(float(guided["ik_calls"]), 1e-9)
        rate = guided["solved"] / guided["instances"], search["solved"] / search["instances"]
        met = ratio >= GUIDED_TARGET and rate[0] >= rate[1]
        lines.append(
            f"| `{task}` | {search['ik_calls']:.0f} / {guided['ik_calls']:.0f} | {ratio:.2f}× | "
            f"{search['solved']}/{search['instances']} / {guided['solved']}/{guided['instances']}"
            f" | {'met' if met else 'missed'} |"
        )
    if not lines:
        return []
    return [
        "",
        f"Guided against unguided search (target: ≥ {GUIDED_TARGET:g}× fewer IK calls, "
        "median per instance, at equal or higher success):",
        "",
        "| task | median IK calls (search / guided) | ratio | success (search / guided) | target |",
        "|---|---|---|---|---|",
        *lines,
    ]


def write_report(rows: list[dict[str, str]], out: str | Path) -> list[Path]:
    """``summary.md``, ``success.png`` and ``ik_calls.png`` in ``out``."""
    out = Path(out)
    entries = summarise(rows)
    executed = any(e["executed"] is not None for e in entries)
    header = (
        "| task | planner | success | median IK calls | median wall time [s] | median plan length |"
    )
    rule = "|---|---|---|---|---|---|"
    if executed:
        header, rule = header + " executed |", rule + "---|"
    lines = [header, rule]
    for e in entries:
        solved, n = int(e["solved"]), int(e["instances"])
        line = (
            f"| `{e['task']}` | {e['planner']} | {solved}/{n} ({100 * solved / n:.0f} %) | "
            f"{e['ik_calls']:.0f} | {e['wall_time']:.2f} | {_number(e['plan_length'])} |"
        )
        if executed:
            line += f" {e['executed'] if e['executed'] is not None else '—'}/{solved} |"
        lines.append(line)
    errors = sum(int(e["errors"]) for e in entries)
    if errors:
        lines += ["", f"{errors} instances raised (their `error` column in results.csv)."]
    lines += _guided_lines(entries)
    summary = out / "summary.md"
    summary.write_text("\n".join(lines) + "\n")
    return [summary, *_plots(rows, entries, out)]


def _plots(rows: list[dict[str, str]], entries: list[dict[str, Any]], out: Path) -> list[Path]:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    tasks = list(dict.fromkeys(str(e["task"]) for e in entries))
    planners = _ordered([str(e["planner"]) for e in entries], PLANNERS)
    width = 0.8 / len(planners)
    figure, axis = plt.subplots(figsize=(2 + 2 * len(tasks), 3.5))
    for j, planner in enumerate(planners):
        rates = []
        for task in tasks:
            match = [e for e in entries if e["task"] == task and e["planner"] == planner]
            rates.append(100 * int(match[0]["solved"]) / int(match[0]["instances"]) if match else 0)
        axis.bar(np.arange(len(tasks)) + j * width, rates, width, label=planner)
    axis.set_xticks(np.arange(len(tasks)) + 0.4 - width / 2, [t.split("/")[-1] for t in tasks])
    axis.set_ylabel("success [%]")
    axis.set_ylim(0, 120)  # room above 100 % for the legend
    axis.legend(ncols=len(planners), fontsize=8, loc="upper center")
    figure.tight_layout()
    success = out / "success.png"
    figure.savefig(success, dpi=110)
    plt.close(figure)
    figure, axes = plt.subplots(1, len(tasks), figsize=(2 + 2.5 * len(tasks), 3.5), squeeze=False)
    for axis, task in zip(axes[0], tasks, strict=True):
        data, names = [], []
        for planner in planners:
            calls = [
                float(r["ik_calls"])
                for r in rows
                if r["task"] == task and r["planner"] == planner and r["ik_calls"] not in ("", None)
            ]
            if calls:
                data.append(calls)
                names.append(planner)
        if data:
            axis.boxplot(data, tick_labels=names)
        axis.set_yscale("log")
        axis.set_title(task.split("/")[-1], fontsize=9)
        axis.tick_params(axis="x", labelsize=7)
    axes[0][0].set_ylabel("IK-and-statics calls per instance")
    figure.tight_layout()
    calls_path = out / "ik_calls.png"
    figure.savefig(calls_path, dpi=110)
    plt.close(figure)
    return [success, calls_path]
