"""``mc_gym/TiltedSpiral-v0``: the ``tilted_spiral`` scenario as a contact task."""

from __future__ import annotations

from dataclasses import dataclass

from mc_gym.envs.contact_env import ContactEnv
from mc_gym.envs.contact_env_config import ContactEnvConfig
from mc_gym.envs.task_docs import task_docstring

__all__ = ["TiltedSpiralConfig", "TiltedSpiralEnv"]


@dataclass(frozen=True)
class TiltedSpiralConfig(ContactEnvConfig):
    """Settings of ``mc_gym/TiltedSpiral-v0`` (see :class:`~mc_gym.envs.ContactEnvConfig`)."""

    scene: str = "tilted_spiral"


class TiltedSpiralEnv(ContactEnv):
    __doc__ = task_docstring(
        task="mc_gym/TiltedSpiral-v0",
        summary="Climb a circular staircase whose steps are tilted by up to about 15 degrees (chapter Fig. 18), feet only.",
        start="stands on both feet at the foot of the spiral.",
        end="both feet are on the landing.",
        parameters="``steps`` (7); ``radius`` [m] (1.0); ``angle_step`` [rad] (0.38); ``rise`` [m] ((0.06, 0.10)); ``tilt`` [rad] (0.26).",
        scene="tilted_spiral",
    )

    config_class = TiltedSpiralConfig
