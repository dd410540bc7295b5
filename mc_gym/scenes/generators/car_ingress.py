"""``car_ingress``: get into a car seat using the door frame and the steering wheel (Fig. 14)."""

from __future__ import annotations

from typing import Any

import numpy as np

from mc_gym.scenes.generators.common import FEET, HANDS, box_top, floor, standing_start, uniform
from mc_gym.schema import PositiveRange


def car_ingress(
    rng: np.random.Generator,
    seat_height: PositiveRange = (0.40, 0.50),
    sill_height: PositiveRange = (0.22, 0.30),
) -> dict[str, Any]:
    """Generate a car body on the robot's left (+y): sill, car floor, seat, door frame, wheel.

    Args:
        rng: random generator.
        seat_height: bounds of the seat cushion height [m].
        sill_height: bounds of the door sill height [m].
    """
    seat_z, sill_z = uniform(rng, seat_height), uniform(rng, sill_height)
    y0 = 0.45  # the car's side
    surfaces = [
        floor((-1.0, 1.5), (-1.0, y0)),
        box_top("sill", [0.2, y0 + 0.08, sill_z], [0.9, 0.16, sill_z]),
        box_top("car_floor", [0.45, y0 + 0.55, 0.12], [0.6, 0.8, 0.12]),
        box_top("seat", [-0.15, y0 + 0.55, seat_z], [0.5, 0.5, seat_z - 0.12], tags=["seat"]),
        # upper door frame: a graspable bar along x above the door opening
        box_top(
            "door_frame", [0.2, y0, 1.2], [0.9, 0.04, 0.04], tags=["graspable"], graspable=True
        ),
        # steering wheel rim, tilted towards the driver
        box_top(
            "steering_wheel",
            [0.3, y0 + 0.55, seat_z + 0.35],
            [0.05, 0.3, 0.03],
            rpy=[0.0, -0.9, 0.0],
            tags=["graspable"],
            graspable=True,
        ),
    ]
    roof = {"name": "roof", "center": [0.2, y0 + 0.55, 1.25], "size": [1.6, 1.1, 0.05]}
    pillar = {"name": "a_pillar", "center": [0.7, y0 + 0.05, 0.75], "size": [0.06, 0.08, 1.0]}
    return {
        "surfaces": surfaces,
        "obstacles": [roof, pillar],
        "start": standing_start("floor", 0.0, y=0.0),
        "goal": {"robot_surfaces": ["seat"], "surfaces": ["seat"]},
        "allowed_pairs": [
            {"robot": FEET, "surfaces": ["floor", "sill", "car_floor"]},
            {"robot": ["seat"], "surfaces": ["seat", "sill"]},
            {"robot": HANDS, "surfaces": ["door_frame", "steering_wheel", "seat"]},
        ],
    }
