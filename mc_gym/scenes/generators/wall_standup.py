"""``wall_standup``: stand up from sitting on the floor, a wall at hand (Fig. 16)."""

from __future__ import annotations

from typing import Any

import numpy as np

from mc_gym.scenes.generators.common import FEET, HANDS, KNEES, floor, uniform
from mc_gym.schema import PositiveRange


def wall_standup(
    rng: np.random.Generator, wall_offset: PositiveRange = (0.40, 0.55)
) -> dict[str, Any]:
    """Generate the floor and a wall on the robot's left.

    Args:
        rng: random generator.
        wall_offset: bounds of the wall's distance from the seat's centre line [m].
    """
    y = uniform(rng, wall_offset)
    wall = {
        "name": "wall",
        # vertical, facing the robot (normal -y), from x = -1 to 1.5, up to 1.6 m
        "polygon": [[-1.0, y, 0.0], [1.5, y, 0.0], [1.5, y, 1.6], [-1.0, y, 1.6]],
        "mu": 0.7,
        "tags": ["wall"],
        "thickness": 0.1,
    }
    return {
        "surfaces": [floor((-1.2, 1.5), (-1.2, y)), wall],
        "start": {
            "posture": "sit",
            "contacts": [
                {"robot": "seat", "env": "floor", "position": [0.0, 0.0], "heading": 0.0},
                {"robot": "left_foot", "env": "floor"},
                {"robot": "right_foot", "env": "floor"},
            ],
        },
        "goal": {
            "robot_surfaces": FEET,
            "surfaces": ["floor"],
            "exclusive": True,
            "com": {"min_height": 0.55},
        },
        "allowed_pairs": [
            {"robot": [*FEET, *KNEES, "seat"], "surfaces": ["floor"]},
            {"robot": HANDS, "surfaces": ["floor", "wall"]},
        ],
    }
