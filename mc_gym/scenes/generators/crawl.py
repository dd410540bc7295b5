"""``crawl``: crawl on knees and forearms (or hands) under a low table."""

from __future__ import annotations

from typing import Any

import numpy as np

from mc_gym.scenes.generators.common import FOREARMS, HANDS, KNEES, floor, uniform
from mc_gym.schema import Length, PositiveRange

MILESTONE_SPACING = 0.3  # [m] between the guide path's milestones


def crawl(
    rng: np.random.Generator,
    clearance: PositiveRange = (0.55, 0.65),
    length: Length = 1.2,
    posture: str = "all_fours",
) -> dict[str, Any]:
    """Generate a table whose underside leaves ``clearance`` above the floor.

    Args:
        rng: random generator.
        clearance: bounds of the height under the table top [m].
        length: table length along x [m].
        posture: start posture (on all fours).
    """
    under = uniform(rng, clearance)
    start_x = 0.6
    top = {
        "name": "table_top",
        "center": [start_x + length / 2, 0.0, under + 0.02],
        "size": [length, 1.2, 0.04],
    }
    legs = [
        {"name": f"leg_{i}", "center": [start_x + dx, dy, under / 2], "size": [0.05, 0.05, under]}
        for i, (dx, dy) in enumerate(
            [(0.03, 0.57), (0.03, -0.57), (length - 0.03, 0.57), (length - 0.03, -0.57)]
        )
    ]
    knees_x, goal_x = -0.3, start_x + length + 0.6
    # Guide path (§3.1): the start posture moved ahead along x, the last one's COM at the
    # goal's (the base stands about 0.15 m ahead of the knees).
    travel = goal_x - knees_x - 0.15
    milestones = [
        {"posture": posture, "offset": [float(d), 0.0, 0.0]}
        for d in np.linspace(0.0, travel, int(np.ceil(travel / MILESTONE_SPACING)) + 1)[1:]
    ]
    return {
        "surfaces": [floor((-1.0, start_x + length + 1.5), (-1.0, 1.0))],
        "milestones": milestones,
        "obstacles": [top, *legs],
        "start": {
            "posture": posture,
            # knees and forearms (or hands), as the robot's posture rests
            "contacts": {"env": "floor", "position": [knees_x, 0.1], "heading": 0.0},
        },
        "goal": {
            "robot_surfaces": KNEES,
            "surfaces": ["floor"],
            "com": {"center": [goal_x, 0.0], "radius": 0.3},
        },
        "allowed_pairs": [
            {"robot": [*KNEES, *HANDS, *FOREARMS, "left_foot", "right_foot"], "surfaces": ["floor"]}
        ],
    }
