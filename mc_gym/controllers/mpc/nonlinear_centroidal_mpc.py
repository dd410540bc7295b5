r"""Nonlinear multi-contact predictive control (chapter §5.2, eq. 40-43).

The optimal-control problem

.. math::

    \min_{x, u} \sum_k \ell_{damp}(\dot p_G(k)) + \ell_u(u(k)) \quad \text{(eq. 40)}
    \quad \text{s.t.} \quad x(k+1) = \Phi(x(k), u(k)) \;\text{(41)}, \quad
    u(k) \in \mathcal{C}_k \;\text{(42)}, \quad x(N) = x_{goal} \;\text{(43)}

keeps the full Newton-Euler state :math:`x = (p_G, \dot p_G, L_G)` and takes as
controls the contact wrenches :math:`u = [w_1 \cdots w_m]`, each at its patch center
and held over the interval; :math:`\mathcal{C}_k` is the product of the patches'
contact wrench cones :math:`A_i w_i \leq 0` (Prop. 3 / Prop. 5, vertex forces in
friction pyramids). :math:`\Phi` is the RK4 flow of eq. 15
(:func:`centroidal_flow`), bilinear through :math:`p_G \times F`.

Multiple shooting: states and controls are both variables, linked by eq. 41 as
equality constraints. Sequential quadratic programming linearises eq. 41 around the
current iterate and solves the sparse QP with ProxQP (cost Hessian exact, the
constraints' curvature dropped: a Gauss-Newton SQP), taking full steps until the
dynamics defect falls below ``tolerance``. The linearised angular-momentum rows carry
l1 slacks (elastic mode, an exact penalty), so a poor first linearisation never
makes the QP infeasible; at a converged iterate they vanish, which the defect checks
on the true RK4 flow. Each QP is warm-started from the last,
and a new call from the previous solution shifted in time.
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from typing import Any

import numpy as np
import proxsuite
import scipy.sparse as sp
from numpy.typing import ArrayLike

from mc_gym.contact import GRAVITY, ContactPatch, contact_wrench_cone
from mc_gym.contact.spatial import skew
from mc_gym.controllers.mpc.centroidal_dynamics import centroidal_flow
from mc_gym.controllers.mpc.mpc_config import MpcConfig, check_mass
from mc_gym.controllers.mpc.mpc_horizon import MpcHorizon, PhaseKey, check_vector
from mc_gym.controllers.mpc.mpc_solution import MpcSolution, failed_solution, shifted_intervals
from mc_gym.controllers.mpc.shooting_qp import dynamics_rows, shooting_cost

__all__ = ["NonlinearCentroidalMPC"]

_INF = 1e20
_ELASTIC_PENALTY = 1e3  # per unit of angular-momentum defect [kg m²/s]


class NonlinearCentroidalMPC:
    """Newton-Euler with angular momentum, contact wrenches, multiple shooting, SQP (§5.2).

    Args:
        mass: robot mass m [kg].
        config: settings; :meth:`MpcConfig.default_config` when None. Solver: ProxQP's
            sparse backend (the only one used here; ``config.solver`` must be None or
            "proxqp").
    """

    def __init__(self, mass: float, config: MpcConfig | None = None) -> None:
        self.mass = check_mass(mass)
        self.config = config if config is not None else MpcConfig.default_config()
        if self.config.solver not in (None, "proxqp"):
            from mc_gym.exceptions import InvalidConfigurationError

            raise InvalidConfigurationError(
                "NonlinearCentroidalMPC solves its sparse QPs with ProxQP: "
                f"MpcConfig.solver must be None or 'proxqp', got {self.config.solver!r}"
            )
        self.solver = "proxqp"
        self.previous: MpcSolution | None = None
        self._previous_keys: tuple[PhaseKey, ...] = ()
        self._targets: dict[Any, bool] = {}
        self._cones: dict[Any, np.ndarray] = {}
        self._dual = np.zeros(0)  # equality multipliers of the last solution
        self._cone_dual = (np.zeros(0), np.zeros(1, dtype=int))  # its cone multipliers

    def solve(
        self,
        com: ArrayLike,
        com_vel: ArrayLike,
        phases: Sequence[tuple[Sequence[ContactPatch], float]],
        com_target: ArrayLike,
        warm_start: bool = True,
        angular_momentum: ArrayLike | None = None,
    ) -> MpcSolution:
        """Plan the COM and angular momentum through ``phases`` to rest at ``com_target``.

        Args:
            com: current COM position [m].
            com_vel: current COM velocity [m/s].
            phases: (patches, duration [s]) per contact phase, in order.
            com_target: COM position at the end of the horizon [m].
            warm_start: start the SQP from the previous solution, shifted.
            angular_momentum: current :math:`L_G` [kg m²/s], zero when None.

        Returns:
            The plan with its contact wrenches; ``success=False`` with a reason when a
            QP is infeasible or the SQP does not converge.

        Raises:
            InvalidHorizonError: malformed phases, state or target, or a target the
                last phase cannot hold at rest.
        """
        started = time.perf_counter()
        p0, v0 = check_vector(com, "com"), check_vector(com_vel, "com_vel")
        L0 = (
            np.zeros(3)
            if angular_momentum is None
            else check_vector(angular_momentum, "angular_momentum")
        )
        target = check_vector(com_target, "com_target")
        horizon = MpcHorizon.build(phases, self.config.timestep)
        horizon.check_target(target, self._targets)
        cfg, m, n, h = self.config, self.mass, horizon.num_intervals, horizon.steps
        scale = m * 9.81  # wrench variables in units of the weight
        counts = [len(horizon.patches[p]) for p in horizon.phase]
        u_off = 9 * (n + 1) + 6 * np.concatenate([[0], np.cumsum(counts)]).astype(int)
        n_var = int(u_off[-1])
        # r_k = W_k u_k: resultant (F, T) at the world origin of interval k's wrenches
        W = []
        for p in horizon.phase:
            blocks = []
            for patch in horizon.patches[p]:
                block = np.zeros((6, 6))
                block[:3, :3] = block[3:, 3:] = np.eye(3)
                block[3:, :3] = skew(patch.center)
                blocks.append(scale * block)
            W.append(np.hstack(blocks))
        H, g = shooting_cost(h, W, u_off, cfg, m)
        C, upper = self._cones_rows(horizon, u_off, n_var)
        x_init = np.concatenate([p0, v0, L0])
        x_goal = np.concatenate([target, np.zeros(6)])
        z, y_dual, z_dual, warm = self._initial_guess(
            horizon, x_init, x_goal, W, u_off, n_var, warm_start
        )
        # Elastic mode: l1 slacks s+, s- >= 0 on the linearised angular-momentum rows keep
        # every QP feasible; an exact penalty, they vanish at a feasible SQP fixed point.
        n_slack = 6 * n
        H = sp.block_diag([H, 1e-6 * sp.identity(n_slack)], format="csc")
        g = np.concatenate([g, np.full(n_slack, _ELASTIC_PENALTY)])
        C = sp.block_diag([C, sp.identity(n_slack)], format="csc")
        lower = np.concatenate([np.full(C.shape[0] - n_slack, -_INF), np.zeros(n_slack)])
        upper = np.concatenate([upper, np.full(n_slack, _INF)])
        rows = (9 * (np.arange(n)[:, None] + 1) + np.arange(6, 9)).ravel()
        slack = sp.csc_matrix(
            (
                np.concatenate([-np.ones(3 * n), np.ones(3 * n)]),
                (np.tile(rows, 2), np.arange(n_slack)),
            ),
            shape=(9 * (n + 2), n_slack),
        )
        z = np.concatenate([z, np.zeros(n_slack)])
        if z_dual is not None:
            z_dual = np.concatenate([z_dual, np.zeros(n_slack)])
        qp = proxsuite.proxqp.sparse.QP(n_var + n_slack, 9 * (n + 2), C.shape[0])
        qp.settings.eps_abs = 1e-7
        qp.settings.eps_primal_inf = 1e-9  # the default 1e-4 flags feasible QPs here
        qp.settings.verbose = False
        qp.settings.initial_guess = proxsuite.proxqp.InitialGuess.WARM_START
        # Start the augmented Lagrangian with small penalties 1/mu: a start near the
        # optimum (a shifted previous plan) then converges in a couple of iterations.
        qp.settings.default_mu_eq, qp.settings.default_mu_in = (
            (1e-6, 1e-4) if warm else (1e-5, 1e-3)
        )
        if warm:
            qp.settings.default_rho = 1e-8
        qp_iterations, defect = 0, np.inf
        for sqp in range(cfg.max_iterations + 1):
            X = z[: 9 * (n + 1)].reshape(n + 1, 9)
            R = np.array([W[k] @ z[u_off[k] : u_off[k + 1]] for k in range(n)])
            flow, Jx, Jr = centroidal_flow(X[:-1], R, h, m, cfg.substeps)
            defect = float(np.max(np.abs(X[1:] - flow)))
            if sqp > 0 and defect < cfg.tolerance:
                break
            if sqp == cfg.max_iterations:
                break
            A, b = dynamics_rows(X, R, flow, Jx, Jr, W, u_off, n_var, x_init, x_goal)
            A = sp.hstack([A, slack], format="csc")
            if sqp == 0:
                qp.init(H, g, A, b, C, lower, upper)
            else:
                qp.update(A=A, b=b)
            qp.solve(z, y_dual, z_dual)
            qp_iterations += int(qp.results.info.iter)
            status = qp.results.info.status
            if status != proxsuite.proxqp.QPSolverOutput.PROXQP_SOLVED:
                reason = (
                    "no trajectory reaches com_target at rest within the horizon with wrenches in "
                    f"the contact wrench cones (SQP iteration {sqp}: {status.name})"
                )
                self.previous = None
                return failed_solution(
                    horizon, reason, time.perf_counter() - started, qp_iterations, sqp + 1
                )
            z, y_dual, z_dual = qp.results.x.copy(), qp.results.y.copy(), qp.results.z.copy()
        sqp_count = sqp
        if defect >= cfg.tolerance:
            reason = f"SQP did not converge in {cfg.max_iterations} iterations (dynamics defect {defect:.2e})"
            self.previous = None
            return failed_solution(
                horizon, reason, time.perf_counter() - started, qp_iterations, sqp_count
            )
        X = z[: 9 * (n + 1)].reshape(n + 1, 9)
        wrenches = tuple(scale * z[u_off[k] : u_off[k + 1]].reshape(-1, 6) for k in range(n))
        acc = np.array([w[:, :3].sum(axis=0) / m for w in wrenches]) + GRAVITY
        solution = MpcSolution(
            success=True,
            t=horizon.t,
            com=X[:, :3].copy(),
            com_vel=X[:, 3:6].copy(),
            com_acc=acc,
            solve_time=time.perf_counter() - started,
            reason="",
            phase=horizon.phase,
            angular_momentum=X[:, 6:].copy(),
            wrenches=wrenches,
            iterations=qp_iterations,
            qp_count=sqp_count,
            warm_started=warm,
        )
        self.previous, self._previous_keys = solution, horizon.keys
        self._dual = np.zeros(0) if y_dual is None else y_dual
        if z_dual is not None:
            offsets = self._cone_offsets(horizon)
            self._cone_dual = (z_dual[: offsets[-1]], offsets)
        return solution

    def _cones_rows(
        self, horizon: MpcHorizon, u_off: np.ndarray, n_var: int
    ) -> tuple[sp.csc_matrix, np.ndarray]:
        """Eq. 42: every wrench in its patch's contact wrench cone, :math:`A_i w_i \\leq 0`."""
        rows, cols, vals, count = [], [], [], 0
        for k, p in enumerate(horizon.phase):
            for i, patch in enumerate(horizon.patches[p]):
                key = horizon.keys[p][i]
                if key not in self._cones:
                    self._cones[key] = (
                        np.zeros((0, 6))
                        if patch.bilateral
                        else contact_wrench_cone([patch], patch.center)
                    )
                A = self._cones[key]
                r, c = np.nonzero(np.ones_like(A))
                rows.append(count + r)
                cols.append(u_off[k] + 6 * i + c)
                vals.append(A.ravel())
                count += len(A)
        C = sp.csc_matrix(
            (np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))),
            shape=(count, n_var),
        )
        return C, np.zeros(count)

    def _cone_offsets(self, horizon: MpcHorizon) -> np.ndarray:
        """(N + 1,) first row of each interval's cone constraints (cones cached)."""
        sizes = [sum(len(self._cones[key]) for key in horizon.keys[p]) for p in horizon.phase]
        return np.concatenate([[0], np.cumsum(sizes)]).astype(int)

    def _initial_guess(
        self,
        horizon: MpcHorizon,
        x_init: np.ndarray,
        x_goal: np.ndarray,
        W: list[np.ndarray],
        u_off: np.ndarray,
        n_var: int,
        warm_start: bool,
    ) -> tuple[np.ndarray, np.ndarray | None, np.ndarray | None, bool]:
        """Cold: the COM on the straight line, weight shared by the contacts; warm: the last plan, shifted."""
        n = horizon.num_intervals
        z = np.zeros(n_var)
        s = horizon.t / horizon.t[-1]
        X = np.zeros((n + 1, 9))
        X[:, :3] = (1 - s)[:, None] * x_init[:3] + s[:, None] * x_goal[:3]
        for k, p in enumerate(horizon.phase):
            count = len(horizon.patches[p])
            u = np.zeros((count, 6))
            u[:, 2] = 1.0 / count  # weight (in units of m g) on the normals' z
            z[u_off[k] : u_off[k + 1]] = u.ravel()
        index = (
            shifted_intervals(self.previous, self._previous_keys, x_init[:3], x_init[3:6], horizon)
            if warm_start
            else None
        )
        warm = index is not None and self.previous is not None
        y_dual = z_dual = None
        if warm and self.previous is not None and index is not None:
            old, keys = self.previous, self._previous_keys
            scale = self.mass * 9.81
            old_y, (old_z, old_off) = self._dual, self._cone_dual
            new_off = self._cone_offsets(horizon)
            y_dual = np.zeros(9 * (n + 2))
            z_dual = np.zeros(int(new_off[-1]))
            for k, j in enumerate(index):
                if j < 0:
                    continue
                X[k + 1] = np.concatenate(
                    [old.com[j + 1], old.com_vel[j + 1], old.angular_momentum[j + 1]]
                )
                y_dual[9 * (k + 1) : 9 * (k + 2)] = old_y[9 * (j + 1) : 9 * (j + 2)]
                if keys[old.phase[j]] == horizon.keys[horizon.phase[k]]:
                    z[u_off[k] : u_off[k + 1]] = old.wrenches[j].ravel() / scale
                    z_dual[new_off[k] : new_off[k + 1]] = old_z[old_off[j] : old_off[j + 1]]
        X[0], X[-1] = x_init, x_goal
        z[: 9 * (n + 1)] = X.ravel()
        return z, y_dual, z_dual, warm
