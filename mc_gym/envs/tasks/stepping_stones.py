"""``mc_gym/SteppingStones-v0``: the ``stepping_stones`` scenario as a contact task."""

from __future__ import annotations

from dataclasses import dataclass

from mc_gym.envs.contact_env import ContactEnv
from mc_gym.envs.contact_env_config import ContactEnvConfig
from mc_gym.envs.task_docs import task_docstring

__all__ = ["SteppingStonesConfig", "SteppingStonesEnv"]


@dataclass(frozen=True)
class SteppingStonesConfig(ContactEnvConfig):
    """Settings of ``mc_gym/SteppingStones-v0`` (see :class:`~mc_gym.envs.ContactEnvConfig`)."""

    scene: str = "stepping_stones"


class SteppingStonesEnv(ContactEnv):
    __doc__ = task_docstring(
        task="mc_gym/SteppingStones-v0",
        summary="Cross stepping stones of random sizes, tilts and gaps between two platforms, feet only.",
        start="stands on both feet on the start platform.",
        end="both feet are on the goal platform.",
        parameters="``stones`` (bounds, (5, 8)); ``size`` [m] ((0.22, 0.35)); ``gap`` [m] ((0.05, 0.15)); ``height`` [m] ((0.0, 0.12)); ``tilt`` [rad] (0.17); ``lateral`` [m] (0.12).",
        scene="stepping_stones",
    )

    config_class = SteppingStonesConfig
