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
:math:`z_G` from its current value to the target's at rest.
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
from mc_gym.controllers.mpc.mpc_config import MpcConfig, check_mass
from mc_gym.controllers.mpc.mpc_horizon import MpcHorizon, PhaseKey, check_vector, knot_maps
from mc_gym.controllers.mpc.mpc_solution import MpcSolution, failed_solution, shifted_intervals

__all__ = ["LinearizedMPC", "height_profile"]

_G = 9.81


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
        self.previous: MpcSolution | None = None
        self._previous_keys: tuple[PhaseKey, ...] = ()
        self._targets: dict[Any, bool] = {}
        self._models: dict[PhaseKey, tuple[np.ndarray, np.ndarray, np.ndarray]] = {}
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
        n_u = int(offsets[-1])
        W = np.zeros((6 * n, n_u))
        for k, p in enumerate(horizon.phase):
            W[6 * k : 6 * k + 6, offsets[k] : offsets[k + 1]] = models[p][0]
        # Recursion x(k+1) = A_k x(k) + B_k r_k on x = (p_x, p_y, v_x, v_y, L_x, L_y), eq. 45.
        Phi = np.zeros((n + 1, 6, 6))
        Psi = np.zeros((n + 1, 6, 6 * n))
        Phi[0] = np.eye(6)
        for k in range(n):
            hk, f = h[k], fz[k]
            A = np.eye(6)
            A[0, 2] = A[1, 3] = hk
            A[4, 1], A[4, 3] = -f * hk, -f * hk**2 / 2
            A[5, 0], A[5, 2] = f * hk, f * hk**2 / 2
            B = np.zeros((6, 6))
            B[0, 0] = B[1, 1] = hk**2 / (2 * m)
            B[2, 0] = B[3, 1] = hk / m
            B[4, 3] = B[5, 4] = hk
            B[4, 1] = -f * hk**3 / (6 * m) + zint[k]
            B[5, 0] = f * hk**3 / (6 * m) - zint[k]
            Phi[k + 1] = A @ Phi[k]
            Psi[k + 1] = A @ Psi[k]
            Psi[k + 1, :, 6 * k : 6 * k + 6] += B
        L0 = (
            np.zeros(3)
            if angular_momentum is None
            else check_vector(angular_momentum, "angular_momentum")
        )
        x0 = np.array([p0[0], p0[1], v0[0], v0[1], L0[0], L0[1]])
        free = Phi @ x0  # (N + 1, 6)
        S = np.zeros((n + 1, 6, n_u))  # states from the stacked controls: Psi W, W block-sparse
        for k, p in enumerate(horizon.phase):
            S[:, :, offsets[k] : offsets[k + 1]] = Psi[:, :, 6 * k : 6 * k + 6] @ models[p][0]
        weights = np.repeat(h, 6) * np.tile([0, 0, cfg.vel_weight, cfg.vel_weight, 1, 1], n)
        weights[4::6] *= cfg.momentum_weight / m**2
        weights[5::6] *= cfg.momentum_weight / m**2
        Sx = S[1:].reshape(6 * n, n_u)
        acc_rows = W[np.add.outer(6 * np.arange(n), [0, 1]).ravel()] / m  # a_xy = F_xy / m
        acc_w = np.repeat(h, 2) * cfg.acc_weight
        reg = np.concatenate([np.full(sizes[k], h[k]) for k in range(n)]) * cfg.wrench_weight
        H = 2.0 * (
            (Sx.T * weights) @ Sx + (acc_rows.T * acc_w) @ acc_rows + np.diag(reg / (m * _G) ** 2)
        )
        g = 2.0 * (Sx.T * weights) @ free[1:].ravel()
        # Equalities: terminal state (eq. 43), vertical forces (eq. 44); then eq. 47-48.
        goal = np.array([target[0], target[1], 0.0, 0.0, 0.0, 0.0])
        eq_rows = [S[-1], W[6 * np.arange(n) + 2]]
        eq_rhs = [goal - free[-1], fz]
        blocks = []
        for k, p in enumerate(horizon.phase):
            rows = models[p][1]
            block = np.zeros((len(rows), n_u))
            block[:, offsets[k] : offsets[k + 1]] = rows
            blocks.append(block)
        C = np.vstack(eq_rows + blocks)
        rhs = np.concatenate(eq_rhs)
        n_in = len(C) - len(rhs)
        lower = np.concatenate([rhs, np.full(n_in, -np.inf)])
        upper = np.concatenate([rhs, np.zeros(n_in)])
        start = self._warm_start(horizon, p0, v0, offsets) if warm_start else None
        result = solve_dense_qp(H, g, C, lower, upper, len(rhs), self.solver, start)
        if result.status != "optimal":
            reason = (
                "no COM trajectory reaches com_target at rest within the horizon with forces in "
                f"friction cones and COPs in the contact polygons (QP {result.status})"
            )
            return self._fail(horizon, reason, started, result.iterations)
        u = result.x
        states = free + S @ u
        r = (W @ u).reshape(n, 6)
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
            wrenches=tuple(
                (models[p][2] @ u[offsets[k] : offsets[k + 1]]).reshape(-1, 6)
                for k, p in enumerate(horizon.phase)
            ),
            iterations=result.iterations,
            qp_count=1,
            warm_started=start is not None,
        )
        self.previous, self._previous_keys = solution, horizon.keys
        self._previous_u = [u[offsets[k] : offsets[k + 1]] for k in range(n)]
        return solution

    def _phase_model(
        self, horizon: MpcHorizon, p: int
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Controls of phase p (:func:`cop_controls`), cached by its contacts."""
        key = horizon.keys[p]
        if key not in self._models:
            self._models[key] = cop_controls(horizon.patches[p])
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
