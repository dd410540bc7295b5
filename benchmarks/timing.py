"""Timing helpers: medians of repeated calls in one process."""

from __future__ import annotations

import time
from collections.abc import Callable
from functools import partial
from typing import Any, NamedTuple

import numpy as np


def median_time(
    function: Callable[[], Any], repeat: int = 30, number: int = 1, warmup: float = 0.3
) -> float:
    """Median wall time [s] of ``number`` calls, over ``repeat`` runs.

    Calls run for ``warmup`` seconds first, so that caches and the CPU clock settle.
    """
    start = time.perf_counter()
    while time.perf_counter() - start < warmup:
        function()
    samples = []
    for _ in range(repeat):
        start = time.perf_counter()
        for _ in range(number):
            function()
        samples.append((time.perf_counter() - start) / number)
    samples.sort()
    return samples[len(samples) // 2]


def interleaved(*functions: Callable[[], Any], rounds: int = 30, number: int = 100) -> list[float]:
    """Median times [s] of functions measured in alternating blocks (machine drift cancels)."""
    for function in functions:
        median_time(function, 1, number)
    samples: list[list[float]] = [[] for _ in functions]
    for _ in range(rounds):
        for function, times in zip(functions, samples, strict=True):
            start = time.perf_counter()
            for _ in range(number):
                function()
            times.append((time.perf_counter() - start) / number)
    return [float(np.median(times)) for times in samples]


class Row(NamedTuple):
    """One benchmark figure: ours against a peer (or a floor) as a ratio."""

    name: str
    ours: float
    peer: float | None
    peer_name: str
    goal: str
    note: str = ""
    unit: str = "time"  # "time" (seconds, printed in ms or µs), else a plain number

    @property
    def ratio(self) -> float | None:
        return None if self.peer is None else self.ours / self.peer


def _format_time(seconds: float) -> str:
    if seconds < 1e-3:
        return f"{seconds * 1e6:.1f} µs"
    return f"{seconds * 1e3:.2f} ms"


def _format_number(value: float, unit: str) -> str:
    return f"{value:.2f}{unit}"


def print_table(rows: list[Row]) -> None:
    """Print the rows as the Markdown table the README shows."""
    print("| benchmark | mc_gym | peer | ratio | goal | note |")
    print("|---|---|---|---|---|---|")
    for row in rows:
        shown = _format_time if row.unit == "time" else partial(_format_number, unit=row.unit)
        peer = f"{shown(row.peer)} ({row.peer_name})" if row.peer is not None else "—"
        ratio = f"{row.ratio:.2f}×" if row.ratio is not None else "—"
        ours = shown(row.ours) if np.isfinite(row.ours) else "—"  # not measured: see note
        print(f"| {row.name} | {ours} | {peer} | {ratio} | {row.goal} | {row.note} |")
