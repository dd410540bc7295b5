"""``ladder``: a vertical ladder with graspable rungs and a platform on top (HRP-2)."""

from __future__ import annotations

from typing import Any

import numpy as np

from mc_gym.scenes.generators.common import (
    FEET,
    FOOT_ARCHES,
    HANDS,
    box_top,
    floor,
    standing_start,
    uniform,
)
from mc_gym.schema import Count, Length, PositiveRange


def ladder(
    rng: np.random.Generator,
    rungs: Count = 6,
    spacing: PositiveRange = (0.24, 0.30),
    distance: Length = 0.35,
    width: Length = 0.5,
) -> dict[str, Any]:
    """Generate a ladder in front of the robot (+x) leading to a platform.

    Args:
        rng: random generator.
        rungs: number of rungs.
        spacing: bounds of the (uniform) rung spacing [m].
        distance: distance from the start to the ladder plane [m].
        width: rung length [m].
    """
    gap = uniform(rng, spacing)
    surfaces = [floor((-1.0, distance + 0.1), (-1.0, 1.0))]
    for k in range(1, int(rungs) + 1):
        surfaces.append(
            box_top(
                f"rung_{k}",
                [distance, 0.0, k * gap],
                [0.04, width, 0.04],
                tags=["rung"],
                graspable=True,
            )
        )
    top = (int(rungs) + 1) * gap
    surfaces.append(box_top("platform", [distance + 0.6, 0.0, top], [1.0, 1.2, 0.1]))
    rails = [
        {
            "name": f"rail_{side}",
            "center": [distance, s * (width / 2 + 0.03), top / 2],
            "size": [0.05, 0.04, top],
        }
        for side, s in (("left", 1.0), ("right", -1.0))
    ]
    return {
        "surfaces": surfaces,
        "obstacles": rails,
        "start": standing_start("floor", 0.0),
        "goal": {"robot_surfaces": FEET, "surfaces": ["platform"]},
        "allowed_pairs": [
            {"robot": FEET, "surfaces": ["floor", "platform"]},
            {"robot": FOOT_ARCHES, "tags": ["rung"]},
            {"robot": HANDS, "surfaces": ["platform"], "tags": ["rung"]},
        ],
    }
