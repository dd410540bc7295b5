"""Timings and thresholds of the contact finite-state machine (§4.1)."""

from __future__ import annotations

from dataclasses import dataclass

from mc_gym.exceptions import TaskConfigError
from mc_gym.robots.capabilities import CAPABILITIES
from mc_gym.schema import NonNegativeFloat, PositiveFloat, check_fields

__all__ = ["FSMConfig"]


@dataclass(frozen=True)
class FSMConfig:
    """FSM settings.

    Attributes:
        com_duration: shortest time to move the COM (and unload a contact) [s].
        com_acceleration: bound on the COM reference's acceleration [m/s²]: COM motions
            are quasi-static, their centre of pressure near the COM's projection
            (an acceleration a moves it by a h / g).
        swing_duration: shortest time of a contact body's motion, waypoint included [s].
        swing_speed: mean speed [m/s] of a body along its swing's path (start, waypoint,
            landing): a longer path takes longer than ``swing_duration`` (a sole swung
            0.9 m and 0.4 m up in 1.4 s lifts at 14 m/s², which tips the robot off the
            stance sole's edge).
        step_height: lift of a waypoint over the higher of start and target [m].
        approach_depth: how far past the surface the landing reference ends [m],
            so that the body touches down even a little off its plan.
        release_force: the normal-force bound a removed contact is unloaded to before
            its release, relative to m g.
        release_lift: how far a released body is held off its surface [m].
        descent_speed: how fast [m/s] a landing body keeps descending after its
            nominal time, until the touchdown.
        landing_sink: how far [m] the COM reference sinks with it, at the same speed
            (the held legs bend): a leg planned near full stretch lacks a centimetre
            or so of reach when the body is not exactly at the transition configuration.
        touchdown_force: normal force that detects a touchdown, relative to m g.
        touchdown_height: how far [m] from its target surface's plane the vertices of a
            landing body may be at a touchdown (over the surface's polygon): a body
            pressed on another surface on its way has not landed.
        com_tolerance: COM error that ends a "move the COM" state [m].
        settle_duration: pause after each step [s].
        grasp_tolerance: a gripper this close [m] (and ten times this in [rad]) to its
            target closes.
        grip_duration: time to close or open a gripper [s].
        timeout_factor: a state ends in failure after this many times its duration
            (plus one second).
    """

    com_duration: PositiveFloat = 1.2
    com_acceleration: PositiveFloat = 0.3
    swing_duration: PositiveFloat = 1.4
    swing_speed: PositiveFloat = 0.3
    step_height: NonNegativeFloat = CAPABILITIES.step_height
    approach_depth: NonNegativeFloat = 0.01
    release_force: PositiveFloat = 0.02
    release_lift: NonNegativeFloat = 0.005
    descent_speed: PositiveFloat = 0.05
    landing_sink: NonNegativeFloat = 0.03
    touchdown_force: PositiveFloat = 0.05
    touchdown_height: PositiveFloat = 0.02
    com_tolerance: PositiveFloat = 0.02
    settle_duration: NonNegativeFloat = 0.3
    grasp_tolerance: PositiveFloat = 0.015
    grip_duration: PositiveFloat = 0.2
    timeout_factor: PositiveFloat = 2.0

    def __post_init__(self) -> None:
        check_fields(self, TaskConfigError)
