"""Progress bars of the long jobs (readable in a log too) and seed ranges ``A:B``."""

from __future__ import annotations

import argparse
import sys
from typing import Any, TextIO

__all__ = ["LOG_INTERVAL", "progress_bar", "seed_range"]

LOG_INTERVAL = 5.0  # [s] between two lines of a bar whose output is not a terminal


class _Lines:
    """A stream for tqdm outside a terminal: each refresh becomes one flushed line
    (tqdm redraws with carriage returns, which a log file would keep on one line)."""

    def __init__(self, stream: TextIO) -> None:
        self.stream = stream

    def write(self, text: str) -> int:
        line = text.replace("\r", "").rstrip()
        if line:
            self.stream.write(line + "\n")
            self.stream.flush()
        return len(text)

    def flush(self) -> None:
        self.stream.flush()


def progress_bar(total: float | None, description: str, unit: str = "it", **kwargs: Any) -> Any:
    """A tqdm bar on stderr; outside a terminal, a line every :data:`LOG_INTERVAL` s.

    Args:
        total: the count at completion (None: unknown, no ETA).
        description: what runs, in front of the bar.
        unit: what is counted (``step``, ``s``, ``seed``).
        **kwargs: passed to ``tqdm`` (e.g. ``bar_format``).
    """
    from tqdm import tqdm

    terminal = sys.stderr.isatty()
    # Updates without a count (a new figure, the same step) print too: by time only.
    kwargs.setdefault("miniters", 0)
    return tqdm(
        total=total,
        desc=description,
        unit=unit,
        file=sys.stderr if terminal else _Lines(sys.stderr),
        mininterval=0.5 if terminal else LOG_INTERVAL,
        maxinterval=LOG_INTERVAL,
        dynamic_ncols=terminal,
        ascii=not terminal,
        **kwargs,
    )


def seed_range(text: str) -> list[int]:
    """``"A:B"``: the seeds A (inclusive) to B (exclusive); ``"N"``: seed N alone."""
    try:
        if ":" not in text:
            return [int(text)]
        start, stop = (int(part) for part in text.split(":"))
    except ValueError:
        raise argparse.ArgumentTypeError(f"seeds are A:B or N, got {text!r}") from None
    if stop <= start:
        raise argparse.ArgumentTypeError(f"seeds A:B need A < B, got {text!r}")
    return list(range(start, stop))
