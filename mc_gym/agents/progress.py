"""Progress bars of the long jobs (readable in a log too) and seed ranges ``A:B``."""

from __future__ import annotations

import argparse
import sys
from typing import Any

__all__ = ["progress_bar", "seed_range"]


def progress_bar(total: int, description: str) -> Any:
    """A tqdm bar; outside a terminal it prints a line every 10 s instead of redrawing."""
    from tqdm import tqdm

    terminal = sys.stderr.isatty()
    return tqdm(
        total=total,
        desc=description,
        mininterval=0.5 if terminal else 10.0,
        dynamic_ncols=terminal,
        ascii=not terminal,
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
