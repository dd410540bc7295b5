"""``mc_gym/CarIngress-v0``: the ``car_ingress`` scenario as a contact task."""

from __future__ import annotations

from dataclasses import dataclass

from mc_gym.envs.contact_env import ContactEnv
from mc_gym.envs.contact_env_config import ContactEnvConfig
from mc_gym.envs.task_docs import task_docstring

__all__ = ["CarIngressConfig", "CarIngressEnv"]


@dataclass(frozen=True)
class CarIngressConfig(ContactEnvConfig):
    """Settings of ``mc_gym/CarIngress-v0`` (see :class:`~mc_gym.envs.ContactEnvConfig`)."""

    scene: str = "car_ingress"


class CarIngressEnv(ContactEnv):
    __doc__ = task_docstring(
        task="mc_gym/CarIngress-v0",
        summary="Get into a car seat using the door frame and the steering wheel (chapter Fig. 14).",
        start="stands on both feet beside the car.",
        end="the robot sits on the seat.",
        parameters="``seat_height`` [m] ((0.40, 0.50)); ``sill_height`` [m] ((0.22, 0.30)).",
        scene="car_ingress",
    )

    config_class = CarIngressConfig
