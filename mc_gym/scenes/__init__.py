"""Scenes: environment surfaces, obstacles and the scenario library."""

from mc_gym.scenes.env_surface import Box, EnvSurface
from mc_gym.scenes.loader import list_scenes, load_scene, scene_reference
from mc_gym.scenes.scene import Goal, Scene

__all__ = ["Box", "EnvSurface", "Goal", "Scene", "list_scenes", "load_scene", "scene_reference"]
