r"""One dense QP of a condensed (single-shooting) MPC, through the named backend.

.. math::

    \min_x \tfrac12 x^\top H x + g^\top x \quad \text{s.t.} \quad
    C_{eq} x = d_{eq}, \quad l \leq C_{in} x \leq u

DAQP and ProxQP are called directly (their warm starts and iteration counts are
needed, and qpsolvers' conversions cost more than a small solve); any other
qpsolvers backend goes through ``qpsolvers.solve_problem``.
"""

from __future__ import annotations

from typing import NamedTuple

import daqp
import numpy as np
import proxsuite
import qpsolvers

__all__ = ["QpResult", "solve_dense_qp"]

_INF = 1e20


class QpResult(NamedTuple):
    """``status`` is "optimal", "infeasible" or the backend's failure status."""

    status: str
    x: np.ndarray
    iterations: int


def solve_dense_qp(
    H: np.ndarray | None,
    g: np.ndarray,
    C: np.ndarray,
    lower: np.ndarray,
    upper: np.ndarray,
    num_eq: int,
    solver: str,
    start: np.ndarray | None = None,
) -> QpResult:
    """Solve the QP of the module docstring.

    Args:
        H: (n, n) positive-definite Hessian; None for the identity (a least-distance
            problem, which DAQP solves without factorising it).
        g: (n,) linear cost.
        C: (m, n) constraint rows; the first ``num_eq`` are equalities
            (``lower == upper`` there).
        lower: (m,) lower bounds, -inf allowed.
        upper: (m,) upper bounds, +inf allowed.
        num_eq: number of equality rows.
        solver: "daqp", "proxqp" or another qpsolvers backend.
        start: primal warm start (DAQP infers its initial active set from it).

    Returns:
        The status, the solution and the backend's iteration count.
    """
    if H is None:
        H = _identity(len(g))
    if solver == "daqp":
        sense = np.zeros(len(lower), dtype=np.int32)
        sense[:num_eq] = 5
        lo = np.maximum(lower, -_INF)
        up = np.minimum(upper, _INF)
        kwargs = {} if start is None else {"primal_start": np.ascontiguousarray(start)}
        x, _, flag, info = daqp.solve(H, g, C, up, lo, sense, **kwargs)
        iterations = int(info["iterations"])
        if flag in (1, 2):
            return QpResult("optimal", np.asarray(x), iterations)
        status = "infeasible" if flag == -1 else f"daqp exit flag {flag}"
        return QpResult(status, np.zeros(len(g)), iterations)
    if solver == "proxqp":
        n, n_in = len(g), len(lower) - num_eq
        qp = proxsuite.proxqp.dense.QP(n, num_eq, n_in)
        qp.settings.eps_abs = 1e-8
        qp.settings.verbose = False
        qp.init(
            H,
            g,
            C[:num_eq],
            upper[:num_eq],
            C[num_eq:],
            np.maximum(lower[num_eq:], -_INF),
            np.minimum(upper[num_eq:], _INF),
        )
        if start is not None:
            qp.settings.initial_guess = proxsuite.proxqp.InitialGuess.WARM_START
            qp.solve(start, None, None)
        else:
            qp.solve()
        status = qp.results.info.status
        iterations = int(qp.results.info.iter)
        if status == proxsuite.proxqp.QPSolverOutput.PROXQP_SOLVED:
            return QpResult("optimal", np.array(qp.results.x), iterations)
        if status == proxsuite.proxqp.QPSolverOutput.PROXQP_PRIMAL_INFEASIBLE:
            return QpResult("infeasible", np.zeros(n), iterations)
        return QpResult(f"proxqp {status.name}", np.zeros(n), iterations)
    return _qpsolvers(H, g, C, lower, upper, num_eq, solver, start)


def _identity(size: int) -> np.ndarray:
    """The identity Hessian, made once per size (the backends only read it)."""
    if size not in _IDENTITIES:
        _IDENTITIES[size] = np.eye(size)
    return _IDENTITIES[size]


_IDENTITIES: dict[int, np.ndarray] = {}


def _qpsolvers(
    H: np.ndarray,
    g: np.ndarray,
    C: np.ndarray,
    lower: np.ndarray,
    upper: np.ndarray,
    num_eq: int,
    solver: str,
    start: np.ndarray | None,
) -> QpResult:
    rows_in = C[num_eq:]
    up, lo = upper[num_eq:], lower[num_eq:]
    has_up, has_lo = np.isfinite(up), np.isfinite(lo)
    G = np.vstack([rows_in[has_up], -rows_in[has_lo]])
    h = np.concatenate([up[has_up], -lo[has_lo]])
    problem = qpsolvers.Problem(H, g, G, h, C[:num_eq], upper[:num_eq])
    solution = qpsolvers.solve_problem(problem, solver=solver, initvals=start)
    if solution.found and solution.x is not None:
        return QpResult("optimal", np.asarray(solution.x), 0)
    return QpResult("infeasible", np.zeros(len(g)), 0)
