"""``stairs``: 4-6 steps of random rise with a graspable handrail."""

from __future__ import annotations

from typing import Any

import numpy as np

from mc_gym.scenes.generators.common import FEET, HANDS, box_top, floor, standing_start, uniform
from mc_gym.schema import CountRange, Length, PositiveRange


def stairs(
    rng: np.random.Generator,
    steps: CountRange = (4, 6),
    rise: PositiveRange = (0.08, 0.14),
    tread: Length = 0.30,
    width: Length = 0.9,
    rail_height: Length = 0.8,
    use_handrail: bool = True,
) -> dict[str, Any]:
    """Generate a staircase along +x with a rail on its left.

    Args:
        rng: random generator.
        steps: bounds of the number of steps.
        rise: bounds of each step's rise [m].
        tread: step depth [m].
        width: step width [m].
        rail_height: rail height above the step nosings [m].
        use_handrail: whether the hands may hold the rail (False: feet only; the rail
            stays, an obstacle).
    """
    count = int(rng.integers(steps[0], steps[1] + 1))
    start_x = 0.4
    surfaces = [floor((-1.0, start_x), (-1.0, 1.0))]
    height = 0.0
    tops = []
    for k in range(count):
        height += uniform(rng, rise)
        tops.append(height)
        x = start_x + (k + 0.5) * tread
        surfaces.append(
            box_top(
                f"step_{k + 1}", [x, 0.0, height], [tread, width, height], tags=["walkable", "step"]
            )
        )
    top_x = start_x + count * tread
    surfaces.append(box_top("top", [top_x + 0.5, 0.0, height], [1.0, width, height]))
    # Rail above the nosings, from the first to the last step, on the left side.
    slope = np.arctan2(height, count * tread)
    length = np.hypot(height, count * tread) + 0.3
    middle = [start_x + 0.5 * count * tread, 0.5 * width + 0.05, 0.5 * height + rail_height + 0.02]
    surfaces.append(
        box_top(
            "handrail",
            middle,
            [length, 0.04, 0.04],
            rpy=[0.0, -slope, 0.0],
            tags=["graspable"],
            graspable=True,
        )
    )
    rail_y = 0.5 * width + 0.05
    posts = [
        {
            "name": "post_bottom",
            "center": [start_x, rail_y, 0.5 * rail_height],
            "size": [0.04, 0.04, rail_height],
        },
        {
            "name": "post_top",
            "center": [top_x, rail_y, height + 0.5 * rail_height],
            "size": [0.04, 0.04, rail_height],
        },
    ]
    # Guide path (§3.1): standing above each step, then on the top platform.
    milestones = [
        {"posture": "stand", "offset": [start_x + (k + 0.5) * tread, 0.0, float(tops[k])]}
        for k in range(count)
    ]
    milestones.append({"posture": "stand", "offset": [top_x + 0.3, 0.0, height]})
    return {
        "surfaces": surfaces,
        "obstacles": posts,
        "milestones": milestones,
        "start": standing_start("floor", 0.0),
        "goal": {"robot_surfaces": FEET, "surfaces": ["top"]},
        "allowed_pairs": [
            {"robot": FEET, "tags": ["walkable"]},
            *([{"robot": HANDS, "surfaces": ["handrail"]}] if use_handrail else []),
        ],
    }
