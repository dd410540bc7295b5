"""``tilted_spiral``: a circular staircase with steps tilted up to about 15 degrees (Fig. 18)."""

from __future__ import annotations

from typing import Any

import numpy as np

from mc_gym.scenes.generators.common import FEET, box_top, floor, standing_start, uniform
from mc_gym.schema import Count, Length, NonNegativeFloat, PositiveRange


def tilted_spiral(
    rng: np.random.Generator,
    steps: Count = 7,
    radius: Length = 1.0,
    angle_step: Length = 0.38,
    rise: PositiveRange = (0.06, 0.10),
    tilt: NonNegativeFloat = 0.26,
) -> dict[str, Any]:
    """Generate steps along a circle of centre (0, radius), turning left.

    Args:
        rng: random generator.
        steps: number of steps.
        radius: radius of the step centres [m].
        angle_step: angle between consecutive steps [rad].
        rise: bounds of each step's rise [m].
        tilt: largest tilt of a step [rad].
    """
    start_x = -0.25
    surfaces = [floor((-0.8, 0.25), (-0.6, 0.6))]
    # Guide path (§3.1): standing over each step's centre, facing along the spiral.
    milestones = []
    height = 0.0
    for k in range(1, int(steps) + 1):
        theta = k * angle_step
        center = [radius * np.sin(theta), radius - radius * np.cos(theta)]
        height += uniform(rng, rise)
        angle, direction = uniform(rng, (0.0, tilt)), uniform(rng, (-np.pi, np.pi))
        rpy = [angle * np.cos(direction), angle * np.sin(direction), theta]
        surfaces.append(
            box_top(
                f"step_{k}",
                [*center, height],
                [0.34, 0.55, height + 0.05],
                rpy=rpy,
                tags=["walkable", "step"],
            )
        )
        milestones.append(_standing(center, height, theta, start_x))
    theta = (int(steps) + 1.3) * angle_step
    center = [(radius + 0.1) * np.sin(theta), radius - (radius + 0.1) * np.cos(theta)]
    surfaces.append(
        box_top("landing", [*center, height], [0.7, 0.8, height + 0.05], rpy=[0.0, 0.0, theta])
    )
    milestones.append(_standing(center, height, theta, start_x))
    return {
        "surfaces": surfaces,
        "milestones": milestones,
        "start": standing_start("floor", start_x),
        "goal": {"robot_surfaces": FEET, "surfaces": ["landing"]},
        "allowed_pairs": [{"robot": FEET, "tags": ["walkable"]}],
    }


def _standing(center: list[float], height: float, heading: float, start_x: float) -> dict[str, Any]:
    """A milestone: the standing posture over ``center`` at ``height``, facing ``heading``
    (the offset is from the start's feet, at x = ``start_x``)."""
    return {
        "posture": "stand",
        "offset": [float(center[0]) - start_x, float(center[1]), float(height)],
        "heading": float(heading),
    }
