r"""The preview horizon of a centroidal MPC: contact phases cut into shooting intervals.

A request lists phases :math:`(\mathcal{C}_p, T_p)`: the contact patches that bear
force during the phase and its duration. Phase :math:`p` is cut into
:math:`n_p = \max(1, \mathrm{round}(T_p / \Delta T))` equal intervals of length
:math:`\Delta t = T_p / n_p`, so that contact switches fall on knots. Knots
:math:`t_0 = 0 < t_1 < \dots < t_N = \sum_p T_p` carry the state, intervals the
(piecewise-constant) controls, as in the discretisation of eq. 35.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any, NamedTuple

import numpy as np
from numpy.typing import ArrayLike

from mc_gym.contact import ContactPatch, in_static_equilibrium, static_equilibrium_halfplanes
from mc_gym.exceptions import InvalidHorizonError

__all__ = ["MpcHorizon", "PhaseKey", "check_vector", "knot_maps", "patch_key"]

PhaseKey = tuple[Any, ...]

_EQUILIBRIUM_TOL = 1e-9  # on A_O w_O, unit rows, weight 1


def patch_key(patch: ContactPatch) -> tuple[Any, ...]:
    """A hashable identity of a patch by value (callers rebuild patches between calls)."""
    return (patch.vertices.tobytes(), patch.normal.tobytes(), patch.mu, patch.bilateral)


def check_vector(value: ArrayLike, field: str) -> np.ndarray:
    """A finite (3,) vector, or :class:`InvalidHorizonError` naming ``field``."""
    try:
        vector = np.array(value, dtype=float)
    except (TypeError, ValueError):
        raise InvalidHorizonError(f"{field} must be a finite (3,) vector, got {value!r}") from None
    if vector.shape != (3,) or not np.all(np.isfinite(vector)):
        raise InvalidHorizonError(f"{field} must be a finite (3,) vector, got {vector}")
    return vector


def knot_maps(steps: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    r"""Scalar condensing matrices of eq. 45 for piecewise-constant accelerations.

    Returns:
        (Pp, Pv), each (N + 1, N): :math:`p_k = p_0 + t_k v_0 + (P_p a)_k` and
        :math:`v_k = v_0 + (P_v a)_k` per axis.
    """
    n = len(steps)
    t = np.concatenate([[0.0], np.cumsum(steps)])
    ends = t[1:]
    lower = np.arange(n + 1)[:, None] > np.arange(n)[None, :]
    Pv = np.where(lower, steps[None, :], 0.0)
    Pp = np.where(lower, steps * (t[:, None] - ends[None, :]) + 0.5 * steps**2, 0.0)
    return Pp, Pv


class MpcHorizon(NamedTuple):
    """Validated phases and their knots.

    Attributes:
        patches: per phase, the tuple of its contact patches.
        keys: per phase, the patches' value identity (:func:`patch_key`).
        durations: (P,) phase durations [s].
        steps: (N,) interval lengths [s].
        phase: (N,) phase index of each interval.
        t: (N + 1,) knot times from 0 [s].
    """

    patches: tuple[tuple[ContactPatch, ...], ...]
    keys: tuple[PhaseKey, ...]
    durations: np.ndarray
    steps: np.ndarray
    phase: np.ndarray
    t: np.ndarray

    @property
    def num_intervals(self) -> int:
        """N, the number of shooting intervals."""
        return len(self.steps)

    @classmethod
    def build(
        cls, phases: Sequence[tuple[Sequence[ContactPatch], float]], timestep: float
    ) -> MpcHorizon:
        """Validate ``phases`` and cut them into intervals of about ``timestep``.

        Raises:
            InvalidHorizonError: no phase, a phase that is not a (patches, duration)
                pair, without patches, with a non-patch, or a non-positive duration.
        """
        if isinstance(phases, (str, bytes)) or not isinstance(phases, Sequence):
            raise InvalidHorizonError(
                f"phases must be a list of (patches, duration) pairs, got {type(phases).__name__}"
            )
        if len(phases) == 0:
            raise InvalidHorizonError(
                "phases must hold at least one (patches, duration) pair, got none"
            )
        all_patches, keys, durations = [], [], []
        for index, entry in enumerate(phases):
            if (
                not isinstance(entry, Sequence)
                or isinstance(entry, (str, bytes))
                or len(entry) != 2
            ):
                raise InvalidHorizonError(
                    f"phases[{index}] must be a (patches, duration) pair, got {entry!r}"
                )
            patches, duration = entry
            if isinstance(patches, ContactPatch) or not isinstance(patches, Sequence):
                raise InvalidHorizonError(
                    f"phases[{index}] patches must be a list of ContactPatch, got {patches!r}"
                )
            if len(patches) == 0:
                raise InvalidHorizonError(
                    f"phases[{index}] must hold at least one ContactPatch, got none"
                )
            for j, patch in enumerate(patches):
                if not isinstance(patch, ContactPatch):
                    raise InvalidHorizonError(
                        f"phases[{index}] patch {j} must be a ContactPatch, got {type(patch).__name__}"
                    )
            try:
                seconds = float(duration)
            except (TypeError, ValueError):
                seconds = math.nan
            if not math.isfinite(seconds) or seconds <= 0.0:
                raise InvalidHorizonError(
                    f"phases[{index}] duration must be positive and finite, got {duration!r}"
                )
            all_patches.append(tuple(patches))
            keys.append(tuple(patch_key(patch) for patch in patches))
            durations.append(seconds)
        counts = [max(1, round(d / timestep)) for d in durations]
        steps = np.concatenate([np.full(n, d / n) for n, d in zip(counts, durations, strict=True)])
        phase = np.repeat(np.arange(len(durations)), counts)
        t = np.concatenate([[0.0], np.cumsum(steps)])
        return cls(tuple(all_patches), tuple(keys), np.array(durations), steps, phase, t)

    def check_target(
        self,
        com_target: np.ndarray,
        cache: dict[Any, bool],
        wrench_cone: tuple[np.ndarray, np.ndarray] | None = None,
    ) -> None:
        """Raise unless the last phase can hold the COM at rest at ``com_target``.

        A horizon ends with the COM at the target, at rest: the robot must then stay
        there, which static equilibrium on the last phase's contacts allows (one LP,
        or the half-planes of :func:`static_equilibrium_halfplanes` when the caller has
        the phase's wrench cone).

        Args:
            com_target: COM position at the end of the horizon [m].
            cache: answers so far, by last phase and target.
            wrench_cone: (A_O, O) of the last phase's contacts, if computed.

        Raises:
            InvalidHorizonError: the target is not in static equilibrium.
        """
        key = (self.keys[-1], com_target.tobytes())
        if key not in cache:
            if len(cache) > 512:  # a moving target: keep the cache small
                cache.clear()
            if wrench_cone is None:
                cache[key] = in_static_equilibrium(self.patches[-1], com_target)
            else:
                A, b = static_equilibrium_halfplanes(*wrench_cone)
                cache[key] = bool(np.all(A @ com_target[:2] - b <= _EQUILIBRIUM_TOL))
        if not cache[key]:
            raise InvalidHorizonError(
                f"com_target {np.round(com_target, 4)} is not in static equilibrium on the "
                f"contacts of the last phase (phases[{len(self.keys) - 1}]): the horizon "
                "cannot end there at rest"
            )
