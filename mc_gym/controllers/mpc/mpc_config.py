"""Settings shared by the three centroidal predictive controllers (chapter §5)."""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import Any

from mc_gym.exceptions import InvalidConfigurationError

__all__ = ["MpcConfig", "check_mass"]


@dataclass(frozen=True)
class MpcConfig:
    r"""Discretisation, weights and solver of a centroidal MPC.

    The cost of every formulation is the damping cost of eq. 40 / eq. 49 with the
    state reference :math:`x_{ref} = 0` on velocities and momentum:

    .. math::

        \sum_k \Delta t_k \left( w_a \|\ddot p_G(k)\|^2 + w_v \|\dot p_G(k+1)\|^2
        + w_L \|L_G(k+1)\|^2 + w_u \|u(k) / m g\|^2 \right)

    Attributes:
        timestep: target length :math:`\Delta T` of a shooting interval [s]; each phase
            is cut into ``round(duration / timestep)`` (at least one) equal intervals.
        solver: QP backend (``"daqp"``, ``"proxqp"`` or any other qpsolvers name);
            None picks the formulation's default, chosen by measurement.
        acc_weight: :math:`w_a`, on COM accelerations [1/(m/s²)²].
        vel_weight: :math:`w_v`, damping of COM velocities (ℓ_damp of eq. 40).
        momentum_weight: :math:`w_L`, on the angular momentum at the COM, in units of
            m · 1 m²/s (formulations that model it).
        wrench_weight: :math:`w_u`, regularisation of the contact wrenches in units of
            the weight m g (formulations whose controls are wrenches).
        com_margin: half-size [m] of the COM polytope around its reference segment,
            horizontally (linearized centroidal MPC, §5.5).
        height_margin: half-size [m] of the COM polytope vertically (§5.5).
        reference_shrink: at each contact switch the COM reference is the straight
            COM-to-target line, in time, projected on the static-equilibrium polygon of
            the contacts both phases share, scaled by this factor about its centroid
            (§5.5; 0 pins it to the centroid).
        grid: the polytopes' reference points are rounded to this grid [m], so that a
            shifted horizon meets the same polytopes (and cached cones) again.
        substeps: RK4 steps inside each shooting interval (nonlinear MPC, §5.2).
        max_iterations: SQP iterations at most (nonlinear MPC).
        tolerance: largest dynamics defect [SI] at which the SQP stops (nonlinear MPC).
    """

    timestep: float = 0.1
    solver: str | None = None
    acc_weight: float = 1.0
    vel_weight: float = 1.0
    momentum_weight: float = 100.0
    wrench_weight: float = 1e-2
    com_margin: float = 0.03
    height_margin: float = 0.02
    reference_shrink: float = 0.3
    grid: float = 0.01
    substeps: int = 2
    max_iterations: int = 20
    tolerance: float = 1e-6

    def __post_init__(self) -> None:
        for name in ("timestep", "com_margin", "height_margin", "grid", "tolerance"):
            value = getattr(self, name)
            if not isinstance(value, (int, float)) or not math.isfinite(value) or value <= 0:
                raise InvalidConfigurationError(
                    f"MpcConfig.{name} must be positive and finite, got {value!r}"
                )
        for name in ("acc_weight", "vel_weight", "momentum_weight", "wrench_weight"):
            value = getattr(self, name)
            if not isinstance(value, (int, float)) or not math.isfinite(value) or value < 0:
                raise InvalidConfigurationError(
                    f"MpcConfig.{name} must be non-negative and finite, got {value!r}"
                )
        if self.acc_weight + self.wrench_weight <= 0:
            raise InvalidConfigurationError(
                "MpcConfig.acc_weight and wrench_weight must not both be zero "
                "(the QP would not be strictly convex)"
            )
        for name in ("substeps", "max_iterations"):
            value = getattr(self, name)
            if not isinstance(value, int) or isinstance(value, bool) or value < 1:
                raise InvalidConfigurationError(
                    f"MpcConfig.{name} must be an integer >= 1, got {value!r}"
                )
        if not isinstance(self.reference_shrink, (int, float)) or not (
            0.0 <= self.reference_shrink <= 1.0
        ):
            raise InvalidConfigurationError(
                f"MpcConfig.reference_shrink must be in [0, 1], got {self.reference_shrink!r}"
            )
        if self.solver is not None and not isinstance(self.solver, str):
            raise InvalidConfigurationError(
                f"MpcConfig.solver must be a solver name or None, got {self.solver!r}"
            )
        if self.grid >= self.com_margin or self.grid >= self.height_margin:
            raise InvalidConfigurationError(
                f"MpcConfig.grid must be smaller than com_margin and height_margin, got {self.grid}"
            )

    @classmethod
    def default_config(cls, **overrides: Any) -> MpcConfig:
        """The defaults, with explicit ``overrides`` (validated)."""
        return replace(cls(), **overrides)


def check_mass(mass: float) -> float:
    """The robot mass [kg]: positive and finite."""
    try:
        value = float(mass)
    except (TypeError, ValueError):
        value = float("nan")
    if not math.isfinite(value) or value <= 0.0:
        raise InvalidConfigurationError(f"mass must be positive and finite, got {mass!r}")
    return value
