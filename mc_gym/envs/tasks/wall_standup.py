"""``mc_gym/WallStandup-v0``: the ``wall_standup`` scenario as a contact task."""

from __future__ import annotations

from dataclasses import dataclass

from mc_gym.envs.contact_env import ContactEnv
from mc_gym.envs.contact_env_config import ContactEnvConfig
from mc_gym.envs.task_docs import task_docstring

__all__ = ["WallStandupConfig", "WallStandupEnv"]


@dataclass(frozen=True)
class WallStandupConfig(ContactEnvConfig):
    """Settings of ``mc_gym/WallStandup-v0`` (see :class:`~mc_gym.envs.ContactEnvConfig`)."""

    scene: str = "wall_standup"


class WallStandupEnv(ContactEnv):
    __doc__ = task_docstring(
        task="mc_gym/WallStandup-v0",
        summary="Stand up from sitting on the floor with a wall at hand (chapter Fig. 16): the seat, knees and hands are contacts.",
        start="sits on the floor, feet on it, the wall behind.",
        end="the robot stands on both feet only, the COM at least 0.55 m high.",
        parameters="``wall_offset`` [m] ((0.40, 0.55)).",
        scene="wall_standup",
    )

    config_class = WallStandupConfig
