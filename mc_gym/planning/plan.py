"""Plans: stance sequences σ₀…σ_N with their transition configurations, saved as JSON."""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from mc_gym.exceptions import InvalidStanceError, PlanError
from mc_gym.stance import AddContact, Move, RemoveContact, Stance

__all__ = ["Plan", "stance_change"]


def _stance_to_json(stance: Stance) -> list[dict[str, Any]]:
    return [
        {
            "robot_surface": c.robot_surface,
            "env_surface": c.env_surface,
            "pose": None if c.pose is None else list(c.pose),
            "kind": c.kind.value,
        }
        for c in stance
    ]


def _move_to_json(move: Move) -> dict[str, Any]:
    if isinstance(move, RemoveContact):
        return {"remove": move.robot_surface}
    target = None if move.target is None else list(move.target)
    return {"add": move.robot_surface, "on": move.env_surface, "target": target}


def stance_change(before: Stance, after: Stance) -> Move:
    """The move from ``before`` to ``after`` read off the two stances (an add aimed at
    the pose the contact took).

    Raises:
        InvalidStanceError: the stances do not differ by exactly one contact.
    """
    added, removed = after.contacts - before.contacts, before.contacts - after.contacts
    if len(added) == 1 and not removed:
        (contact,) = added
        return AddContact(contact.robot_surface, contact.env_surface, contact.pose)
    if len(removed) == 1 and not added:
        return RemoveContact(next(iter(removed)).robot_surface)
    raise InvalidStanceError(
        f"{before} and {after} differ by {len(added) + len(removed)} contacts, not one"
    )


def _made_by(move: Move, before: Stance, after: Stance) -> bool:
    """Whether ``move`` turns ``before`` into ``after`` (contacts by surface names)."""
    change = stance_change(before, after)
    if isinstance(move, RemoveContact) or isinstance(change, RemoveContact):
        return move == change
    return (move.robot_surface, move.env_surface) == (change.robot_surface, change.env_surface)


@dataclass(frozen=True, eq=False)
class Plan:
    """A contact-switching sequence (§3.3, Fig. 11).

    Attributes:
        scene: scenario name or scene file.
        seed: the scenario seed.
        robot: robot name.
        stances: σ₀ … σ_N; consecutive stances differ by one contact.
        configurations: q₀ … q_N; q₀ the start, q_i the transition configuration
            between σ_{i-1} and σ_i (it makes the contacts of both).
        stats: search statistics (``ik_calls``, ``expanded``, ``time`` at least).
        parameters: the scenario parameters the scene was generated with.
        moves: the move that made each stance, ``moves[i - 1]`` turning σ_{i-1} into
            σ_i, an add with the target the search aimed it at (its β term, eq. 24);
            default (and for plan files written without moves): read off the stances,
            an add aimed at the pose its contact took.
    """

    scene: str
    seed: int | None
    robot: str
    stances: list[Stance]
    configurations: list[np.ndarray]
    stats: dict[str, Any] = field(default_factory=dict)
    parameters: dict[str, Any] = field(default_factory=dict)
    moves: list[Move] = field(default_factory=list)

    def __post_init__(self) -> None:
        if not self.stances:
            raise PlanError("stances: a plan needs at least one stance")
        if len(self.stances) != len(self.configurations):
            raise PlanError(
                f"configurations: one per stance, got {len(self.configurations)} "
                f"for {len(self.stances)} stances"
            )
        pairs = list(zip(self.stances[:-1], self.stances[1:], strict=True))
        for i, (before, after) in enumerate(pairs):
            count = len(before.contacts ^ after.contacts)
            if count != 1:
                raise PlanError(
                    f"stances[{i + 1}]: differs from stances[{i}] by {count} contacts, expected 1"
                )
        if not self.moves:
            object.__setattr__(self, "moves", [stance_change(a, b) for a, b in pairs])
        if len(self.moves) != len(pairs):
            raise PlanError(
                f"moves: one per transition, got {len(self.moves)} for {len(pairs)} transitions"
            )
        for i, (move, (before, after)) in enumerate(zip(self.moves, pairs, strict=True)):
            if not _made_by(move, before, after):
                raise PlanError(f"moves[{i}]: {move} does not turn {before} into {after}")

    def __len__(self) -> int:
        return len(self.stances) - 1

    def to_json(self) -> dict[str, Any]:
        """The plan as JSON data (stances by surface names and poses)."""
        return {
            "scene": self.scene,
            "seed": self.seed,
            "robot": self.robot,
            "stances": [_stance_to_json(s) for s in self.stances],
            "configurations": [np.round(q, 9).tolist() for q in self.configurations],
            "stats": self.stats,
            "parameters": self.parameters,
            "moves": [_move_to_json(m) for m in self.moves],
        }

    def save(self, path: str | Path) -> None:
        """Write the plan as readable JSON (:meth:`to_json`)."""
        Path(path).parent.mkdir(parents=True, exist_ok=True)
        Path(path).write_text(json.dumps(self.to_json(), indent=1))

    @classmethod
    def from_json(cls, payload: Any, source: str = "") -> Plan:
        """The plan of :meth:`to_json`'s data, every field checked against the robot
        and the scene it names (:func:`~mc_gym.planning.plan_file.read_plan`).

        Raises:
            PlanError: a missing or malformed field, or configurations that do not make
                their stances, naming ``source``, the field and the value.
        """
        from mc_gym.planning.plan_file import read_plan

        return read_plan(payload, source)

    @classmethod
    def load(cls, path: str | Path) -> Plan:
        """Read a plan written by :meth:`save` (checked as by :meth:`from_json`)."""
        try:
            payload = json.loads(Path(path).read_text())
        except (OSError, ValueError) as error:
            raise PlanError(f"{path}: file: not a plan file: {error}") from None
        return cls.from_json(payload, str(path))
