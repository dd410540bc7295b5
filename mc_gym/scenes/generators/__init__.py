"""Procedural scenario generators, one per file: ``f(rng, **parameters) -> scene fields``."""

from mc_gym.scenes.generators.car_ingress import car_ingress
from mc_gym.scenes.generators.cargo_bay import cargo_bay
from mc_gym.scenes.generators.crawl import crawl
from mc_gym.scenes.generators.ladder import ladder
from mc_gym.scenes.generators.stairs import stairs
from mc_gym.scenes.generators.stepping_stones import stepping_stones
from mc_gym.scenes.generators.tilted_spiral import tilted_spiral
from mc_gym.scenes.generators.walk import walk
from mc_gym.scenes.generators.wall_standup import wall_standup

__all__ = [
    "car_ingress",
    "cargo_bay",
    "crawl",
    "ladder",
    "stairs",
    "stepping_stones",
    "tilted_spiral",
    "walk",
    "wall_standup",
]
