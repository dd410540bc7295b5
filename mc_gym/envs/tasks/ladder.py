"""``mc_gym/Ladder-v0``: the ``ladder`` scenario as a contact task."""

from __future__ import annotations

from dataclasses import dataclass

from mc_gym.envs.contact_env import ContactEnv
from mc_gym.envs.contact_env_config import ContactEnvConfig

__all__ = ["LadderConfig", "LadderEnv"]


@dataclass(frozen=True)
class LadderConfig(ContactEnvConfig):
    """Settings of ``mc_gym/Ladder-v0`` (see :class:`~mc_gym.envs.ContactEnvConfig`)."""

    scene: str = "ladder"


class LadderEnv(ContactEnv):
    """Climb a vertical ladder hand over hand, the hands grasping rungs, onto a platform (the HRP-2 ladder of the chapter).

    ## Description

    Climb a vertical ladder hand over hand, the hands grasping rungs, onto a platform (the
    HRP-2 ladder of the chapter). Each step adds or removes one contact; the IK-and-statics
    solver finds the transition, and the low level realises it (the whole-body QP in MuJoCo
    by default).

    ## Action Space

    ``Dict(move=Discrete(M), where=Box(-1, 1, (3,), float32))``, M = R (K + 1) for the
    robot's R surfaces and K surface slots (G1: 9 × 9 = 81): add robot surface r on
    slot k, or remove r; ``where`` places an add (see :mod:`mc_gym.envs.move_table`).
    ``info["action_mask"]`` and ``action_masks()`` mark the moves that make sense.

    ## Observation Space

    A ``Dict`` of float32 ``Box`` es: robot state, stance, the K nearest surfaces with a
    validity mask, goal (see :mod:`mc_gym.envs.observation`).

    ## Rewards

    Named terms in ``info["reward_terms"]``, scaled by ``rewards``: ``progress`` (per
    metre of goal distance gained), ``success``, ``failed_move``, ``fall``, ``step_cost``.

    ## Starting State

    The robot standing on both feet in front of the ladder. With scene_seed=None each reset
    draws the scene's seed from the env's generator: reset(seed=...) reproduces the episode.

    ## Episode End

    Terminated when both feet on the platform. Terminated on a fall (low_level='wbc').
    Truncated after 120 decisions.

    ## Arguments

    ``robot``, ``low_level`` (``"wbc"`` or ``"statics"``), ``mpc``, ``scene_seed``,
    ``surface_slots``, ``reach``, ``yaw_range``, ``mask_distance``, ``rewards`` (a dict or
    :class:`~mc_gym.envs.RewardWeights`), ``ik``, ``controller``, ``fsm``, and the
    scenario parameters:
    ``rungs`` (6); ``spacing`` [m] ((0.24, 0.30)); ``distance`` [m] from the wall (0.35);
    ``width`` [m] (0.5).

    ## Version History

    * v0: initial version.
    """

    config_class = LadderConfig
