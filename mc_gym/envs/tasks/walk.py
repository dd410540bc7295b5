"""``mc_gym/Walk-v0``: the ``walk`` scenario as a contact task."""

from __future__ import annotations

from dataclasses import dataclass

from mc_gym.envs.contact_env import ContactEnv
from mc_gym.envs.contact_env_config import ContactEnvConfig
from mc_gym.envs.task_docs import task_docstring

__all__ = ["WalkConfig", "WalkEnv"]


@dataclass(frozen=True)
class WalkConfig(ContactEnvConfig):
    """Settings of ``mc_gym/Walk-v0`` (see :class:`~mc_gym.envs.ContactEnvConfig`)."""

    scene: str = "walk"


class WalkEnv(ContactEnv):
    __doc__ = task_docstring(
        task="mc_gym/Walk-v0",
        summary="Walk 3 m across a flat floor, optionally around box obstacles: the simplest task, two feet on one surface.",
        start="stands on both feet at the origin, facing +x.",
        end="the COM is within 0.3 m of the goal point 3 m ahead, both feet on the floor.",
        parameters="``distance`` [m] to the goal (3.0); ``obstacles``, boxes to walk around (0).",
        scene="walk",
    )

    config_class = WalkConfig
