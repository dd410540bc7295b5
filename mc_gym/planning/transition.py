"""Moves between stances and the transitions that realise them (Algorithm 1, lines 5-6, 12-13).

Adding a contact solves the IK-and-statics problem on σ ∪ {c̄} with obj₁ (the new contact
free on its surface, pulled towards the move's target); removing one solves it on
σ with that contact turned ĉ (placed, no force) with obj₂. The envs call the same
:func:`apply_move` for each action.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import pinocchio as pin

from mc_gym.exceptions import InvalidStanceError
from mc_gym.planning.add_placement import placement_margin
from mc_gym.planning.foot_separation import FEET
from mc_gym.planning.ik_statics import solve_ik_statics
from mc_gym.planning.ik_statics_config import IKStaticsConfig
from mc_gym.planning.statics_result import StaticsResult
from mc_gym.robots import Robot
from mc_gym.scenes import Scene
from mc_gym.stance import AddContact, Contact, ContactKind, Move, RemoveContact, Stance

__all__ = [
    "Transition",
    "apply_move",
    "farthest_travel",
    "hanging_feet",
    "moves",
    "placement_margin",
]

_DEFAULTS = IKStaticsConfig()  # the settings of a call that gives none


@dataclass(frozen=True, eq=False)
class Transition:
    """What applying a move to a stance from configuration q gives.

    Attributes:
        move: the move.
        success: the IK-and-statics problem was solved.
        stance: the new stance (the old one when the move failed).
        q: the transition configuration (makes the contacts of both stances).
        forces: world-frame vertex forces [N] by robot surface at ``q``.
        cost: objective value.
        iterations: SQP iterations.
        solve_time: [s].
        reason: why the move failed, "" on success.
    """

    move: Move
    success: bool
    stance: Stance
    q: np.ndarray
    forces: dict[str, np.ndarray] = field(default_factory=dict)
    cost: float = float("nan")
    iterations: int = 0
    solve_time: float = 0.0
    reason: str = ""


def moves(stance: Stance, scene: Scene) -> list[Move]:
    """The legal moves from a stance (§4.3 item 4).

    One :class:`AddContact` per allowed (robot surface, environment surface) pair whose
    robot surface makes no contact yet, nor does another on its body, and one :class:`RemoveContact` per contact,
    except the last one (the robot is never left without support).
    """
    busy = scene.busy(stance)
    adds: list[Move] = [AddContact(r, e) for r, e in scene.allowed_pairs if r not in busy]
    removes: list[Move] = (
        [RemoveContact(c.robot_surface) for c in stance] if len(stance) > 1 else []
    )
    return adds + removes


def apply_move(
    robot: Robot,
    scene: Scene,
    stance: Stance,
    q: np.ndarray,
    move: Move,
    q_guide: np.ndarray | None = None,
    config: IKStaticsConfig | None = None,
) -> Transition:
    """Solve for the transition configuration of ``move`` from ``stance`` at ``q``.

    Args:
        robot: the robot.
        scene: the scene.
        stance: the current stance (its contacts are kept fixed).
        q: the current configuration (warm start).
        move: an :class:`AddContact` or a :class:`RemoveContact`.
        q_guide: guide configuration or milestone of the α term (default: ``q``).
        config: IK-and-statics settings.

    Returns:
        The transition; a failed one keeps the old stance and carries the reason. A
        solved one fails too when it moves a foot whose leg touches nothing in both
        stances farther than ``config.hanging_foot_travel`` (0.25 m by default).

    Raises:
        InvalidStanceError: a move that makes no sense in this stance (adding a contact
            with a robot surface already in contact, removing one that is not, removing
            the last contact).
    """
    current = list(stance)
    if isinstance(move, AddContact):
        if move.robot_surface in scene.busy(stance):
            raise InvalidStanceError(
                f"{move.robot_surface} (or another surface of its body) is already in "
                "contact: it cannot be added"
            )
        contacts = [*current, Contact(move.robot_surface, move.env_surface, None, ContactKind.FREE)]
        target = move.target
    elif isinstance(move, RemoveContact):
        if move.robot_surface not in stance.robot_surfaces:
            raise InvalidStanceError(f"{move.robot_surface} makes no contact: it cannot be removed")
        if len(stance) == 1:
            raise InvalidStanceError("the last contact cannot be removed")
        contacts = [
            c.with_kind(ContactKind.ZERO_FORCE) if c.robot_surface == move.robot_surface else c
            for c in current
        ]
        target = None
    else:
        raise InvalidStanceError(f"a move is an AddContact or a RemoveContact, got {move!r}")
    result = solve_ik_statics(
        robot, scene, contacts, q, target=target, q_guide=q_guide, config=config
    )
    if not result.success:
        return _failed(move, stance, result, result.reason)
    if isinstance(move, AddContact):
        new = stance.added(_placed_contact(robot, scene, result.q, move))
    else:
        new = stance.removed(move.robot_surface)
    limit = (config or _DEFAULTS).hanging_foot_travel
    if limit is not None:
        held = {*stance.robot_surfaces, *new.robot_surfaces}
        foot, travel = farthest_travel(robot, hanging_feet(robot, held), q, result.q)
        if travel > limit:
            return _failed(
                move,
                stance,
                result,
                f"hanging foot: {foot} moved {travel:.3f} m, more than hanging_foot_travel "
                f"({limit:.3f} m): off contact, it moves by the posture task alone",
            )
    return Transition(
        move, True, new, result.q, result.forces, result.cost, result.iterations, result.solve_time
    )


def _failed(move: Move, stance: Stance, result: StaticsResult, reason: str) -> Transition:
    """A failed transition: the old stance kept, the solver's configuration and forces."""
    return Transition(
        move,
        False,
        stance,
        result.q,
        result.forces,
        result.cost,
        result.iterations,
        result.solve_time,
        reason,
    )


def hanging_feet(robot: Robot, held: set[str]) -> list[str]:
    """The feet whose legs touch nothing: no surface of ``held`` lies on the chain of
    joints from the pelvis to the foot (a sole or its arch down, a knee on a panel: the
    foot moves with that contact, not by itself)."""
    model, joints = robot.model, robot.surface_joints
    touching = {joints[name] for name in held}
    hanging = []
    for foot in FEET:
        if foot in joints:
            chain = set(model.supports[joints[foot]]) - {0, 1}  # not the universe, the base
            if not chain & touching:
                hanging.append(foot)
    return hanging


def farthest_travel(
    robot: Robot, surfaces: list[str], q_from: np.ndarray, q_to: np.ndarray
) -> tuple[str, float]:
    """The robot surface of ``surfaces`` whose frame moves the farthest [m] from
    ``q_from`` to ``q_to``, and how far (``("", 0.0)`` for none)."""
    if not surfaces:
        return "", 0.0
    data = robot.scratch_data
    pin.framesForwardKinematics(robot.model, data, q_from)
    before = [robot.surface_placement(data, name).translation.copy() for name in surfaces]
    pin.framesForwardKinematics(robot.model, data, q_to)
    moved = [
        float(np.linalg.norm(robot.surface_placement(data, name).translation - start))
        for name, start in zip(surfaces, before, strict=True)
    ]
    k = int(np.argmax(moved))
    return surfaces[k], moved[k]


def _placed_contact(robot: Robot, scene: Scene, q: np.ndarray, move: AddContact) -> Contact:
    """The contact a free contact became: its pose read off the solved configuration."""
    data = robot.scratch_data
    pin.framesForwardKinematics(robot.model, data, q)
    placement = robot.surface_placement(data, move.robot_surface)
    pose, _, _ = scene.surfaces[move.env_surface].from_world(
        placement.translation, placement.rotation
    )
    return Contact(move.robot_surface, move.env_surface, pose)
