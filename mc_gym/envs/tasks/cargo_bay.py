"""``mc_gym/CargoBay-v0``: the ``cargo_bay`` scenario as a contact task."""

from __future__ import annotations

from dataclasses import dataclass

from mc_gym.envs.contact_env import ContactEnv
from mc_gym.envs.contact_env_config import ContactEnvConfig
from mc_gym.envs.task_docs import task_docstring

__all__ = ["CargoBayConfig", "CargoBayEnv"]


@dataclass(frozen=True)
class CargoBayConfig(ContactEnvConfig):
    """Settings of ``mc_gym/CargoBay-v0`` (see :class:`~mc_gym.envs.ContactEnvConfig`)."""

    scene: str = "cargo_bay"


class CargoBayEnv(ContactEnv):
    __doc__ = task_docstring(
        task="mc_gym/CargoBay-v0",
        summary="Move through a confined aircraft bay: low ceiling, uneven floor panels, hand supports on the frames (§6.1).",
        start="stands on both feet at the bay's entrance.",
        end="the COM is within 0.3 m of the point over the last panel.",
        parameters="``ceiling`` [m] ((0.95, 1.1)); ``panels`` (5); ``tilt`` [rad] (0.12); ``frame_spacing`` [m] (0.5).",
        scene="cargo_bay",
    )

    config_class = CargoBayConfig
