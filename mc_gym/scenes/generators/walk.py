"""``walk``: flat floor, goal 3 m ahead, optional box obstacles to walk around."""

from __future__ import annotations

from typing import Annotated, Any

import numpy as np

from mc_gym.scenes.generators.common import FEET, floor, standing_start
from mc_gym.schema import Bounds, Length


def walk(
    rng: np.random.Generator,
    distance: Length = 3.0,
    obstacles: Annotated[int, Bounds(0, 100)] = 0,
) -> dict[str, Any]:
    """Generate the walk scene.

    Args:
        rng: random generator.
        distance: goal distance ahead [m].
        obstacles: number of knee-high boxes placed at random between start and goal.
    """
    boxes = []
    for index in range(int(obstacles)):
        x = float(rng.uniform(0.8, distance - 0.5))
        y = float(rng.uniform(-0.6, 0.6))
        boxes.append({"name": f"box_{index}", "center": [x, y, 0.2], "size": [0.3, 0.3, 0.4]})
    return {
        "surfaces": [floor((-1.0, distance + 1.0), (-1.5, 1.5))],
        "obstacles": boxes,
        "start": standing_start("floor", 0.0),
        "goal": {
            "robot_surfaces": FEET,
            "surfaces": ["floor"],
            "com": {"center": [distance, 0.0], "radius": 0.3},
        },
        "allowed_pairs": [{"robot": FEET, "tags": ["walkable"]}],
    }
