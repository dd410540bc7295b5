r"""Linearized multi-contact predictive control (chapter §5.3, eq. 44-51).

A feed-forward COM height :math:`z_G(t)` fixes the vertical force of every interval,

.. math::

    \sum_{\text{contact } i} f_{iz}(k) = f_z(k) = m (\ddot z_G(k) + 9.81) \qquad \text{(eq. 44)}

and with :math:`z_G, f_z` known the Euler equation (15) becomes linear in the
horizontal state :math:`\tilde x = (p_x, p_y, \dot p_x, \dot p_y, L_x, L_y)`
(Nagasaka's observation): over an interval of length :math:`\Delta t` with constant
controls, resultant force F and resultant torque T at the world origin,

.. math::

    L_x(k+1) = L_x(k) + \Delta t \, T_x - f_z \int p_y \, dt + F_y \int z_G \, dt, \quad
    L_y(k+1) = L_y(k) + \Delta t \, T_y + f_z \int p_x \, dt - F_x \int z_G \, dt,

where :math:`\int p = \Delta t p + \tfrac12 \Delta t^2 \dot p + \tfrac16 \Delta t^3 F / m`
is linear too. Stacking the recursion gives eq. 45,
:math:`\tilde X = \Phi \tilde x_0 + \Psi U`.

Controls (eq. 46): per contact, its force :math:`f_i` and its COP, encoded linearly as
the wrench at the patch center O, :math:`\tau^{loc} = (y_C f_n, -x_C f_n, \tau_n)`
in the patch frame. Constraints: Coulomb friction on :math:`f_i` (eq. 47, the inner
pyramid) and the COP in the contact polygon (eq. 48), i.e. :math:`a \cdot (x_C, y_C)
\leq c f_n` for each edge. The yaw moment :math:`\tau_n` is left free: condition (12)
of Proposition 4 is missing from eq. 46-48, so yaw slippage is not considered (and
:math:`L_z`, bilinear in :math:`p_x F_y - p_y F_x`, is not modelled).

The cost of eq. 49 (:class:`MpcConfig`) condenses to eq. 50 and a single-shooting
QP over the stacked controls U, eq. 51 plus the equalities of eq. 44 and the terminal
state (eq. 43). Feed-forward height: the least-squares accelerations that take
:math:`z_G` from its current value to the target's at rest. The states see each
interval's controls through four resultant components only, so the QP is solved in
least-distance form (:mod:`least_distance_qp`): an identity Hessian after a change of
variables built from per-phase QR factors and one (4N, 4N) Cholesky factor.
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from mc_gym.contact import ContactPatch
from mc_gym.controllers.mpc.cop_controls import cop_controls
from mc_gym.controllers.mpc.dense_qp import solve_dense_qp
from mc_gym.controllers.mpc.least_distance_qp import (
    RHO,
    ResultantBasis,
    least_distance_qp,
    resultant_basis,
)
from mc_gym.controllers.mpc.mpc_config import MpcConfig, check_mass
from mc_gym.controllers.mpc.mpc_horizon import MpcHorizon, PhaseKey, check_vector, knot_maps
from mc_gym.controllers.mpc.mpc_solution import MpcSolution, failed_solution, shifted_intervals
from mc_gym.exceptions import InvalidConfigurationError

__all__ = ["LinearizedMPC", "height_profile"]

_G = 9.81


# (W, G, E) of :func:`cop_controls` and the controls' basis (:func:`resultant_basis`)
_PhaseModel = tuple[np.ndarray, np.ndarray, np.ndarray, ResultantBasis]


def height_profile(
    z0: float, vz0: float, z_target: float, steps: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    r"""Feed-forward COM height: least :math:`\sum \Delta t_k \ddot z_k^2` reaching the target at rest.

    Returns:
        (z, ż) at the N + 1 knots and z̈ (N,) per interval.
    """
    Pp, Pv = knot_maps(steps)
    T = float(np.sum(steps))
    M = np.vstack([Pp[-1], Pv[-1]])
    rhs = np.array([z_target - z0 - T * vz0, -vz0])
    scaled = M / steps  # D^-1 M^T, D = diag(steps)
    acc = scaled.T @ np.linalg.solve(M @ scaled.T, rhs)
    t = np.concatenate([[0.0], np.cumsum(steps)])
    return z0 + t * vz0 + Pp @ acc, vz0 + Pv @ acc, acc


class LinearizedMPC:
    """Contact forces at COPs under a feed-forward COM height; one QP (§5.3).

    Args:
        mass: robot mass m [kg].
        config: settings; :meth:`MpcConfig.default_config` when None. Default solver
            "daqp".
    """

    default_solver = "daqp"

    def __init__(self, mass: float, config: MpcConfig | None = None) -> None:
        self.mass = check_mass(mass)
        self.config = config if config is not None else MpcConfig.default_config()
        self.solver = self.config.solver or self.default_solver
        if self.config.wrench_weight <= 0:
            raise InvalidConfigurationError(
                "LinearizedMPC needs MpcConfig.wrench_weight > 0: a phase's controls outnumber "
                "the resultant components its dynamics see, so only that weight makes the QP "
                f"strictly convex, got {self.config.wrench_weight!r}"
            )
        self.previous: MpcSolution | None = None
        self._previous_keys: tuple[PhaseKey, ...] = ()
        self._targets: dict[Any, bool] = {}
        self._models: dict[PhaseKey, _PhaseModel] = {}
        self._previous_u: list[np.ndarray] = []

    def solve(
        self,
        com: ArrayLike,
        com_vel: ArrayLike,
        phases: Sequence[tuple[Sequence[ContactPatch], float]],
        com_target: ArrayLike,
        warm_start: bool = True,
        angular_momentum: ArrayLike | None = None,
    ) -> MpcSolution:
        """Plan the COM through ``phases`` to ``com_target``, at rest at the end.

        Args:
            com: current COM position [m].
            com_vel: current COM velocity [m/s].
            phases: (patches, duration [s]) per contact phase, in order.
            com_target: COM position at the end of the horizon [m].
            warm_start: seed the QP with the previous solution, shifted.
            angular_momentum: current :math:`L_G` [kg m²/s], zero when None; its z
                component is not modelled.

        Returns:
            The plan with its contact wrenches; ``success=False`` with a reason when
            the QP is infeasible.

        Raises:
            InvalidHorizonError: malformed phases, state or target, or a target the
                last phase cannot hold at rest.
        """
        started = time.perf_counter()
        p0, v0 = check_vector(com, "com"), check_vector(com_vel, "com_vel")
        target = check_vector(com_target, "com_target")
        horizon = MpcHorizon.build(phases, self.config.timestep)
        horizon.check_target(target, self._targets)
        m, cfg, n, h = self.mass, self.config, horizon.num_intervals, horizon.steps
        if n < 2:  # one constant acceleration cannot meet both the height and rest
            return self._fail(
                horizon,
                "a horizon of one interval cannot bring the COM to rest at its target",
                started,
            )
        z, vz, az = height_profile(p0[2], v0[2], target[2], h)
        if np.any(az <= -_G):
            return self._fail(
                horizon, "the feed-forward COM height falls faster than gravity", started
            )
        fz = m * (az + _G)
        zint = h * z[:-1] + 0.5 * h**2 * vz[:-1] + h**3 / 6.0 * az
        # Per interval: resultant r = (F, T) at the world origin = W_p u_k, u_k the phase's controls.
        models = [self._phase_model(horizon, p) for p in range(len(horizon.keys))]
        sizes = [models[p][0].shape[1] for p in horizon.phase]
        offsets = np.concatenate([[0], np.cumsum(sizes)]).astype(int)
        # Recursion x(k+1) = A_k x(k) + B_k rho_k on x = (p_x, p_y, v_x, v_y, L_x, L_y),
        # rho_k = (F_x, F_y, T_x, T_y) the resultant components that drive it; eq. 45.
        A = np.tile(np.eye(6), (n, 1, 1))
        A[:, 0, 2] = A[:, 1, 3] = h
        A[:, 4, 1], A[:, 4, 3] = -fz * h, -fz * h**2 / 2
        A[:, 5, 0], A[:, 5, 2] = fz * h, fz * h**2 / 2
        B = np.zeros((n, 6, RHO))
        B[:, 0, 0] = B[:, 1, 1] = h**2 / (2 * m)
        B[:, 2, 0] = B[:, 3, 1] = h / m
        B[:, 4, 2] = B[:, 5, 3] = h
        B[:, 4, 1] = -fz * h**3 / (6 * m) + zint
        B[:, 5, 0] = fz * h**3 / (6 * m) - zint
        Phi = np.zeros((n + 1, 6, 6))
        Psi = np.zeros((n + 1, 6, RHO * n))
        Phi[0] = np.eye(6)
        for k in range(n):
            Phi[k + 1] = A[k] @ Phi[k]
            Psi[k + 1] = A[k] @ Psi[k]
            Psi[k + 1, :, RHO * k : RHO * k + RHO] += B[k]
        L0 = (
            np.zeros(3)
            if angular_momentum is None
            else check_vector(angular_momentum, "angular_momentum")
        )
        x0 = np.array([p0[0], p0[1], v0[0], v0[1], L0[0], L0[1]])
        free = Phi @ x0  # (N + 1, 6)
        # Cost of eq. 49-50 on rho (Q, q) plus the regulariser d_k |u_k|^2 / 2.
        weights = np.repeat(h, 6) * np.tile([0, 0, cfg.vel_weight, cfg.vel_weight, 1, 1], n)
        weights[4::6] *= cfg.momentum_weight / m**2
        weights[5::6] *= cfg.momentum_weight / m**2
        Sx = Psi[1:].reshape(6 * n, RHO * n)
        acc_w = np.outer(h * cfg.acc_weight / m**2, [1.0, 1.0, 0.0, 0.0]).ravel()  # a = F / m
        Q = 2.0 * ((Sx.T * weights) @ Sx + np.diag(acc_w))
        q = 2.0 * (Sx.T * weights) @ free[1:].ravel()
        counts = np.bincount(horizon.phase, minlength=len(models))
        qp = least_distance_qp(
            [model[3] for model in models],
            counts,
            2.0 * h * cfg.wrench_weight / (m * _G) ** 2,
            Q,
            q,
            Psi[-1],
        )
        # Rows: terminal state (eq. 43), vertical forces (eq. 44), then eq. 47-48.
        goal = np.array([target[0], target[1], 0.0, 0.0, 0.0, 0.0])
        rhs = np.concatenate([goal - free[-1], fz])
        n_in = len(qp.M) - len(rhs)
        lower = np.concatenate([rhs, np.full(n_in, -np.inf)])
        upper = np.concatenate([rhs, np.zeros(n_in)])
        start = self._warm_start(horizon, p0, v0, offsets) if warm_start else None
        result = solve_dense_qp(
            None,  # the identity: least-distance form
            qp.f,
            qp.M,
            lower,
            upper,
            len(rhs),
            self.solver,
            None if start is None else qp.coordinates(start),
        )
        if result.status != "optimal":
            reason = (
                "no COM trajectory reaches com_target at rest within the horizon with forces in "
                f"friction cones and COPs in the contact polygons (QP {result.status})"
            )
            return self._fail(horizon, reason, started, result.iterations)
        u = qp.controls(result.x)
        # per phase, its intervals' controls (count, s): resultants and contact wrenches
        runs = np.split(u, offsets[np.cumsum(counts)[:-1]])
        controls = [run.reshape(c, -1) for run, c in zip(runs, counts, strict=True)]
        r = np.vstack([U @ model[0].T for U, model in zip(controls, models, strict=True)])
        wrenches = [U @ model[2].T for U, model in zip(controls, models, strict=True)]
        states = free + Psi @ r[:, [0, 1, 3, 4]].ravel()
        com_knots = np.column_stack([states[:, :2], z])
        vel = np.column_stack([states[:, 2:4], vz])
        momentum = np.column_stack([states[:, 4:6], np.full(n + 1, np.nan)])
        solution = MpcSolution(
            success=True,
            t=horizon.t,
            com=com_knots,
            com_vel=vel,
            com_acc=np.column_stack([r[:, :2] / m, az]),
            solve_time=time.perf_counter() - started,
            reason="",
            phase=horizon.phase,
            angular_momentum=momentum,
            wrenches=tuple(w.reshape(-1, 6) for run in wrenches for w in run),
            iterations=result.iterations,
            qp_count=1,
            warm_started=start is not None,
        )
        self.previous, self._previous_keys = solution, horizon.keys
        self._previous_u = [u[offsets[k] : offsets[k + 1]] for k in range(n)]
        return solution

    def _phase_model(self, horizon: MpcHorizon, p: int) -> _PhaseModel:
        """Controls of phase p (:func:`cop_controls`) and their basis, cached by its contacts."""
        key = horizon.keys[p]
        if key not in self._models:
            W, G, E = cop_controls(horizon.patches[p])
            # local rows: the vertical force (eq. 44), then friction and COPs (eq. 47-48)
            basis = resultant_basis(W[[0, 1, 3, 4]], W[2:3], G)
            self._models[key] = (W, G, E, basis)
        return self._models[key]

    def _warm_start(
        self, horizon: MpcHorizon, p0: np.ndarray, v0: np.ndarray, offsets: np.ndarray
    ) -> np.ndarray | None:
        index = shifted_intervals(self.previous, self._previous_keys, p0, v0, horizon)
        if index is None or self.previous is None:
            return None
        old, keys = self.previous, self._previous_keys
        start = np.zeros(int(offsets[-1]))
        for k, j in enumerate(index):
            if j >= 0 and keys[old.phase[j]] == horizon.keys[horizon.phase[k]]:
                start[offsets[k] : offsets[k + 1]] = self._previous_u[j]
        return start

    def _fail(
        self, horizon: MpcHorizon, reason: str, started: float, iterations: int = 0
    ) -> MpcSolution:
        self.previous = None
        return failed_solution(horizon, reason, time.perf_counter() - started, iterations, 1)
