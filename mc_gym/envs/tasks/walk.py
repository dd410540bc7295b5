"""``mc_gym/Walk-v0``: the ``walk`` scenario as a contact task."""

from __future__ import annotations

from dataclasses import dataclass

from mc_gym.envs.contact_env import ContactEnv
from mc_gym.envs.contact_env_config import ContactEnvConfig

__all__ = ["WalkConfig", "WalkEnv"]


@dataclass(frozen=True)
class WalkConfig(ContactEnvConfig):
    """Settings of ``mc_gym/Walk-v0`` (see :class:`~mc_gym.envs.ContactEnvConfig`)."""

    scene: str = "walk"


class WalkEnv(ContactEnv):
    """Walk 3 m across a flat floor, optionally around box obstacles: the simplest task, two feet on one surface.

    ## Description

    Walk 3 m across a flat floor, optionally around box obstacles: the simplest task, two
    feet on one surface. Each step adds or removes one contact; the IK-and-statics solver
    finds the transition, and the low level realises it (the whole-body QP in MuJoCo by
    default).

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

    The robot standing on both feet at the origin, facing +x. With scene_seed=None each
    reset draws the scene's seed from the env's generator: reset(seed=...) reproduces the
    episode.

    ## Episode End

    Terminated when the COM within 0.3 m of the goal point 3 m ahead with both feet on the
    floor. Terminated on a fall (low_level='wbc'). Truncated after 60 decisions.

    ## Arguments

    ``robot``, ``low_level`` (``"wbc"`` or ``"statics"``), ``mpc``, ``scene_seed``,
    ``surface_slots``, ``reach``, ``yaw_range``, ``mask_distance``, ``rewards`` (a dict or
    :class:`~mc_gym.envs.RewardWeights`), ``ik``, ``controller``, ``fsm``, and the
    scenario parameters:
    ``distance`` [m] to the goal (3.0); ``obstacles``, boxes to walk around (0).

    ## Version History

    * v0: initial version.
    """

    config_class = WalkConfig
