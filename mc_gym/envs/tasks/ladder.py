"""``mc_gym/Ladder-v0``: the ``ladder`` scenario as a contact task."""

from __future__ import annotations

from dataclasses import dataclass

from mc_gym.envs.contact_env import ContactEnv
from mc_gym.envs.contact_env_config import ContactEnvConfig
from mc_gym.envs.task_docs import task_docstring

__all__ = ["LadderConfig", "LadderEnv"]


@dataclass(frozen=True)
class LadderConfig(ContactEnvConfig):
    """Settings of ``mc_gym/Ladder-v0`` (see :class:`~mc_gym.envs.ContactEnvConfig`)."""

    scene: str = "ladder"


class LadderEnv(ContactEnv):
    __doc__ = task_docstring(
        task="mc_gym/Ladder-v0",
        summary="Climb a vertical ladder hand over hand, the hands grasping rungs, onto a platform (the HRP-2 ladder of the chapter).",
        start="stands on both feet in front of the ladder.",
        end="both feet are on the platform.",
        parameters="``rungs`` (6); ``spacing`` [m] ((0.24, 0.30)); ``distance`` [m] from the wall (0.35); ``width`` [m] (0.5).",
        scene="ladder",
    )

    config_class = LadderConfig
