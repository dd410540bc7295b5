r"""The dense QP of a control tick, and its solution by a solver named by a string.

.. math::

    \min_x \tfrac12 x^\top H x + c^\top x \quad \text{s.t.} \quad
    G x \leq h, \quad A x = b, \quad l \leq x \leq u.

DAQP is called directly: it takes one stack of rows with two-sided bounds,

.. math::

    \begin{bmatrix} l \\ -\infty \\ b \end{bmatrix} \leq
    \begin{bmatrix} x \\ G x \\ A x \end{bmatrix} \leq
    \begin{bmatrix} u \\ h \\ b \end{bmatrix},

the stack qpsolvers would build for it, without qpsolvers' problem checks and
bookkeeping (a tenth of a control tick). Every other solver goes through qpsolvers.
"""

from __future__ import annotations

from typing import Any, NamedTuple

import daqp
import numpy as np
import qpsolvers

__all__ = ["DenseQP", "solve_dense_qp"]

_DAQP_INFINITY = 1e30
_DAQP_EQUALITY = 5  # DAQP's sense flag of an equality row


class DenseQP(NamedTuple):
    """The matrices of the QP above, in qpsolvers' order."""

    H: np.ndarray
    c: np.ndarray
    G: np.ndarray
    h: np.ndarray
    A: np.ndarray
    b: np.ndarray
    lower: np.ndarray
    upper: np.ndarray


def solve_dense_qp(problem: DenseQP, solver: str, **kwargs: Any) -> np.ndarray | None:
    """The minimiser, or None when the solver finds none (or returns non-finite values).

    Args:
        problem: the QP.
        solver: a qpsolvers backend name; ``"daqp"`` is called directly.
        kwargs: solver settings, passed through.
    """
    if solver == "daqp":
        x = _solve_daqp(problem, **kwargs)
    else:
        x = qpsolvers.solve_qp(*problem, solver=solver, **kwargs)
    return None if x is None or not np.all(np.isfinite(x)) else np.asarray(x)


def _solve_daqp(problem: DenseQP, **settings: Any) -> np.ndarray | None:
    H, c, G, h, A, b, lower, upper = problem
    boxes, inequalities = len(c), len(h)
    upper_bounds = np.concatenate([upper, h, b])
    lower_bounds = np.concatenate([lower, np.full(inequalities, -_DAQP_INFINITY), b])
    sense = np.zeros(len(upper_bounds), dtype=np.intc)
    sense[boxes + inequalities :] = _DAQP_EQUALITY
    x, _, exitflag, _ = daqp.solve(
        H, c, np.concatenate([G, A]), upper_bounds, lower_bounds, sense, **settings
    )
    return x if exitflag > 0 else None
