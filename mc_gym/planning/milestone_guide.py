"""The guide path's milestones aimed at one by one (§3.1, the α term of eq. 24).

The stance search and the contact tasks share this rule, so that a task step solves the
IK-and-statics problem the search solved for the same move.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from mc_gym.robots import Robot

__all__ = ["MilestoneGuide"]


@dataclass(frozen=True, eq=False)
class MilestoneGuide:
    """Milestones q_κ with their COMs; κ advances past a milestone once the COM comes within
    ``radius`` of it (or of a later one).

    Attributes:
        milestones: guide configurations, in order.
        coms: each milestone's COM [m].
        radius: the COM this close [m] (horizontally) to milestone κ's reaches it.
    """

    milestones: tuple[np.ndarray, ...]
    coms: tuple[np.ndarray, ...]
    radius: float

    @classmethod
    def build(cls, robot: Robot, milestones: Sequence[np.ndarray], radius: float) -> MilestoneGuide:
        """The guide of ``milestones`` (each checked as a configuration of ``robot``)."""
        checked = tuple(robot.check_configuration(q, "milestone") for q in milestones)
        return cls(checked, tuple(robot.com(q) for q in checked), radius)

    def guide(self, milestone: int) -> np.ndarray | None:
        """q_guide of the α term while milestone κ is aimed at (None after the last)."""
        return self.milestones[milestone] if milestone < len(self.milestones) else None

    def aim(self, milestone: int) -> np.ndarray | None:
        """Milestone κ's COM (x, y) [m], or None after the last."""
        return self.coms[milestone][:2] if milestone < len(self.coms) else None

    def advance(self, milestone: int, com: np.ndarray) -> int:
        """κ after the COM reached ``com``: past the last milestone from κ on that the COM
        came within ``radius`` of, the ones before it passed with it. A COM that cuts
        inside a turn may never come that near one milestone (the tilted spiral's first
        or second tread, on 8 of 30 plans): without the skip, the guide stayed there to
        the end."""
        reached = [
            k
            for k in range(milestone, len(self.coms))
            if np.linalg.norm(np.asarray(com)[:2] - self.coms[k][:2]) < self.radius
        ]
        return reached[-1] + 1 if reached else milestone
