"""``mc_gym/Crawl-v0``: the ``crawl`` scenario as a contact task."""

from __future__ import annotations

from dataclasses import dataclass

from mc_gym.envs.contact_env import ContactEnv
from mc_gym.envs.contact_env_config import ContactEnvConfig

__all__ = ["CrawlConfig", "CrawlEnv"]


@dataclass(frozen=True)
class CrawlConfig(ContactEnvConfig):
    """Settings of ``mc_gym/Crawl-v0`` (see :class:`~mc_gym.envs.ContactEnvConfig`)."""

    scene: str = "crawl"


class CrawlEnv(ContactEnv):
    """Crawl on knees and forearms (or hands) under a low table.

    ## Description

    Crawl on knees and forearms (or hands) under a low table. Each step adds or removes one
    contact; the IK-and-statics solver finds the transition, and the low level realises it
    (the whole-body QP in MuJoCo by default).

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

    The robot on all fours (knees and forearms) before the table. With scene_seed=None each
    reset draws the scene's seed from the env's generator: reset(seed=...) reproduces the
    episode.

    ## Episode End

    Terminated when both knees on the floor, the COM within 0.3 m of the point past the
    table. Terminated on a fall (low_level='wbc'). Truncated after 100 decisions.

    ## Arguments

    ``robot``, ``low_level`` (``"wbc"`` or ``"statics"``), ``mpc``, ``scene_seed``,
    ``surface_slots``, ``reach``, ``yaw_range``, ``mask_distance``, ``rewards`` (a dict or
    :class:`~mc_gym.envs.RewardWeights`), ``ik``, ``controller``, ``fsm``, and the
    scenario parameters:
    ``clearance`` [m] ((0.55, 0.65)); ``length`` [m] (1.2); ``posture`` (``all_fours``).

    ## Version History

    * v0: initial version.
    """

    config_class = CrawlConfig
