r"""Inverse kinematics-and-statics: a configuration and contact forces for a set of contacts (§3.2).

Unknowns: the configuration :math:`q` (free flyer on its manifold) and the forces
:math:`f_{ij} = m g \, \varphi_{ij}` at every vertex of every force-bearing contact,
in the contact frame (see :mod:`mc_gym.planning.contact_terms`). Constraints 1-4 of
§3.2:

.. math::

    \tau_s(q, f) = g(q) - \sum_{ij} J_{ij}(q)^\top f_{ij}, \qquad
    \tau_s^{\text{base}} = 0, \qquad |\tau_s^{\text{joints}}| \leq \tau_{\max},

    q_{\min} \leq q \leq q_{\max}, \qquad F \varphi_{ij} \leq 0 \ \text{(unilateral)},

plus the contact geometry of each contact. The objective is obj₁ or obj₂ (eq. 24-25):

.. math::

    \alpha \| q \ominus q_{\text{guide}} \|_W^2
    + \beta \| \text{pose}_{\bar c}(q) - \text{target} \|^2 + \gamma \| \varphi \|^2.

SQP: each iteration linearises the constraints — :math:`\partial \tau_s / \partial q`
from pinocchio's static-torque derivatives (forces held in their local frames),
:math:`\partial \tau_s / \partial f = -J^\top` — and solves a QP through qpsolvers
inside a trust region; an :math:`\ell_1` merit function with backtracking decides the
step, its penalty raised above the QP's multipliers as they come
(:meth:`~mc_gym.planning.ik_statics_problem.IKStaticsProblem.raise_penalty`). Success
is judged on the true nonlinear constraints, collision avoidance (constraint 5,
:mod:`mc_gym.planning.collision_constraints`) included.

The evaluation of the constraints, their Jacobians and the objective is compiled C++
(:mod:`mc_gym.planning.ik_statics_problem`); the iterations, the QP steps (DAQP through
its Python binding) and the line search are here.

Before the SQP, a necessary condition: two contacts farther apart than the kinematic
chain between their surfaces can ever span (:mod:`mc_gym.planning.reach_bound`)
fail at once, with no iteration.
"""

from __future__ import annotations

import time
from collections.abc import Iterable

import daqp
import numpy as np
import qpsolvers

from mc_gym.exceptions import InvalidStanceError
from mc_gym.planning.contact_terms import bears_force
from mc_gym.planning.ik_statics_config import IKStaticsConfig
from mc_gym.planning.ik_statics_problem import Evaluation, IKStaticsProblem, joint_box
from mc_gym.planning.reach_bound import unreachable_pair
from mc_gym.planning.rest_guide import rest_guide
from mc_gym.planning.statics_result import StaticsResult
from mc_gym.robots import Robot
from mc_gym.scenes import Scene
from mc_gym.stance import Contact, Pose

__all__ = ["solve_ik_statics"]

_ELASTIC_WEIGHT = 1e6
_SLACK_BOUND = 1e9
_NO_BOUND = 1e30  # DAQP's infinity
_DAQP_SOFT, _DAQP_EQUALITY = 8, 5  # ``sense`` bits: soft; active and immutable
_FORCE_BOUND = 1e3  # |φ| bound in units of m g: keeps every QP bounded
_MIN_RADIUS = 1e-4  # [rad or m] smallest trust region before giving up
_BACKTRACKING = (1.0, 0.5, 0.25, 0.125)  # then a smaller trust region, new QP
_RESTORATION_STEPS = 3  # feasibility steps tried on a stalled solve before it fails


def _check_contacts(robot: Robot, scene: Scene, contacts: Iterable[Contact]) -> list[Contact]:
    checked = list(contacts)
    if not checked:
        raise InvalidStanceError("contacts must hold at least one contact, got none")
    allowed = set(scene.allowed_pairs)
    for contact in checked:
        if contact.robot_surface not in robot.surfaces:
            raise InvalidStanceError(f"unknown robot surface {contact.robot_surface!r}")
        if contact.env_surface not in scene.surfaces:
            raise InvalidStanceError(f"unknown environment surface {contact.env_surface!r}")
        pair = (contact.robot_surface, contact.env_surface)
        if pair not in allowed and contact not in scene.start.contacts:
            raise InvalidStanceError(f"contact pair {pair} is not in scene.allowed_pairs")
    return checked


def _qp_step(
    evaluation: Evaluation,
    bounds: tuple[np.ndarray, np.ndarray],
    solver: str,
    warm: _WarmStart | None = None,
) -> tuple[np.ndarray | None, np.ndarray | None]:
    r"""The SQP step and the multipliers of the linearised constraints (inequality rows,
    then equalities); when those are inconsistent, an elastic step (no multipliers).

    The elastic QP relaxes every linearised constraint by a slack (free for
    equalities, non-negative for inequalities) with the quadratic penalty
    :data:`_ELASTIC_WEIGHT` :math:`w`: it always has a solution, and its slacks shrink
    with the residuals as the iterations converge.

    A two-sided limit :math:`-b \leq y \leq b` (:math:`y = \tau + J d`, :math:`b \geq 0`:
    the torque rows, :attr:`Evaluation.mirrored`) shares one free slack :math:`s`,
    :math:`-b \leq y - s \leq b`, instead of one non-negative slack per side. At the
    optimum :math:`s = y - \operatorname{clamp}(y, -b, b)`, so both forms charge
    :math:`\tfrac{w}{2} \operatorname{dist}(y, [-b, b])^2` (the two one-sided slacks
    are :math:`\max(0, y - b)` and :math:`\max(0, -b - y)`, never both positive): the
    same problem in :math:`d`, with one slack fewer per joint.

    With DAQP both QPs are one call on the same rows (:class:`_DaqpRows`), the elastic
    one as DAQP's soft constraints, without slack variables. ``warm`` carries from one
    QP of a solve to the next the active set and whether the plain QP was infeasible:
    consecutive linearisations are alike, so the step after an infeasible plain QP is
    the elastic one at once, and the plain QP is tried again the step after that. On
    the recorded requests (``benchmarks/ik_requests.py``) 5 % of the plain QPs so
    skipped would have been feasible; the elastic step is then the plain one up to its
    slacks :math:`\lambda / w`, and the penalty waits a step for the multipliers.
    """
    if solver == "daqp":
        rows = _DaqpRows(evaluation, bounds)
        warm = warm or _WarmStart()
        skip, warm.plain_infeasible = warm.plain_infeasible, False
        if not skip:
            solved = rows.solve(soft=False, warm=warm)
            if solved is not None:
                return solved
            warm.plain_infeasible = True
        solved = rows.solve(soft=True, warm=warm)
        if solved is not None:
            return solved[0], None
        return _elastic_step(evaluation, bounds, solver), None
    H, g = evaluation.cost_hess, evaluation.cost_grad
    A, b = evaluation.eq_jac, -evaluation.eq
    G, h = evaluation.ineq_jac, -evaluation.ineq
    lower, upper = bounds
    solution = qpsolvers.solve_problem(
        qpsolvers.Problem(H, g, G, h, A, b, lower, upper), solver=solver
    )
    if solution.found and solution.x is not None:
        duals = [np.zeros(len(h)) if solution.z is None else solution.z]
        duals.append(np.zeros(len(b)) if solution.y is None else solution.y)
        return np.asarray(solution.x), np.concatenate(duals)
    return _elastic_step(evaluation, bounds, solver), None


class _WarmStart:
    r"""What a solve's QPs pass on: the last one's multipliers, DAQP's warm start for
    the next, and whether the last plain QP was infeasible (:func:`_qp_step`).

    DAQP sets its initial working set from the signs of ``dual_start``. The QPs of an
    SQP differ little from one iteration to the next, and so do their active sets:
    started from the last one, the active-set method takes a few iterations instead of
    building the set from scratch (on the recorded requests, an elastic QP took 80
    iterations cold and 19 warm; the plain QPs, quick cold, gained nothing). The QPs
    are strictly convex, so the step is the same from any start (up to DAQP's
    tolerances; a degenerate QP's multipliers may differ, and they raise the merit's
    penalty, but warm-starting the plain QPs changed none of the 1 800 outcomes). A QP
    of another size (the collision rows change) starts cold.
    """

    def __init__(self) -> None:
        self.dual: np.ndarray | None = None
        self.plain_infeasible = False

    def start(self, rows: int) -> np.ndarray | None:
        return self.dual if self.dual is not None and len(self.dual) == rows else None


def _elastic_step(
    evaluation: Evaluation, bounds: tuple[np.ndarray, np.ndarray], solver: str
) -> np.ndarray | None:
    """The elastic QP of :func:`_qp_step` with its slack variables, through qpsolvers."""
    H, g = evaluation.cost_hess, evaluation.cost_grad
    A, b = evaluation.eq_jac, -evaluation.eq
    G, h = evaluation.ineq_jac, -evaluation.ineq
    lower, upper = bounds
    n, m_eq, m_in = len(g), len(b), len(h)
    # One slack per inequality row, but one for both rows of a mirrored pair.
    upper_rows, lower_rows = evaluation.mirrored.T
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
    H_e[n:, n:] = _ELASTIC_WEIGHT * np.eye(m_eq + m_s)
    g_e = np.concatenate([g, np.zeros(m_eq + m_s)])
    A_e = np.hstack([A, -np.eye(m_eq), np.zeros((m_eq, m_s))])
    G_e = np.hstack([G, np.zeros((m_in, m_eq)), -S])
    # Large finite bounds on the slacks: some backends reject infinite ones.
    lower_e = np.concatenate([lower, np.full(m_eq + pairs, -_SLACK_BOUND), np.zeros(singles)])
    upper_e = np.concatenate([upper, np.full(m_eq + m_s, _SLACK_BOUND)])
    for backend in dict.fromkeys((solver, "proxqp")):  # ProxQP as the robust fallback
        step = qpsolvers.solve_qp(H_e, g_e, G_e, h, A_e, b, lower_e, upper_e, solver=backend)
        if step is not None:
            return np.asarray(step)[:n]
    return None


class _DaqpRows:
    r"""The QP step as DAQP's rows: the bounds on :math:`d` (trust region, joint limits),
    then the inequality rows, then the equalities (``sense`` 5: active, immutable).

    :meth:`solve` with ``soft`` solves the elastic step of :func:`_qp_step`: DAQP
    solves, for the rows marked soft (``sense`` bit 8), with one reciprocal weight
    :math:`\rho` per row and side,

    .. math::

        \min_{d, s_l, s_u \geq 0} \tfrac12 d^\top H d + g^\top d
            + \sum_i \frac{s_{l,i}^2 + s_{u,i}^2}{2 \rho}
        \quad \text{s.t.} \quad b_l - s_l \leq C d \leq b_u + s_u,

    and with :math:`\rho = 1 / w` that is the elastic QP: an inequality row's upper
    slack is its non-negative slack, an equality's (:math:`b_l = b_u`) two one-sided
    slacks are never both positive and together make its free slack. The bounds stay
    hard. The slacks live in DAQP's dual: the QP keeps the plain step's size instead of
    gaining a variable per row.
    """

    def __init__(self, evaluation: Evaluation, bounds: tuple[np.ndarray, np.ndarray]) -> None:
        self.evaluation = evaluation
        n, m_in = len(evaluation.cost_grad), len(evaluation.ineq)
        self.n, self.m_in = n, m_in
        self.rows = np.vstack([evaluation.ineq_jac, evaluation.eq_jac])
        lower, upper = bounds
        self.upper = np.concatenate([upper, -evaluation.ineq, -evaluation.eq])
        self.lower = np.concatenate([lower, np.full(m_in, -_NO_BOUND), -evaluation.eq])

    def solve(self, soft: bool, warm: _WarmStart) -> tuple[np.ndarray, np.ndarray] | None:
        """The step and the multipliers of the rows (inequalities, then equalities), or
        None: the plain QP infeasible, or DAQP failing on the soft one (the caller
        then solves the explicit elastic form).

        Both start from ``warm``'s multipliers, and their own become ``warm``'s."""
        n, m_in = self.n, self.m_in
        sense = np.zeros(len(self.upper), dtype=np.intc)
        sense[n + m_in :] = _DAQP_EQUALITY
        # DAQP may write into its matrices: hand it copies.
        H, g = self.evaluation.cost_hess.copy(), self.evaluation.cost_grad.copy()
        start = warm.start(len(self.upper))
        if not soft:
            step, _, exitflag, info = daqp.solve(
                H, g, self.rows, self.upper, self.lower, sense, dual_start=start
            )
        else:
            sense[n:] |= _DAQP_SOFT
            rho = np.zeros(len(self.upper))
            rho[n:] = 1.0 / _ELASTIC_WEIGHT
            model = daqp.Model()
            if model.setup(H, g, self.rows, self.upper, self.lower, sense, dual_start=start)[0] < 0:
                return None
            model.soft_weights(rho_l=rho, rho_u=rho)
            step, _, exitflag, info = model.solve()
        if exitflag <= 0:
            return None
        warm.dual = np.asarray(info["lam"])
        return np.asarray(step), warm.dual[n:]


def _restoration(
    problem: IKStaticsProblem,
    evaluation: Evaluation,
    q: np.ndarray,
    phi: np.ndarray,
    bounds: tuple[np.ndarray, np.ndarray],
    solver: str,
    warm: _WarmStart,
) -> tuple[np.ndarray, np.ndarray, Evaluation] | None:
    """The least-norm step onto the linearised constraints (the objective dropped),
    kept when it lowers the constraint violation: the way out when the objective's
    pull stalls the merit a hair from feasibility."""
    restoring = evaluation._replace(cost_grad=np.zeros_like(evaluation.cost_grad))
    step, _ = _qp_step(restoring, bounds, solver, warm)
    if step is None:
        return None
    nv = problem.nv
    q_new = problem.integrate(q, step[:nv])
    phi_new = phi + step[nv:]
    trial = problem.evaluate(q_new, phi_new)
    if trial.merit_violation < evaluation.merit_violation:
        return q_new, phi_new, trial
    return None


def _converged(
    problem: IKStaticsProblem, evaluation: Evaluation, step: np.ndarray, cost_tol: float
) -> bool:
    r"""A feasible iterate whose QP step predicts an objective decrease
    :math:`-(\nabla c^\top d + \tfrac12 d^\top H d)` below ``cost_tol``: a KKT point of
    the problem within the tolerances, further iterations only polish digits."""
    if problem.feasible(evaluation.violations):
        return False
    predicted = evaluation.cost_grad @ step + 0.5 * step @ evaluation.cost_hess @ step
    return bool(-predicted < cost_tol)


def _step_bounds(
    problem: IKStaticsProblem, q: np.ndarray, radius: float
) -> tuple[np.ndarray, np.ndarray]:
    """Box on [dq, dφ]: the trust region, the joint limits (less the joint margin), and
    a bound on φ."""
    nf = problem.nf
    joint_lower = np.maximum(problem.joint_lower - q[7:], -radius)
    joint_upper = np.minimum(problem.joint_upper - q[7:], radius)
    force = np.full(nf, _FORCE_BOUND)
    lower = np.concatenate([np.full(6, -radius), joint_lower, -force])
    upper = np.concatenate([np.full(6, radius), joint_upper, force])
    return lower, upper


def _stalled(history: list[float], config: IKStaticsConfig) -> bool:
    """The violation has not fallen below ``stall_ratio`` times its earlier best over
    the last ``stall_iterations`` iterations (and is not nil)."""
    window = config.stall_iterations
    if len(history) <= window or history[-1] <= 0.0:
        return False
    return min(history[-window:]) > config.stall_ratio * min(history[:-window])


def _refused(
    robot: Robot, contacts: list[Contact], q: np.ndarray, started: float, reason: str
) -> StaticsResult:
    """A request refused before any iteration, with its reason."""
    return StaticsResult(
        success=False,
        q=q,
        forces={
            c.robot_surface: np.zeros((len(robot.surfaces[c.robot_surface].vertices), 3))
            for c in contacts
        },
        cost=float("nan"),
        iterations=0,
        solve_time=time.perf_counter() - started,
        reason=reason,
    )


def solve_ik_statics(
    robot: Robot,
    scene: Scene,
    contacts: Iterable[Contact],
    q_init: np.ndarray,
    target: Pose | None = None,
    q_guide: np.ndarray | None = None,
    config: IKStaticsConfig | None = None,
) -> StaticsResult:
    """Find a configuration and vertex forces that make ``contacts`` in static equilibrium.

    Args:
        robot: the robot.
        scene: the scene (surfaces, allowed pairs).
        contacts: the contacts; ``fixed`` bear force at their pose, ``zero_force`` are
            placed without force, ``free`` are placed by the solver on their surface,
            also without force (c̄ of Algorithm 1: the robot balances on the others).
        q_init: warm start (clipped into the joint limits).
        target: desired (x, y, yaw) of the (first) free contact on its surface: the
            β term of obj₁ (eq. 24).
        q_guide: guide configuration of the α term (default: ``q_init``; with
            ``config.free_limbs_at_rest``, its free arms and waist at the standing
            posture: :func:`~mc_gym.planning.rest_guide.rest_guide`).
        config: weights, tolerances and solver settings.

    Returns:
        The result; ``success`` is False with a ``reason`` when a constraint cannot
        be met, never an exception for a well-formed request.
    """
    started = time.perf_counter()
    config = config or IKStaticsConfig()
    checked = _check_contacts(robot, scene, contacts)
    q = robot.check_configuration(q_init, "q_init").copy()
    model = robot.model
    q[7:] = np.clip(q[7:], *joint_box(model, config.joint_margin))
    if q_guide is not None:
        guide = robot.check_configuration(q_guide, "q_guide")
    else:
        guide = rest_guide(robot, checked, q) if config.free_limbs_at_rest else q.copy()
    unreachable = (
        unreachable_pair(robot, scene, checked, config.geometry_tol, config.area_tol)
        if config.reach_check
        else None
    )
    if unreachable is not None:
        first, second, distance, reach = unreachable
        return _refused(
            robot,
            checked,
            q,
            started,
            f"unreachable: {first.robot_surface} on {first.env_surface} and "
            f"{second.robot_surface} on {second.env_surface} are {distance:.3f} m apart, "
            f"the chain between them spans at most {reach:.3f} m",
        )
    bearing = [c for c in checked if bears_force(c, config.statics)]
    if (
        bearing
        and len(bearing) < 3
        and all(robot.surfaces[c.robot_surface].rolling for c in bearing)
    ):
        # Point contacts (rolling pads) alone: one or two points hold the COM only
        # balanced on a point or a segment, which no controller keeps (a crawl's plan
        # on one knee and one forearm tipped over their diagonal).
        names = " and ".join(c.robot_surface for c in bearing)
        return _refused(
            robot, checked, q, started, f"point support: {names} alone, a body needs three"
        )
    problem = IKStaticsProblem(robot, scene, checked, guide, target, config)
    # A single support's limb has a narrower box (its balance margin): start inside it.
    q[7:] = np.clip(q[7:], problem.joint_lower, problem.joint_upper)
    problem.hold_close_pairs(q)
    phi = problem.initial_forces()
    nv = model.nv
    radius = config.trust_radius
    evaluation = problem.evaluate(q, phi)
    reason = f"no convergence in {config.max_iterations} iterations"
    iterations = 0
    violation_history: list[float] = []
    warm = _WarmStart()
    while iterations < config.max_iterations:
        iterations += 1
        violation_history.append(evaluation.merit_violation)
        if _stalled(violation_history, config):
            # The objective's pull holds the iterate a hair from feasibility (a leg
            # stretched towards a far target): least-norm steps onto the constraints.
            for _ in range(_RESTORATION_STEPS):
                if not problem.feasible(evaluation.violations):
                    break
                bounds = _step_bounds(problem, q, config.trust_radius)
                restored = _restoration(problem, evaluation, q, phi, bounds, config.solver, warm)
                if restored is None:
                    break
                q, phi, evaluation = restored
            reason = "stalled: " + (problem.feasible(evaluation.violations) or "no progress")
            break
        bounds = _step_bounds(problem, q, radius)
        step, multipliers = _qp_step(evaluation, bounds, config.solver, warm)
        if step is None:
            reason = "the QP subproblem failed: " + (
                problem.feasible(evaluation.violations) or "unknown"
            )
            break
        if _converged(problem, evaluation, step, config.cost_tol):
            break
        if multipliers is not None:
            problem.raise_penalty(evaluation, multipliers)
        merit = problem.merit(evaluation)
        for scale in _BACKTRACKING:
            q_new = problem.integrate(q, scale * step[:nv])
            phi_new = phi + scale * step[nv:]
            # The merit needs no Jacobian (nor the collision rows, left to the QP): the
            # accepted point alone is evaluated with them, ready for the next QP.
            trial = problem.evaluate(q_new, phi_new, with_jacobians=False)
            if problem.merit(trial) < merit:
                break
        else:
            restored = _restoration(problem, evaluation, q, phi, bounds, config.solver, warm)
            if restored is not None:  # the cost blocked the merit: a pure feasibility step
                q, phi, evaluation = restored
                continue
            if radius > _MIN_RADIUS:  # the model is poor at this scale: shrink the region
                radius *= 0.25
                continue
            reason = "no step decreases the merit: " + (
                problem.feasible(evaluation.violations) or "stalled"
            )
            break
        q, phi = q_new, phi_new
        evaluation = problem.evaluate(q, phi)
        radius = min(config.trust_radius, 2.0 * radius) if scale == 1.0 else 0.5 * radius
        small = scale * np.linalg.norm(step[:nv]) < config.step_tol
        if small and not problem.feasible(evaluation.violations):
            break
    final = problem.feasible(evaluation.violations)
    success = not final
    return StaticsResult(
        success=success,
        q=q,
        forces=problem.world_forces(q, phi),
        cost=evaluation.cost,
        iterations=iterations,
        solve_time=time.perf_counter() - started,
        reason="" if success else (reason if reason else final),
        violations=evaluation.violations,
    )
