"""Settings of the contact tasks: scenario, low level, action geometry, reward weights."""

from __future__ import annotations

import math
from dataclasses import dataclass, field, fields
from typing import Annotated, Any

from mc_gym.controllers.controller_config import ControllerConfig
from mc_gym.controllers.fsm_config import FSMConfig
from mc_gym.controllers.mpc_com_reference import MPCS
from mc_gym.exceptions import TaskConfigError
from mc_gym.planning.ik_statics_config import IKStaticsConfig
from mc_gym.robots.capabilities import CAPABILITIES
from mc_gym.schema import (
    INCREASING,
    NON_NEGATIVE,
    FieldReader,
    NonNegativeInt,
    OneOf,
    PositiveFloat,
    PositiveInt,
    check_fields,
    keyword_hints,
    suggest,
)

__all__ = ["LOW_LEVELS", "ContactEnvConfig", "RewardWeights"]

LOW_LEVELS = ("wbc", "statics")
MPC_NAMES = ("none", *MPCS)


def _robot_names() -> list[str]:
    from mc_gym.robots import list_robots

    return list_robots()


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
        check_fields(self, TaskConfigError)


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
    robot: Annotated[str, OneOf(_robot_names)] | None = None
    low_level: Annotated[str, OneOf(LOW_LEVELS)] = "wbc"
    mpc: Annotated[str, OneOf(MPC_NAMES)] = "centroidal"
    scene_parameters: dict[str, Any] = field(default_factory=dict)
    scene_seed: NonNegativeInt | None = None
    scene_seeds: Annotated[tuple[int, int], INCREASING, NON_NEGATIVE] | None = None
    surface_slots: PositiveInt = 8
    reach: PositiveFloat = CAPABILITIES.reach
    yaw_range: PositiveFloat = math.pi / 4
    mask_distance: PositiveFloat = 1.0
    milestone_radius: PositiveFloat = 0.2
    rewards: RewardWeights = field(default_factory=RewardWeights)
    ik: IKStaticsConfig = field(default_factory=IKStaticsConfig)
    controller: ControllerConfig = field(default_factory=ControllerConfig)
    fsm: FSMConfig = field(default_factory=FSMConfig)

    def __post_init__(self) -> None:
        check_fields(self, TaskConfigError)
        self._check_scene_parameters()

    def _check_scene_parameters(self) -> None:
        """The scenario parameters against the scene's generator (a misspelt one is
        neither a setting nor a parameter: both are suggested)."""
        from mc_gym.exceptions import SceneError
        from mc_gym.scenes.loader import scene_generator

        reader = FieldReader(TaskConfigError)
        try:
            generator = scene_generator(self.scene)
        except SceneError as error:
            raise reader.error("scene", str(error)) from None
        accepted = set() if generator is None else set(keyword_hints(generator))
        for key in self.scene_parameters:
            if key not in accepted:
                settings = [item.name for item in fields(self)]
                raise reader.error(
                    key,
                    f"neither a setting of the task nor a parameter of {self.scene!r}"
                    + suggest(key, [*settings, *accepted]),
                )
        if generator is not None:
            checked = reader.keywords(self.scene_parameters, generator, "")
            object.__setattr__(self, "scene_parameters", checked)

    @classmethod
    def from_kwargs(cls, **kwargs: Any) -> ContactEnvConfig:
        """A config from ``gymnasium.make`` keywords: the fields by name, anything
        else a scenario parameter."""
        names = {item.name for item in fields(cls)}
        known = {k: v for k, v in kwargs.items() if k in names}
        extra = {k: v for k, v in kwargs.items() if k not in names}
        parameters = {**dict(known.pop("scene_parameters", {}) or {}), **extra}
        return cls(**known, scene_parameters=parameters)
