"""``stepping_stones``: random patches, sizes, tilts and gaps between two platforms."""

from __future__ import annotations

from typing import Any

import numpy as np

from mc_gym.scenes.generators.common import FEET, box_top, floor, standing_start, uniform
from mc_gym.schema import CountRange, Distance, NonNegativeFloat, PositiveRange, Range


def stepping_stones(
    rng: np.random.Generator,
    stones: CountRange = (5, 8),
    size: PositiveRange = (0.22, 0.35),
    gap: Range = (0.05, 0.15),
    height: Range = (0.0, 0.12),
    tilt: NonNegativeFloat = 0.17,
    lateral: Distance = 0.12,
) -> dict[str, Any]:
    """Generate stones along +x, two abreast-ish, between a start and a goal platform.

    Args:
        rng: random generator.
        stones: bounds of the number of stones.
        size: bounds of a stone's side [m].
        gap: bounds of the gap between consecutive stones [m].
        height: bounds of a stone's top height [m].
        tilt: largest tilt of a stone [rad] (about 10 degrees).
        lateral: largest sideways offset of a stone [m].
    """
    count = int(rng.integers(stones[0], stones[1] + 1))
    surfaces = [floor((-0.8, 0.3), (-0.6, 0.6))]
    x = 0.3
    for k in range(count):
        side = uniform(rng, size)
        x += uniform(rng, gap) + side / 2
        top = uniform(rng, height)
        angle, direction = uniform(rng, (0.0, tilt)), uniform(rng, (-np.pi, np.pi))
        rpy = [angle * np.cos(direction), angle * np.sin(direction), uniform(rng, (-0.3, 0.3))]
        y = uniform(rng, (-lateral, lateral)) + (0.1 if k % 2 == 0 else -0.1)
        surfaces.append(
            box_top(
                f"stone_{k + 1}",
                [x, y, top],
                [side, side, top + 0.3],
                rpy=rpy,
                tags=["walkable", "stone"],
            )
        )
        x += side / 2
    x += uniform(rng, gap)
    surfaces.append(box_top("goal_platform", [x + 0.5, 0.0, 0.0], [1.0, 1.2, 0.3]))
    return {
        "surfaces": surfaces,
        "start": standing_start("floor", -0.2),
        "goal": {"robot_surfaces": FEET, "surfaces": ["goal_platform"]},
        "allowed_pairs": [{"robot": FEET, "tags": ["walkable"]}],
    }
