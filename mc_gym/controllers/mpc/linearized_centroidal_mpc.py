r"""Linearized centroidal predictive control (chapter §5.5, eq. 52, 56-58).

Controls are the COM accelerations :math:`u(k) = \ddot p_G(k)`, held over each
interval, with :math:`\dot L_G = 0`, so the state :math:`x = (p_G, \dot p_G)` follows
the double integrator of eq. 52,

.. math::

    p_G(k+1) = p_G(k) + \Delta t \, \dot p_G(k) + \tfrac12 \Delta t^2 u(k), \qquad
    \dot p_G(k+1) = \dot p_G(k) + \Delta t \, u(k).

The bilinear wrench-cone condition of eq. 53 is made linear by bounding the COM of
each phase in a polytope :math:`\mathcal{T}_p` (:class:`ComPolytope`): the dual
acceleration cone :math:`C_p u(k) \leq C_p g` (eq. 57) holds for any COM in it, and
the COM is kept there, :math:`P_p x(k) \leq 1` (eq. 58), at the knots and at the
middle Bézier control point :math:`p_G(k) + \tfrac{\Delta t}{2} \dot p_G(k)` of each
interval, so that the whole parabola between knots stays inside. Condensing the
states (eq. 45) leaves the QP of eq. 56 over :math:`U = (u(0), \dots, u(N-1))`, with
the terminal state :math:`x(N) = (p_{target}, 0)` as equalities (eq. 43).

Polytope of phase p: the box around the segment from the COM reference at the start
of the phase to the one at its end, ``com_margin`` wide (:mod:`com_references`: the
current COM, at each switch the straight COM-to-target line projected on the static
region of the contacts both phases share, then the target). Single-support phases
thus keep the COM over the stance foot: the conservatism the chapter warns about
(eq. 56-58 is a strict subproblem of eq. 54-55). Cones depend on the contacts and the
box only, and boxes are snapped to ``grid``, so a shifted horizon reuses them.
The Hessian :math:`H = H_1 \otimes I_3` depends on the steps only: its Cholesky factor
is cached with them and the solver gets the QP in least-distance form (identity
Hessian, :math:`U = T w`), which DAQP solves without factorising anything.
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from typing import Any, NamedTuple

import numpy as np
from numpy.typing import ArrayLike
from scipy.linalg.lapack import dtrtri

from mc_gym.contact import ContactPatch
from mc_gym.controllers.mpc.com_polytope import ComPolytope
from mc_gym.controllers.mpc.com_references import project_on_polygon, static_region
from mc_gym.controllers.mpc.dense_qp import solve_dense_qp
from mc_gym.controllers.mpc.mpc_config import MpcConfig, check_mass
from mc_gym.controllers.mpc.mpc_horizon import MpcHorizon, PhaseKey, check_vector, knot_maps
from mc_gym.controllers.mpc.mpc_solution import MpcSolution, failed_solution, shifted_intervals
from mc_gym.controllers.mpc.phase_wrench_cone import phase_wrench_cone

__all__ = ["LinearizedCentroidalMPC"]

_CACHE_SIZE = 512


class _HorizonMaps(NamedTuple):
    r"""What a horizon's steps and phase boundaries fix, in the least-distance variables.

    :math:`H = H_1 \otimes I_3` with :math:`H_1 = L L^\top`; :math:`U = T w`,
    :math:`T = L^{-\top} \otimes I_3`, makes the Hessian the identity.

    Attributes:
        Pp: (N + 1, N) knot positions from the accelerations, per axis (:func:`knot_maps`).
        Pv: (N + 1, N) knot velocities, per axis.
        factor: (N, N) :math:`L^\top` (w from U).
        inverse: (N, N) :math:`L^{-\top}` (U from w).
        linear: (N,) the linear cost is ``kron(linear, v0)`` on w.
        terminal: (6, 3N) x(N) from w.
        times: (K,) times [s] of the points kept in their polytopes: each interval's
            middle Bézier point, the inner knots, the first knot of each phase.
        points: (K, N) their positions from w, per axis.
        owner: (K,) the phase whose polytope holds each point.
    """

    Pp: np.ndarray
    Pv: np.ndarray
    factor: np.ndarray
    inverse: np.ndarray
    linear: np.ndarray
    terminal: np.ndarray
    times: np.ndarray
    points: np.ndarray
    owner: np.ndarray


class LinearizedCentroidalMPC:
    """COM accelerations in per-phase robust acceleration cones; one QP (§5.5).

    Args:
        mass: robot mass m [kg].
        config: settings; :meth:`MpcConfig.default_config` when None. Default solver
            "daqp" (several times faster than ProxQP here on these small dense QPs).
    """

    default_solver = "daqp"

    def __init__(self, mass: float, config: MpcConfig | None = None) -> None:
        self.mass = check_mass(mass)
        self.config = config if config is not None else MpcConfig.default_config()
        self.solver = self.config.solver or self.default_solver
        self.previous: MpcSolution | None = None
        self._previous_keys: tuple[PhaseKey, ...] = ()
        self._targets: dict[Any, bool] = {}
        self._regions: dict[PhaseKey, np.ndarray | None] = {}
        self._wrench_cones: dict[PhaseKey, tuple[np.ndarray, np.ndarray]] = {}
        self._cones: dict[Any, tuple[ComPolytope, tuple[np.ndarray, np.ndarray] | None]] = {}
        self._maps: dict[bytes, _HorizonMaps] = {}

    def solve(
        self,
        com: ArrayLike,
        com_vel: ArrayLike,
        phases: Sequence[tuple[Sequence[ContactPatch], float]],
        com_target: ArrayLike,
        warm_start: bool = True,
        angular_momentum: ArrayLike | None = None,
    ) -> MpcSolution:
        r"""Plan the COM through ``phases`` to ``com_target``, at rest at the end.

        Args:
            com: current COM position [m].
            com_vel: current COM velocity [m/s].
            phases: (patches, duration [s]) per contact phase, in order.
            com_target: COM position at the end of the horizon [m].
            warm_start: seed the QP with the previous solution, shifted.
            angular_momentum: current :math:`L_G` [kg m²/s], accepted for the common
                interface and not used: this formulation plans with
                :math:`\dot L_G = 0` (eq. 52), whatever :math:`L_G` is.

        Returns:
            The plan; ``success=False`` with a reason when no plan satisfies the
            constraints.

        Raises:
            InvalidHorizonError: malformed phases, state or target, or a target the
                last phase cannot hold at rest.
        """
        started = time.perf_counter()
        p0, v0 = check_vector(com, "com"), check_vector(com_vel, "com_vel")
        target = check_vector(com_target, "com_target")
        horizon = MpcHorizon.build(phases, self.config.timestep)
        last = len(horizon.keys) - 1
        horizon.check_target(
            target,
            self._targets,
            self._wrench_cone(horizon.patches[last], horizon.keys[last]),
        )
        polytopes, cones = self._phase_cones(horizon, p0, target)
        for phase_index, cone in enumerate(cones):
            if cone is None:
                reason = (
                    f"phase {phase_index}: no COM acceleration is feasible with the COM anywhere in its "
                    "polytope (the COM must travel farther than the contacts allow in one phase)"
                )
                return self._fail(horizon, reason, started)
        n = horizon.num_intervals
        g, C, lower, upper = self._qp(horizon, p0, v0, target, polytopes, cones)
        start = None
        index = (
            shifted_intervals(self.previous, self._previous_keys, p0, v0, horizon)
            if warm_start
            else None
        )
        if index is not None and self.previous is not None:
            old, keys = self.previous, self._previous_keys
            # same contacts: phase keys compared once per pair of phases, not per interval
            equal = np.array([[key == new for new in horizon.keys] for key in keys])
            same = (index >= 0) & equal[old.phase[np.maximum(index, 0)], horizon.phase]
            start = np.where(same[:, None], old.com_acc[np.maximum(index, 0)], 0.0).ravel()
        maps = self._horizon_maps(horizon)
        if start is not None:  # w = kron(L^T, I3) U
            start = (maps.factor @ start.reshape(n, 3)).ravel()
        result = solve_dense_qp(None, g, C, lower, upper, 6, self.solver, start)
        if result.status != "optimal":
            reason = (
                "no COM trajectory reaches com_target at rest within the horizon under the "
                f"acceleration cones and COM polytopes (QP {result.status})"
            )
            return self._fail(horizon, reason, started, result.iterations)
        acc = maps.inverse @ result.x.reshape(n, 3)
        com_knots = p0 + horizon.t[:, None] * v0 + maps.Pp @ acc
        vel_knots = v0 + maps.Pv @ acc
        solution = MpcSolution(
            success=True,
            t=horizon.t,
            com=com_knots,
            com_vel=vel_knots,
            com_acc=acc,
            solve_time=time.perf_counter() - started,
            reason="",
            phase=horizon.phase,
            angular_momentum=np.zeros((n + 1, 3)),
            wrenches=(),
            iterations=result.iterations,
            qp_count=1,
            warm_started=start is not None,
        )
        self.previous, self._previous_keys = solution, horizon.keys
        return solution

    def polytopes(
        self,
        com: ArrayLike,
        phases: Sequence[tuple[Sequence[ContactPatch], float]],
        com_target: ArrayLike,
    ) -> list[ComPolytope]:
        """The COM polytope of each phase (eq. 58) for this request."""
        horizon = MpcHorizon.build(phases, self.config.timestep)
        p0, target = check_vector(com, "com"), check_vector(com_target, "com_target")
        return self._phase_cones(horizon, p0, target)[0]

    def _fail(
        self, horizon: MpcHorizon, reason: str, started: float, iterations: int = 0
    ) -> MpcSolution:
        self.previous = None
        return failed_solution(horizon, reason, time.perf_counter() - started, iterations, 1)

    def _horizon_maps(self, horizon: MpcHorizon) -> _HorizonMaps:
        """The maps of :class:`_HorizonMaps`, cached by the steps and phase boundaries."""
        key = horizon.steps.tobytes() + horizon.phase.tobytes()
        if key not in self._maps:
            if len(self._maps) > 64:  # horizons of many lengths: keep the cache small
                self._maps.clear()
            cfg, h, n = self.config, horizon.steps, horizon.num_intervals
            Pp, Pv = knot_maps(h)
            V = Pv[1:]  # velocities at knots 1..N (per axis)
            H1 = 2.0 * (cfg.acc_weight * np.diag(h) + cfg.vel_weight * (V.T * h) @ V)
            factor = np.linalg.cholesky(H1)
            inverse = dtrtri(factor, lower=1)[0].T  # L^-T: U = kron(L^-T, I3) w
            gv = 2.0 * cfg.vel_weight * (V.T * h).sum(axis=1)  # g = kron(gv, v0) on U
            starts = np.flatnonzero(np.diff(horizon.phase)) + 1  # first interval of phases 1..
            knots = np.arange(1, n)
            times = np.concatenate([horizon.t[:-1] + 0.5 * h, horizon.t[knots], horizon.t[starts]])
            points = np.vstack([Pp[:-1] + 0.5 * h[:, None] * Pv[:-1], Pp[knots], Pp[starts]])
            owner = np.concatenate([horizon.phase, horizon.phase[knots - 1], horizon.phase[starts]])
            end = np.vstack([Pp[-1], Pv[-1]]) @ inverse  # x(N) rows, per axis
            self._maps[key] = _HorizonMaps(
                Pp,
                Pv,
                factor.T,
                inverse,
                inverse.T @ gv,
                np.kron(end, np.eye(3)),
                times,
                points @ inverse,
                owner,
            )
        return self._maps[key]

    def _region(self, patches: tuple[ContactPatch, ...], key: PhaseKey) -> np.ndarray | None:
        if key not in self._regions:
            A_O, origin = self._wrench_cone(patches, key)
            interior = [origin[:2], *(patch.center[:2] for patch in patches)]
            self._regions[key] = static_region(A_O, origin, self.config.reference_shrink, interior)
        return self._regions[key]

    def _phase_cones(
        self, horizon: MpcHorizon, p0: np.ndarray, target: np.ndarray
    ) -> tuple[list[ComPolytope], list[tuple[np.ndarray, np.ndarray] | None]]:
        cfg, count = self.config, len(horizon.keys)
        ends = np.cumsum(horizon.durations)
        references = [p0]
        for p in range(count - 1):
            # Straight from the COM to the target in time, pulled into the (shrunk)
            # static-equilibrium region of the contacts the two phases share.
            nominal = p0 + (target - p0) * ends[p] / ends[-1]
            shared = [i for i, key in enumerate(horizon.keys[p]) if key in horizon.keys[p + 1]]
            region = None
            if shared:
                patches = tuple(horizon.patches[p][i] for i in shared)
                region = self._region(patches, tuple(horizon.keys[p][i] for i in shared))
            if region is not None:
                nominal[:2] = project_on_polygon(nominal[:2], region)
            references.append(nominal)
        references.append(target)
        rounded = [np.round(r / cfg.grid) * cfg.grid for r in references]
        polytopes, cones = [], []
        for p in range(count):
            key = (horizon.keys[p], rounded[p].tobytes(), rounded[p + 1].tobytes())
            if key not in self._cones:
                if len(self._cones) > _CACHE_SIZE:  # long runs meet many polytopes
                    self._cones.clear()
                polytope = ComPolytope.around_segment(
                    rounded[p], rounded[p + 1], cfg.com_margin, cfg.height_margin
                )
                A_O, origin = self._wrench_cone(horizon.patches[p], horizon.keys[p])
                self._cones[key] = (polytope, polytope.acceleration_cone(A_O, origin))
            polytope, cone = self._cones[key]
            polytopes.append(polytope)
            cones.append(cone)
        return polytopes, cones

    def _wrench_cone(
        self, patches: tuple[ContactPatch, ...], key: PhaseKey
    ) -> tuple[np.ndarray, np.ndarray]:
        if key not in self._wrench_cones:
            origin = np.mean([patch.center for patch in patches], axis=0)
            self._wrench_cones[key] = (phase_wrench_cone(patches, origin), origin)
        return self._wrench_cones[key]

    def _qp(
        self,
        horizon: MpcHorizon,
        p0: np.ndarray,
        v0: np.ndarray,
        target: np.ndarray,
        polytopes: list[ComPolytope],
        cones: list[Any],
    ) -> tuple[np.ndarray, ...]:
        r"""Eq. 56-58 condensed, in least-distance form: :math:`\tfrac12 \|w\|^2 + g^\top w`,
        :math:`l \leq C w \leq u`, :math:`U = T w` (:class:`_HorizonMaps`).

        Rows: the terminal state (6 equalities), then the COM in its phase's polytope at
        each interval's middle Bézier point, at each knot but the first and last, and at
        the first knot of each phase, then the acceleration cones (eq. 57).
        """
        n, maps = horizon.num_intervals, self._horizon_maps(horizon)
        g = np.outer(maps.linear, v0).ravel()
        free = p0 + horizon.t[-1] * v0  # the last knot without controls
        owner = maps.owner
        R = np.array([p.rotation for p in polytopes])[owner]
        c = np.array([p.center for p in polytopes])[owner]
        e = np.array([p.half_extents for p in polytopes])[owner]
        # R^T (p_free + kron(row, I3) U): entry ((k, a), (j, d)) = row[k, j] R[k][d, a]
        box = np.einsum("kj,kda->kajd", maps.points, R).reshape(-1, 3 * n)
        offset = np.einsum("kda,kd->ka", R, c - p0 - maps.times[:, None] * v0)
        A_cones = [cones[p][0] for p in horizon.phase]
        sizes = np.array([len(A) for A in A_cones])
        # a cone row r of interval k: A_r u_k, u_k = sum_j L^-T[k, j] w_j
        cone = maps.inverse[np.repeat(np.arange(n), sizes), :, None] * np.vstack(A_cones)[:, None]
        cone = cone.reshape(-1, 3 * n)
        C = np.vstack([maps.terminal, box, cone])
        equal = np.concatenate([target - free, -v0])
        lower = np.concatenate([equal, (offset - e).ravel(), np.full(len(cone), -np.inf)])
        upper = np.concatenate(
            [equal, (offset + e).ravel(), np.concatenate([cones[p][1] for p in horizon.phase])]
        )
        return g, C, lower, upper
