"""Wrappers of the contact tasks for the RL libraries.

* :class:`FlatContactAction`: one ``Box(-1, 1)`` action (PPO, SAC, TD3, rsl_rl);
* :class:`DiscreteContactAction`: one masked ``Discrete`` action (MaskablePPO, DQN);
* :class:`RslRlVecEnv`: rsl_rl's ``VecEnv`` (imports torch on first use).

Observations are a ``Dict``; ``gymnasium.wrappers.FlattenObservation`` turns them into
one vector for MLP policies (SB3's ``MultiInputPolicy`` takes the ``Dict`` as it is).
"""

from typing import TYPE_CHECKING, Any

from mc_gym.envs.wrappers.discrete_contact_action import DiscreteContactAction
from mc_gym.envs.wrappers.flat_contact_action import FlatContactAction

if TYPE_CHECKING:
    from mc_gym.envs.wrappers.rsl_rl_vec_env import RslRlVecEnv

__all__ = ["DiscreteContactAction", "FlatContactAction", "RslRlVecEnv"]


def __getattr__(name: str) -> Any:
    """rsl_rl's adapter on first use: it imports torch."""
    if name == "RslRlVecEnv":
        from mc_gym.envs.wrappers.rsl_rl_vec_env import RslRlVecEnv

        return RslRlVecEnv
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
