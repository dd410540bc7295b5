"""``cargo_bay``: a confined aircraft bay: low ceiling, uneven floor, hand supports on frames (§6.1)."""

from __future__ import annotations

from typing import Any

import numpy as np

from mc_gym.scenes.generators.common import (
    FEET,
    HANDS,
    KNEES,
    box_top,
    floor,
    standing_start,
    uniform,
)
from mc_gym.schema import Count, Length, NonNegativeFloat, PositiveRange


def cargo_bay(
    rng: np.random.Generator,
    ceiling: PositiveRange = (0.95, 1.1),
    panels: Count = 5,
    tilt: NonNegativeFloat = 0.12,
    frame_spacing: Length = 0.5,
) -> dict[str, Any]:
    """Generate a bay entered along +x: floor panels, frames with hand supports, a low ceiling.

    Args:
        rng: random generator.
        ceiling: bounds of the ceiling height inside the bay [m].
        panels: number of floor panels inside the bay.
        tilt: largest panel tilt [rad].
        frame_spacing: distance between structural frames [m].
    """
    height = uniform(rng, ceiling)
    entry, start_x = 0.4, -0.3
    surfaces = [floor((-1.0, entry), (-0.8, 0.8))]
    # Guide path (§3.1): crouched (the pelvis 0.32 m lower than standing) before the
    # entry, then over each panel; offsets from the start base put the COM at x.
    milestones = [{"posture": "crouch", "offset": [entry - 0.15 - start_x - 0.06, 0.0, -0.32]}]
    for k in range(int(panels)):
        x = entry + 0.2 + 0.4 * k
        rpy = [uniform(rng, (-tilt, tilt)), uniform(rng, (-tilt, tilt)), 0.0]
        top = uniform(rng, (0.0, 0.06))
        surfaces.append(
            box_top(
                f"panel_{k + 1}",
                [x, 0.0, top],
                [0.38, 1.0, 0.1],
                rpy=rpy,
                tags=["walkable", "panel"],
            )
        )
        milestones.append({"posture": "crouch", "offset": [x - start_x - 0.06, 0.0, top - 0.32]})
    end = entry + 0.4 * int(panels)
    obstacles = [
        {
            "name": "ceiling",
            "center": [(entry + end) / 2, 0.0, height + 0.05],
            "size": [end - entry, 1.6, 0.1],
        }
    ]
    frames = int((end - entry) // frame_spacing) + 1
    for k in range(frames):
        x = entry + 0.1 + k * frame_spacing
        for side, s in (("left", 1.0), ("right", -1.0)):
            # a vertical hand support on the frame, facing the bay's centre line
            surfaces.append(
                {
                    "name": f"frame_{k + 1}_{side}",
                    "polygon": [
                        [x - 0.05, s * 0.6, 0.3],
                        [x + 0.05, s * 0.6, 0.3],
                        [x + 0.05, s * 0.6, height - 0.1],
                        [x - 0.05, s * 0.6, height - 0.1],
                    ],
                    "normal": [0.0, -s, 0.0],
                    "tags": ["frame"],
                    "thickness": 0.04,
                }
            )
    return {
        "surfaces": surfaces,
        "obstacles": obstacles,
        "milestones": milestones,
        "start": standing_start("floor", start_x),
        "goal": {
            "robot_surfaces": [],
            "surfaces": [f"panel_{int(panels)}"],
            "com": {"center": [end - 0.2, 0.0], "radius": 0.3},
        },
        "allowed_pairs": [
            {"robot": [*FEET, *KNEES], "tags": ["walkable"]},
            {"robot": HANDS, "tags": ["frame", "panel"]},
        ],
    }
