"""Settings of the contact tasks: scenario, low level, action geometry, reward weights."""

from __future__ import annotations

import math
from dataclasses import dataclass, field, fields
from typing import Any

from mc_gym.controllers.controller_config import ControllerConfig
from mc_gym.controllers.fsm_config import FSMConfig
from mc_gym.controllers.mpc_com_reference import MPCS
from mc_gym.exceptions import TaskConfigError
from mc_gym.planning.ik_statics_config import IKStaticsConfig

__all__ = ["LOW_LEVELS", "ContactEnvConfig", "RewardWeights"]

LOW_LEVELS = ("wbc", "statics")
MPC_NAMES = ("none", *MPCS)


@dataclass(frozen=True)
class RewardWeights:
    """Scales of the named reward terms (each term is ``weight × raw``).

    Attributes:
        progress: per metre the search's goal distance decreases.
        success: once, when the stance reaches the goal.
        failed_move: per failed transition (infeasible, masked, controller failure).
        fall: once, when the robot falls (``low_level="wbc"``).
        step_cost: per decision.
    """

    progress: float = 1.0
    success: float = 10.0
    failed_move: float = 0.1
    fall: float = 10.0
    step_cost: float = 0.01

    def __post_init__(self) -> None:
        for item in fields(self):
            value = getattr(self, item.name)
            if not math.isfinite(value):
                raise TaskConfigError(f"reward weight {item.name} must be finite, got {value}")


@dataclass(frozen=True)
class ContactEnvConfig:
    """A contact task.

    Attributes:
        scene: scenario name or scene file.
        robot: robot name (None: the scene's).
        low_level: ``"wbc"`` (FSM and whole-body QP in MuJoCo) or ``"statics"``
            (the transition configuration, no dynamics).
        mpc: the centroidal MPC that plans the COM under the whole-body QP
            (``"centroidal"``, ``"linear"``, ``"nonlinear"`` or ``"none"``; see
            :func:`~mc_gym.controllers.execute_plan`).
        scene_parameters: scenario parameters (see ``mc-gym scenes``).
        scene_seed: the scene's seed; None draws one from the env's generator at
            every reset.
        scene_seeds: (A, B): draw the scene's seed from A (inclusive) to B (exclusive),
            e.g. to keep training scenes apart from held-out ones; None: from
            [0, 2³¹ - 1).
        surface_slots: K, environment surfaces in the observation and the action.
        reach: ρ, half-size of the part of a surface an add's ``where`` spans [m].
        yaw_range: yaw an add's ``where`` spans either side of the current one [rad].
        mask_distance: adds onto surfaces farther than this from the body are masked [m].
        milestone_radius: the COM this close [m] to the scene's milestone κ reaches it,
            as in :class:`~mc_gym.planning.StanceSearch`.
        rewards: reward weights.
        ik: IK-and-statics settings of the transitions.
        controller: whole-body QP settings.
        fsm: contact FSM settings.
    """

    scene: str = "stairs"
    robot: str | None = None
    low_level: str = "wbc"
    mpc: str = "centroidal"
    scene_parameters: dict[str, Any] = field(default_factory=dict)
    scene_seed: int | None = None
    scene_seeds: tuple[int, int] | None = None
    surface_slots: int = 8
    reach: float = 0.8
    yaw_range: float = math.pi / 4
    mask_distance: float = 1.0
    milestone_radius: float = 0.2
    rewards: RewardWeights = field(default_factory=RewardWeights)
    ik: IKStaticsConfig = field(default_factory=IKStaticsConfig)
    controller: ControllerConfig = field(default_factory=ControllerConfig)
    fsm: FSMConfig = field(default_factory=FSMConfig)

    def __post_init__(self) -> None:
        if self.low_level not in LOW_LEVELS:
            raise TaskConfigError(
                f"low_level must be one of {', '.join(LOW_LEVELS)}, got {self.low_level!r}"
            )
        if self.mpc not in MPC_NAMES:
            raise TaskConfigError(f"mpc must be one of {', '.join(MPC_NAMES)}, got {self.mpc!r}")
        if not (isinstance(self.surface_slots, int) and self.surface_slots >= 1):
            raise TaskConfigError(
                f"surface_slots must be a positive integer, got {self.surface_slots!r}"
            )
        for name in ("reach", "yaw_range", "mask_distance", "milestone_radius"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0):
                raise TaskConfigError(f"{name} must be positive, got {value}")
        if self.scene_seeds is not None:
            seeds = self.scene_seeds
            if (
                not isinstance(seeds, tuple | list)
                or len(seeds) != 2
                or not all(isinstance(s, int) and not isinstance(s, bool) for s in seeds)
                or not 0 <= seeds[0] < seeds[1]
            ):
                raise TaskConfigError(f"scene_seeds must be two integers 0 <= A < B, got {seeds!r}")
            object.__setattr__(self, "scene_seeds", tuple(seeds))
        if isinstance(self.rewards, dict):
            object.__setattr__(self, "rewards", RewardWeights(**self.rewards))

    @classmethod
    def from_kwargs(cls, **kwargs: Any) -> ContactEnvConfig:
        """A config from ``gymnasium.make`` keywords: the fields by name, anything
        else a scenario parameter."""
        names = {item.name for item in fields(cls)}
        known = {k: v for k, v in kwargs.items() if k in names}
        extra = {k: v for k, v in kwargs.items() if k not in names}
        parameters = {**dict(known.pop("scene_parameters", {}) or {}), **extra}
        return cls(**known, scene_parameters=parameters)
