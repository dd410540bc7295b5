"""Pieces shared by the scenario generators: plain dicts in the scene-file schema."""

from __future__ import annotations

from typing import Any

import numpy as np

FEET = ["left_foot", "right_foot"]
FOOT_ARCHES = ["left_foot_arch", "right_foot_arch"]
HANDS = ["left_hand", "right_hand"]
KNEES = ["left_knee", "right_knee"]
FOREARMS = ["left_forearm", "right_forearm"]


def floor(
    x: tuple[float, float], y: tuple[float, float], z: float = 0.0, mu: float = 0.8
) -> dict[str, Any]:
    """A horizontal rectangle named ``floor``."""
    return {
        "name": "floor",
        "polygon": [[x[0], y[0], z], [x[1], y[0], z], [x[1], y[1], z], [x[0], y[1], z]],
        "mu": mu,
        "tags": ["walkable"],
    }


def box_top(
    name: str,
    center: list[float] | np.ndarray,
    size: list[float] | np.ndarray,
    rpy: tuple[float, ...] | list[float] | np.ndarray = (0.0, 0.0, 0.0),
    tags: list[str] | None = None,
    mu: float = 0.8,
    graspable: bool = False,
) -> dict[str, Any]:
    """The top face of a box (``center`` is the top face's centre) as a surface."""
    return {
        "name": name,
        "box": {
            "center": [float(v) for v in center],
            "size": [float(v) for v in size],
            "rpy": [float(v) for v in rpy],
        },
        "mu": mu,
        "graspable": graspable,
        "tags": list(tags or ["walkable"]),
    }


def standing_start(surface: str, x: float, y: float = 0.1, heading: float = 0.0) -> dict[str, Any]:
    """Both feet on ``surface``, left foot at (x, y), facing ``heading``."""
    return {
        "posture": "stand",
        "contacts": [
            {"robot": "left_foot", "env": surface, "position": [x, y], "heading": heading},
            {"robot": "right_foot", "env": surface},
        ],
    }


def uniform(rng: np.random.Generator, bounds: tuple[float, float] | list[float]) -> float:
    """A draw in [low, high]."""
    low, high = bounds
    return float(rng.uniform(low, high))
