r"""The QP step of the IK-and-statics SQP (:mod:`mc_gym.planning.ik_statics`).

At an iterate the step :math:`d = [\delta q, \delta\varphi]` solves

.. math::

    \min_d \tfrac12 d^\top H d + g^\top d \quad \text{s.t.} \quad
    \ell \leq d \leq u, \quad c_I + G d \leq 0, \quad c_E + A d = 0,

with the box the trust region and the joint limits, and its multipliers (inequality
rows, then equalities) raise the merit's penalty. When the linearised constraints are
inconsistent, the **elastic** step relaxes every one of them by a slack (free for
equalities, non-negative for inequalities) with the quadratic penalty
:data:`ELASTIC_WEIGHT` :math:`w`: it always has a solution, and its slacks shrink with
the residuals as the iterations converge.

With DAQP (the default) both QPs are solved in the compiled core
(``src/ik_core/daqp_step.cpp``, DAQP's C library): the rows are the bounds on
:math:`d`, the inequality rows, then the equalities (``sense`` 5: active, immutable),
and the elastic QP is the same call with the rows made soft (``sense`` bit 8) with one
reciprocal weight :math:`\rho` per row and side. DAQP then solves

.. math::

    \min_{d, s_l, s_u \geq 0} \tfrac12 d^\top H d + g^\top d
        + \sum_i \frac{s_{l,i}^2 + s_{u,i}^2}{2 \rho}
    \quad \text{s.t.} \quad b_l - s_l \leq C d \leq b_u + s_u,

and with :math:`\rho = 1 / w` that is the elastic QP: an inequality row's upper slack is
its non-negative slack, an equality's (:math:`b_l = b_u`) two one-sided slacks are never
both positive and together make its free slack. The bounds stay hard; the slacks live
in DAQP's dual, so the QP keeps the plain step's size.

Each solve's QPs carry on from one to the next the active set (DAQP's dual start:
consecutive linearisations are alike, and an elastic QP takes 19 active-set iterations
instead of 80 on the recorded requests, ``benchmarks/ik_requests.py``; the QPs are
strictly convex, so the step is the same from any start up to DAQP's tolerances) and
whether the plain QP was infeasible: the step after an infeasible plain QP is the
elastic one at once, and the plain QP is tried again the step after that (5 % of the
plain QPs so skipped would have been feasible).

Any other ``IKStaticsConfig.solver`` goes through qpsolvers (:func:`qpsolvers_steps`),
and so does the written-out elastic QP (:func:`elastic_step`) should DAQP fail on the
soft one, with ProxQP as the last resort.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np
import qpsolvers

__all__ = ["ELASTIC_WEIGHT", "elastic_step", "qpsolvers_steps"]

ELASTIC_WEIGHT = 1e6  # w; the compiled core's DaqpSteps::kElasticWeight
_SLACK_BOUND = 1e9

Step = tuple[np.ndarray | None, np.ndarray | None]


def elastic_step(
    evaluation: Any, lower: np.ndarray, upper: np.ndarray, solver: str
) -> np.ndarray | None:
    r"""The elastic QP with its slack variables, through qpsolvers (``solver``, then
    ProxQP as the robust fallback).

    A two-sided limit :math:`-b \leq y \leq b` (:math:`y = \tau + J d`, :math:`b \geq 0`:
    the torque rows, ``evaluation.mirrored``) shares one free slack :math:`s`,
    :math:`-b \leq y - s \leq b`, instead of one non-negative slack per side. At the
    optimum :math:`s = y - \operatorname{clamp}(y, -b, b)`, so both forms charge
    :math:`\tfrac{w}{2} \operatorname{dist}(y, [-b, b])^2` (the two one-sided slacks are
    :math:`\max(0, y - b)` and :math:`\max(0, -b - y)`, never both positive): the same
    problem in :math:`d`, with one slack fewer per joint."""
    H, g = evaluation.cost_hess, evaluation.cost_grad
    A, b = evaluation.eq_jac, -evaluation.eq
    G, h = evaluation.ineq_jac, -evaluation.ineq
    n, m_eq, m_in = len(g), len(b), len(h)
    upper_rows, lower_rows = np.asarray(evaluation.mirrored, dtype=int).reshape(-1, 2).T
    single = np.ones(m_in, dtype=bool)
    single[upper_rows] = single[lower_rows] = False
    pairs, singles = len(upper_rows), int(single.sum())
    slack_in = np.empty(m_in, dtype=int)
    slack_in[upper_rows] = slack_in[lower_rows] = np.arange(pairs)
    slack_in[single] = pairs + np.arange(singles)
    m_s = pairs + singles
    S = np.zeros((m_in, m_s))
    S[np.arange(m_in), slack_in] = 1.0
    S[lower_rows, slack_in[lower_rows]] = -1.0  # the lower row is y - s >= -b
    size = n + m_eq + m_s
    H_e = np.zeros((size, size))
    H_e[:n, :n] = H
    H_e[n:, n:] = ELASTIC_WEIGHT * np.eye(m_eq + m_s)
    g_e = np.concatenate([g, np.zeros(m_eq + m_s)])
    A_e = np.hstack([A, -np.eye(m_eq), np.zeros((m_eq, m_s))])
    G_e = np.hstack([G, np.zeros((m_in, m_eq)), -S])
    # Large finite bounds on the slacks: some backends reject infinite ones.
    lower_e = np.concatenate([lower, np.full(m_eq + pairs, -_SLACK_BOUND), np.zeros(singles)])
    upper_e = np.concatenate([upper, np.full(m_eq + m_s, _SLACK_BOUND)])
    for backend in dict.fromkeys((solver, "proxqp")):
        step = qpsolvers.solve_qp(H_e, g_e, G_e, h, A_e, b, lower_e, upper_e, solver=backend)
        if step is not None:
            return np.asarray(step)[:n]
    return None


def qpsolvers_steps(solver: str) -> Callable[..., Step]:
    """The SQP's QP step through qpsolvers' ``solver``: ``step(evaluation, lower, upper,
    elastic)`` (the evaluation's ``cost_grad`` the step's gradient) gives the step and the multipliers of a plain QP,
    or the elastic step (no multipliers) when the plain one fails or ``elastic`` asks
    for it alone; ``(None, None)`` when none is found."""

    def step(evaluation: Any, lower: np.ndarray, upper: np.ndarray, elastic: bool) -> Step:
        gradient = evaluation.cost_grad
        if not elastic:
            A, b = evaluation.eq_jac, -evaluation.eq
            G, h = evaluation.ineq_jac, -evaluation.ineq
            problem = qpsolvers.Problem(evaluation.cost_hess, gradient, G, h, A, b, lower, upper)
            solution = qpsolvers.solve_problem(problem, solver=solver)
            if solution.found and solution.x is not None:
                duals = [np.zeros(len(h)) if solution.z is None else solution.z]
                duals.append(np.zeros(len(b)) if solution.y is None else solution.y)
                return np.asarray(solution.x), np.concatenate(duals)
        return elastic_step(evaluation, lower, upper, solver), None

    return step
