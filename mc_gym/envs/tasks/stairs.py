"""``mc_gym/Stairs-v0``: the ``stairs`` scenario as a contact task."""

from __future__ import annotations

from dataclasses import dataclass

from mc_gym.envs.contact_env import ContactEnv
from mc_gym.envs.contact_env_config import ContactEnvConfig
from mc_gym.envs.task_docs import task_docstring

__all__ = ["StairsConfig", "StairsEnv"]


@dataclass(frozen=True)
class StairsConfig(ContactEnvConfig):
    """Settings of ``mc_gym/Stairs-v0`` (see :class:`~mc_gym.envs.ContactEnvConfig`)."""

    scene: str = "stairs"


class StairsEnv(ContactEnv):
    __doc__ = task_docstring(
        task="mc_gym/Stairs-v0",
        summary="Climb 4–6 steps of random rise (8–14 cm); the hands may hold a handrail on the left.",
        start="stands on both feet before the first step.",
        end="both feet are on the top platform.",
        parameters="``steps`` (bounds of the number of steps, (4, 6)); ``rise`` [m] ((0.08, 0.14)); ``tread`` [m] (0.30); ``width`` [m] (0.9); ``rail_height`` [m] (0.8); ``use_handrail`` (True).",
        scene="stairs",
    )

    config_class = StairsConfig
