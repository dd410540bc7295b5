"""Progress bars of the search and of an execution, fed by their callbacks.

A search reports after each expansion (:meth:`~mc_gym.planning.StanceSearch.plan`'s
``progress``), an execution at each step and control tick
(:func:`~mc_gym.controllers.execute_plan`'s ``on_step`` and ``on_tick``); both bars
use :func:`~mc_gym.agents.progress.progress_bar`, one line every few seconds in a log.
"""

from __future__ import annotations

import time
from typing import Any

from mc_gym.agents.progress import progress_bar

__all__ = ["ExecutionProgress", "SearchProgress"]

_TICKS_PER_LOOK = 50  # control ticks between two updates of an execution's bar


class SearchProgress:
    """A bar over a search's time budget: expanded stances, IK calls, best distance.

    Args:
        time_limit: the search budget [s] (the bar's total).
        description: in front of the bar.
    """

    def __init__(self, time_limit: float, description: str = "plan") -> None:
        self.bar = progress_bar(
            time_limit,
            description,
            unit="s",
            bar_format="{desc}: {n:.0f}/{total:.0f} s of the budget |{bar}|{postfix}",
        )

    def __call__(self, stats: dict[str, float]) -> None:
        self.bar.n = min(float(stats["time"]), self.bar.total)
        self.bar.set_postfix_str(
            f"expanded {stats['expanded']:.0f}, IK calls {stats['ik_calls']:.0f}, "
            f"best distance {stats['best_distance']:.2f} m",
            refresh=False,
        )
        self.bar.update(0)  # prints at most every mininterval

    def close(self) -> None:
        """End the bar's line."""
        self.bar.close()


class ExecutionProgress:
    """A bar over a plan's steps: the step and its move, simulated time, real-time factor.

    Pass :meth:`on_step` as ``execute_plan``'s ``on_step`` and the object itself as (or
    inside) its ``on_tick``.

    Args:
        steps: the plan's transitions (the bar's total).
        description: in front of the bar.
    """

    def __init__(self, steps: int, description: str = "execute") -> None:
        self.bar = progress_bar(steps, description, unit="step")
        self.move = ""
        self._started = time.perf_counter()
        self._ticks = 0

    def on_step(self, step: int, move: str) -> None:
        """A plan step starts: ``step - 1`` steps are done."""
        self.move = move
        self.bar.update(min(max(0, step - 1), self.bar.total) - self.bar.n)

    def __call__(self, sim: Any, t: float) -> None:
        self._ticks += 1
        if self._ticks % _TICKS_PER_LOOK:
            return
        wall = time.perf_counter() - self._started
        self.bar.set_postfix_str(
            f"{self.move}, {t:.1f} s simulated, real-time factor {t / max(wall, 1e-9):.2f}",
            refresh=False,
        )
        self.bar.update(0)

    def close(self) -> None:
        """End the bar's line."""
        self.bar.close()
