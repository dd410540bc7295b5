"""A small warm-started LP over non-negative variables, through HiGHS (highspy).

Bretl-Lall projection solves one LP per polygon edge that differ only in their
objective: keeping one HiGHS model and its simplex basis between solves makes
each re-solve a few pivots.
"""

from __future__ import annotations

from typing import NamedTuple

import highspy
import numpy as np
import scipy.sparse as sp
from highspy._core import _Highs

from mc_gym.exceptions import SolverError

__all__ = ["EqualityLP", "LPResult"]


class LPResult(NamedTuple):
    """Outcome of one solve: ``status`` is "optimal", "infeasible" or "unbounded"."""

    status: str
    x: np.ndarray
    value: float


class EqualityLP:
    r"""Maximise :math:`c^\top \lambda` subject to :math:`A \lambda = b`, :math:`\lambda \geq 0`.

    Args:
        A: (m, R) equality matrix.
        b: (m,) right-hand side.
    """

    def __init__(self, A: np.ndarray, b: np.ndarray) -> None:
        A = np.asarray(A, dtype=float)
        self.num_vars = A.shape[1]
        # The bare binding: highspy.Highs adds Python callbacks that cost more than a re-solve.
        self._highs = _Highs()
        self._highs.setOptionValue("output_flag", False)
        self._highs.setOptionValue("presolve", "off")
        # Re-solves change only the objective: the last basis stays primal feasible.
        self._highs.setOptionValue("simplex_strategy", 4)  # primal simplex
        lp = highspy.HighsLp()
        lp.num_col_, lp.num_row_ = A.shape[1], A.shape[0]
        lp.col_cost_ = np.zeros(A.shape[1])
        lp.col_lower_ = np.zeros(A.shape[1])
        lp.col_upper_ = np.full(A.shape[1], highspy.kHighsInf)
        rhs = np.asarray(b, dtype=float)
        lp.row_lower_, lp.row_upper_ = rhs, rhs
        matrix = sp.csc_matrix(A)
        lp.a_matrix_.format_ = highspy.MatrixFormat.kColwise
        lp.a_matrix_.start_ = matrix.indptr
        lp.a_matrix_.index_ = matrix.indices
        lp.a_matrix_.value_ = matrix.data
        self._highs.passModel(lp)
        self._highs.changeObjectiveSense(highspy.ObjSense.kMaximize)
        self._columns = np.arange(A.shape[1], dtype=np.int32)

    def maximize(self, cost: np.ndarray) -> LPResult:
        """Solve with objective ``cost`` (R,), warm-started from the last basis."""
        self._highs.changeColsCost(self.num_vars, self._columns, np.asarray(cost, dtype=float))
        self._highs.run()
        status = self._highs.getModelStatus()
        if status == highspy.HighsModelStatus.kOptimal:
            x = np.asarray(self._highs.getSolution().col_value)
            return LPResult("optimal", x, float(np.dot(cost, x)))
        empty = np.zeros(0)
        if status == highspy.HighsModelStatus.kInfeasible:
            return LPResult("infeasible", empty, -np.inf)
        if status in (
            highspy.HighsModelStatus.kUnbounded,
            highspy.HighsModelStatus.kUnboundedOrInfeasible,
        ):
            # Unbounded-or-infeasible only arises with a non-zero cost: re-check feasibility.
            if self.maximize(np.zeros(self.num_vars)).status == "infeasible":
                return LPResult("infeasible", empty, -np.inf)
            return LPResult("unbounded", empty, np.inf)
        raise SolverError(f"HiGHS stopped with status {self._highs.modelStatusToString(status)}")
