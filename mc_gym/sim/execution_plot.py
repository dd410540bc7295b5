"""A picture of an execution: the COM and the contact forces that MuJoCo measured."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

__all__ = ["execution_plot"]


def execution_plot(log: dict[str, list[Any]], path: str | Path, title: str = "") -> Path:
    """Write a PNG: COM coordinates over time (top) and each robot surface's contact
    force magnitude (bottom), from an :class:`~mc_gym.controllers.ExecutionResult` log.

    Args:
        log: the execution log (``t``, ``com``, ``forces``).
        path: output PNG file.
        title: figure title.

    Returns:
        The path written.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    t = np.asarray(log["t"])
    com = np.asarray(log["com"]).reshape(-1, 3)
    figure, (top, bottom) = plt.subplots(2, 1, figsize=(10, 6), sharex=True)
    for k, axis in enumerate("xyz"):
        top.plot(t, com[:, k], label=f"COM {axis}")
    top.set_ylabel("COM [m]")
    top.legend(loc="upper left", ncol=3)
    names = sorted({name for forces in log["forces"] for name in forces})
    for name in names:
        bottom.plot(t, [forces.get(name, 0.0) for forces in log["forces"]], label=name)
    bottom.set_ylabel("contact force [N]")
    bottom.set_xlabel("time [s]")
    bottom.legend(loc="upper left", ncol=3, fontsize="small")
    if title:
        figure.suptitle(title)
    figure.tight_layout()
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    figure.savefig(path, dpi=100)
    plt.close(figure)
    return path
