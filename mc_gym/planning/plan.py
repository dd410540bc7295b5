"""Plans: stance sequences σ₀…σ_N with their transition configurations, saved as JSON."""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from mc_gym.exceptions import McGymError
from mc_gym.stance import Contact, Stance

__all__ = ["Plan"]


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


def _stance_from_json(items: list[dict[str, Any]]) -> Stance:
    return Stance(
        Contact(
            i["robot_surface"],
            i["env_surface"],
            None if i["pose"] is None else tuple(i["pose"]),
            i["kind"],
        )
        for i in items
    )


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
    """

    scene: str
    seed: int | None
    robot: str
    stances: list[Stance]
    configurations: list[np.ndarray]
    stats: dict[str, Any] = field(default_factory=dict)
    parameters: dict[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        if len(self.stances) != len(self.configurations) or not self.stances:
            raise McGymError(
                f"a plan needs one configuration per stance, got {len(self.stances)} stances "
                f"and {len(self.configurations)} configurations"
            )

    def __len__(self) -> int:
        return len(self.stances) - 1

    def save(self, path: str | Path) -> None:
        """Write the plan as readable JSON (stances by surface names and poses)."""
        payload = {
            "scene": self.scene,
            "seed": self.seed,
            "robot": self.robot,
            "stances": [_stance_to_json(s) for s in self.stances],
            "configurations": [np.round(q, 9).tolist() for q in self.configurations],
            "stats": self.stats,
            "parameters": self.parameters,
        }
        Path(path).parent.mkdir(parents=True, exist_ok=True)
        Path(path).write_text(json.dumps(payload, indent=1))

    @classmethod
    def load(cls, path: str | Path) -> Plan:
        """Read a plan written by :meth:`save`."""
        try:
            payload = json.loads(Path(path).read_text())
            return cls(
                payload["scene"],
                payload["seed"],
                payload["robot"],
                [_stance_from_json(s) for s in payload["stances"]],
                [np.asarray(q, dtype=float) for q in payload["configurations"]],
                payload.get("stats", {}),
                payload.get("parameters", {}),
            )
        except (OSError, ValueError, KeyError, TypeError) as error:
            raise McGymError(f"{path}: not a plan file: {error}") from None
