"""Errors raised by mc_gym.

Every library error derives from :class:`McGymError`. Bad input raises a specific
subclass whose message names the offending field and value; an infeasible but
well-formed request is a result with ``success=False``, never an exception.
"""

from __future__ import annotations

__all__ = [
    "AgentError",
    "InvalidActionError",
    "InvalidConfigurationError",
    "InvalidHorizonError",
    "InvalidPatchError",
    "InvalidStanceError",
    "McGymError",
    "PlanError",
    "PolyhedronError",
    "RobotError",
    "SceneError",
    "SolverError",
    "TaskConfigError",
    "UnboundedRegionError",
]


class McGymError(Exception):
    """Base class of every error raised by mc_gym."""


class InvalidPatchError(McGymError, ValueError):
    """A contact patch or friction cone was given a malformed field (NaN, μ ≤ 0, ...)."""


class UnboundedRegionError(McGymError):
    """A stability region asked for as a polygon is unbounded.

    No bound is invented: the caller must add contacts or constraints that bound it.
    """


class PolyhedronError(McGymError):
    """Double description (pycddlib) failed to give a consistent representation."""


class AgentError(McGymError, ValueError):
    """Bad input to the agents: an unknown task, algorithm or config key, or a dataset
    or model that does not fit its task."""


class InvalidActionError(McGymError, ValueError):
    """An action outside the environment's action space."""


class SolverError(McGymError):
    """A numerical solver stopped without a usable answer (neither optimal nor a certificate)."""


class InvalidStanceError(McGymError, ValueError):
    """A contact, stance or move with a malformed field."""


class RobotError(McGymError, ValueError):
    """An unknown robot, or a robot file with a malformed field."""


class SceneError(McGymError, ValueError):
    """A scene file with a missing or malformed field; the message names file, field and value."""


class InvalidConfigurationError(McGymError, ValueError):
    """A robot configuration of the wrong size or with non-finite values."""


class TaskConfigError(McGymError, ValueError):
    """A setting with a malformed value: a Gymnasium task keyword or a field of a config
    dataclass; the message names the field and the value."""


class PlanError(InvalidStanceError):
    """A plan (or plan file) with a missing or malformed field, or whose configurations
    do not make its stances; the message names file, field and value."""


class InvalidHorizonError(McGymError, ValueError):
    """A predictive-control request with a malformed field: phases, durations, state or target."""
