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
step. Success is judged on the true nonlinear constraints, collision avoidance
(constraint 5, :mod:`mc_gym.planning.collision_constraints`) included.
"""

from __future__ import annotations

import time
from collections.abc import Iterable
from typing import NamedTuple

import numpy as np
import pinocchio as pin
import qpsolvers

from mc_gym.contact import friction_cone_face
from mc_gym.exceptions import InvalidStanceError
from mc_gym.planning.collision_constraints import CollisionConstraints
from mc_gym.planning.contact_terms import ContactTerm
from mc_gym.planning.ik_statics_config import IKStaticsConfig
from mc_gym.planning.statics_result import StaticsResult
from mc_gym.robots import Robot
from mc_gym.scenes import Scene
from mc_gym.stance import Contact, ContactKind, Pose

__all__ = ["solve_ik_statics"]

GRAVITY = 9.81  # [m/s²]
_MERIT_WEIGHT = 100.0
_ELASTIC_WEIGHT = 1e6
_SLACK_BOUND = 1e9
_FORCE_BOUND = 1e3  # |φ| bound in units of m g: keeps every QP bounded
_MIN_RADIUS = 1e-4  # [rad or m] smallest trust region before giving up
_BACKTRACKING = (1.0, 0.5, 0.25, 0.125)  # then a smaller trust region, new QP


class _Evaluation(NamedTuple):
    """Constraint values and Jacobians at (q, φ)."""

    eq: np.ndarray
    eq_jac: np.ndarray  # w.r.t. [dq, dφ]
    ineq: np.ndarray  # <= 0
    ineq_jac: np.ndarray
    cost: float
    cost_grad: np.ndarray
    cost_hess: np.ndarray
    violations: dict[str, float]


class _Rows:
    """Accumulates constraint rows (and their Jacobians) as the problem is evaluated."""

    def __init__(self, size: int, with_jacobians: bool) -> None:
        self.size, self.with_jacobians = size, with_jacobians
        self.eq: list[np.ndarray] = []
        self.eq_jac: list[np.ndarray] = []
        self.ineq: list[np.ndarray] = []
        self.ineq_jac: list[np.ndarray] = []

    def equality(self, values: np.ndarray, jacobian: np.ndarray | None) -> None:
        self.eq.append(values)
        if self.with_jacobians and jacobian is not None:
            self.eq_jac.append(jacobian)

    def inequality(self, values: np.ndarray, jacobian: np.ndarray | None) -> None:
        self.ineq.append(values)
        if self.with_jacobians and jacobian is not None:
            self.ineq_jac.append(jacobian)

    def stacked(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        empty = np.zeros((0, self.size))
        return (
            np.concatenate(self.eq) if self.eq else np.zeros(0),
            np.vstack(self.eq_jac) if self.eq_jac else empty,
            np.concatenate(self.ineq) if self.ineq else np.zeros(0),
            np.vstack(self.ineq_jac) if self.ineq_jac else empty,
        )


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


class _Problem:
    """The nonlinear program for one call."""

    def __init__(
        self,
        robot: Robot,
        scene: Scene,
        contacts: list[Contact],
        q_guide: np.ndarray,
        target: Pose | None,
        config: IKStaticsConfig,
    ) -> None:
        self.robot, self.model, self.config = robot, robot.model, config
        self.data = robot.model.createData()
        self.weight = robot.mass * GRAVITY
        self.terms = [
            ContactTerm.build(robot, scene.surfaces[c.env_surface], c, config.statics)
            for c in contacts
        ]
        start = 0
        for term in self.terms:
            term.force_start = start
            start += term.force_size
        self.nf = start
        self.nv = robot.model.nv
        self.q_guide = q_guide
        free = [t for t in self.terms if t.contact.kind is ContactKind.FREE]
        self.target_term = free[0] if target is not None and free else None
        self.target = None if target is None else np.asarray(target, dtype=float)
        self.tau_max = robot.model.effortLimit[6:]
        self.collisions = (
            CollisionConstraints(robot, scene, contacts, config.collision_margin)
            if config.collisions
            else None
        )
        self.W = np.full(self.nv, config.alpha)
        self.W[:6] *= config.base_weight
        face = friction_cone_face(
            [0, 0, 1], 1.0, config.friction_edges, config.inner_friction, tangent=[1, 0, 0]
        )
        self.faces = {}  # friction faces in the contact frame, per unilateral contact
        for term in self.terms:
            if term.bears_force and not term.bilateral:
                mu = term.surface.mu
                self.faces[id(term)] = np.column_stack([face[:, :2], face[:, 2] * mu])

    def fext(
        self, phi: np.ndarray
    ) -> tuple[list[pin.Force], list[tuple[ContactTerm, np.ndarray, np.ndarray]]]:
        """Vertex forces summed into one spatial force per joint, in the joint frames."""
        forces = [pin.Force.Zero() for _ in range(self.model.njoints)]
        geometry = []
        for term in self.terms:
            if not term.bears_force:
                continue
            points, R_jc = term.vertex_points()
            local = phi[term.force_start : term.force_start + term.force_size].reshape(-1, 3)
            f = self.weight * local @ R_jc.T
            forces[term.joint_id] += pin.Force(f.sum(axis=0), np.cross(points, f).sum(axis=0))
            geometry.append((term, points, R_jc))
        return forces, geometry

    def evaluate(self, q: np.ndarray, phi: np.ndarray, with_jacobians: bool = True) -> _Evaluation:
        """Constraints (and, with ``with_jacobians``, their Jacobians) and the objective."""
        model, data = self.model, self.data
        pin.forwardKinematics(model, data, q)
        if with_jacobians:
            pin.computeJointJacobians(model, data, q)
        rows = _Rows(self.nv + self.nf, with_jacobians)
        violations = self._geometry(rows)
        if self.collisions is not None:
            g, G = self.collisions.evaluate(data, with_jacobians)
            rows.inequality(g, np.hstack([G, np.zeros((len(G), self.nf))]))
            violations["collisions"] = float(g.max(initial=0.0))
        if self.config.statics:
            violations |= self._statics(rows, q, phi)
        violations["friction"] = self._friction(rows, phi)
        lower, upper = model.lowerPositionLimit[7:], model.upperPositionLimit[7:]
        violations["joint limits"] = float(
            np.maximum(np.maximum(lower - q[7:], q[7:] - upper), 0.0).max()
        )
        cost, grad, hess = self._objective(q, phi)
        return _Evaluation(*rows.stacked(), cost, grad, hess, violations)

    def _geometry(self, rows: _Rows) -> dict[str, float]:
        """Contact placement equalities and free-contact inequalities."""
        geometry, area = 0.0, 0.0
        for term in self.terms:
            r, J = term.equality(self.model, self.data)
            rows.equality(r, np.hstack([J, np.zeros((len(r), self.nf))]))
            geometry = max(geometry, float(np.abs(r).max()))
            g, G = term.containment(self.model, self.data)
            if len(g):
                rows.inequality(g, np.hstack([G, np.zeros((len(g), self.nf))]))
                area = max(area, float(g.max(initial=0.0)))
        return {"contact geometry": geometry, "contact area": area}

    def _statics(self, rows: _Rows, q: np.ndarray, phi: np.ndarray) -> dict[str, float]:
        """Newton-Euler balance (free-flyer rows) and torque limits (joint rows)."""
        model, data, nv = self.model, self.data, self.nv
        fext, geometry = self.fext(phi)
        tau = pin.computeStaticTorque(model, data, q, fext)
        jacobian = None
        if rows.with_jacobians:
            D_f = np.zeros((nv, self.nf))
            for term, points, R_jc in geometry:
                J = pin.getJointJacobian(model, data, term.joint_id, pin.ReferenceFrame.LOCAL)
                for k, point in enumerate(points):
                    col = term.force_start + 3 * k
                    D_f[:, col : col + 3] = -self.weight * (J[:3] - _skew(point) @ J[3:]).T @ R_jc
            jacobian = np.hstack([pin.computeStaticTorqueDerivatives(model, data, q, fext), D_f])
        rows.equality(
            tau[:6] / self.weight, None if jacobian is None else jacobian[:6] / self.weight
        )
        rows.inequality(tau[6:] - self.tau_max, None if jacobian is None else jacobian[6:])
        rows.inequality(-tau[6:] - self.tau_max, None if jacobian is None else -jacobian[6:])
        return {
            "static equilibrium": float(np.abs(tau[:6]).max() / self.weight),
            "torque limits": float(np.maximum(np.abs(tau[6:]) - self.tau_max, 0.0).max()),
        }

    def _friction(self, rows: _Rows, phi: np.ndarray) -> float:
        """Friction pyramids, linear in φ."""
        violation = 0.0
        for term in self.terms:
            face = self.faces.get(id(term))
            if face is None:
                continue
            block = phi[term.force_start : term.force_start + term.force_size].reshape(-1, 3)
            values = (block @ face.T).ravel()
            violation = max(violation, float(values.max(initial=0.0)))
            jacobian = None
            if rows.with_jacobians:
                jacobian = np.zeros((len(values), self.nv + self.nf))
                for k in range(len(block)):
                    col = self.nv + term.force_start + 3 * k
                    jacobian[k * len(face) : (k + 1) * len(face), col : col + 3] = face
            rows.inequality(values, jacobian)
        return violation

    def _objective(self, q: np.ndarray, phi: np.ndarray) -> tuple[float, np.ndarray, np.ndarray]:
        """obj₁ / obj₂ (eq. 24-25) with its Gauss-Newton gradient and Hessian."""
        cfg, nf = self.config, self.nf
        r_guide = pin.difference(self.model, self.q_guide, q)
        cost = float(r_guide @ (self.W * r_guide)) + cfg.gamma * float(phi @ phi)
        grad = np.concatenate([2 * self.W * r_guide, 2 * cfg.gamma * phi])
        hess = np.diag(np.concatenate([2 * self.W + cfg.damping, np.full(nf, 2 * cfg.gamma)]))
        if self.target_term is not None and self.target is not None:
            pose, J_pose = self.target_term.pose_on_surface(self.model, self.data)
            error = pose - self.target
            error[2] = (error[2] + np.pi) % (2 * np.pi) - np.pi
            cost += cfg.beta * float(error @ error)
            J_full = np.hstack([J_pose, np.zeros((3, nf))])
            grad += 2 * cfg.beta * J_full.T @ error
            hess += 2 * cfg.beta * J_full.T @ J_full
        return cost, grad, hess

    def feasible(self, violations: dict[str, float]) -> str:
        """The constraint families beyond their tolerances, or ''."""
        cfg = self.config
        tolerances = {
            "contact geometry": cfg.geometry_tol,
            "contact area": cfg.geometry_tol,
            "static equilibrium": cfg.balance_tol,
            "torque limits": cfg.torque_tol,
            "friction": cfg.friction_tol,
            "joint limits": cfg.joint_limit_tol,
            "collisions": cfg.geometry_tol,
        }
        return "; ".join(
            f"{name} violated by {violations[name]:.3g}"
            for name, tol in tolerances.items()
            if violations.get(name, 0.0) > tol
        )

    def merit(self, evaluation: _Evaluation) -> float:
        violation = np.abs(evaluation.eq).sum() + np.maximum(evaluation.ineq, 0.0).sum()
        return evaluation.cost + _MERIT_WEIGHT * float(violation)

    def initial_forces(self) -> np.ndarray:
        """The weight shared evenly among the force-bearing vertices, along each normal."""
        phi = np.zeros(self.nf)
        count = self.nf // 3
        if count:
            phi[2::3] = 1.0 / count
        return phi

    def world_forces(self, q: np.ndarray, phi: np.ndarray) -> dict[str, np.ndarray]:
        pin.forwardKinematics(self.model, self.data, q)
        result = {}
        for term in self.terms:
            block = phi[term.force_start : term.force_start + term.force_size]
            if term.bears_force:
                result[term.contact.robot_surface] = term.world_forces(
                    self.data, self.weight * block
                )
            else:
                result[term.contact.robot_surface] = np.zeros((len(term.vertices), 3))
        return result


def _qp_step(
    evaluation: _Evaluation, bounds: tuple[np.ndarray, np.ndarray], solver: str
) -> np.ndarray | None:
    """The SQP step; when the linearised constraints are inconsistent, an elastic step.

    The elastic QP relaxes every linearised constraint by a slack (free for
    equalities, non-negative for inequalities) with the quadratic penalty
    :data:`_ELASTIC_WEIGHT`: it always has a solution, and its slacks shrink with
    the residuals as the iterations converge.
    """
    H, g = evaluation.cost_hess, evaluation.cost_grad
    A, b = evaluation.eq_jac, -evaluation.eq
    G, h = evaluation.ineq_jac, -evaluation.ineq
    lower, upper = bounds
    step = qpsolvers.solve_qp(H, g, G, h, A, b, lower, upper, solver=solver)
    if step is not None:
        return np.asarray(step)
    n, m_eq, m_in = len(g), len(b), len(h)
    size = n + m_eq + m_in
    H_e = np.zeros((size, size))
    H_e[:n, :n] = H
    H_e[n:, n:] = _ELASTIC_WEIGHT * np.eye(m_eq + m_in)
    g_e = np.concatenate([g, np.zeros(m_eq + m_in)])
    A_e = np.hstack([A, -np.eye(m_eq), np.zeros((m_eq, m_in))])
    G_e = np.hstack([G, np.zeros((m_in, m_eq)), -np.eye(m_in)])
    # Large finite bounds on the slacks: some backends reject infinite ones.
    lower_e = np.concatenate([lower, np.full(m_eq, -_SLACK_BOUND), np.zeros(m_in)])
    upper_e = np.concatenate([upper, np.full(m_eq + m_in, _SLACK_BOUND)])
    for backend in dict.fromkeys((solver, "proxqp")):  # ProxQP as the robust fallback
        step = qpsolvers.solve_qp(H_e, g_e, G_e, h, A_e, b, lower_e, upper_e, solver=backend)
        if step is not None:
            return np.asarray(step)[:n]
    return None


def _step_bounds(
    model: pin.Model, q: np.ndarray, radius: float, nf: int
) -> tuple[np.ndarray, np.ndarray]:
    """Box on [dq, dφ]: the trust region, the joint limits, and a bound on φ."""
    joint_lower = np.maximum(model.lowerPositionLimit[7:] - q[7:], -radius)
    joint_upper = np.minimum(model.upperPositionLimit[7:] - q[7:], radius)
    force = np.full(nf, _FORCE_BOUND)
    lower = np.concatenate([np.full(6, -radius), joint_lower, -force])
    upper = np.concatenate([np.full(6, radius), joint_upper, force])
    return lower, upper


def _skew(v: np.ndarray) -> np.ndarray:
    return np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])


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
            placed without force, ``free`` are placed by the solver on their surface.
        q_init: warm start (clipped into the joint limits).
        target: desired (x, y, yaw) of the (first) free contact on its surface: the
            β term of obj₁ (eq. 24).
        q_guide: guide configuration of the α term (default: ``q_init``).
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
    q[7:] = np.clip(q[7:], model.lowerPositionLimit[7:], model.upperPositionLimit[7:])
    guide = q.copy() if q_guide is None else robot.check_configuration(q_guide, "q_guide")
    problem = _Problem(robot, scene, checked, guide, target, config)
    phi = problem.initial_forces()
    nv = model.nv
    radius = config.trust_radius
    evaluation = problem.evaluate(q, phi)
    reason = f"no convergence in {config.max_iterations} iterations"
    iterations = 0
    while iterations < config.max_iterations:
        iterations += 1
        step = _qp_step(evaluation, _step_bounds(model, q, radius, problem.nf), config.solver)
        if step is None:
            reason = "the QP subproblem failed: " + (
                problem.feasible(evaluation.violations) or "unknown"
            )
            break
        merit = problem.merit(evaluation)
        for scale in _BACKTRACKING:
            q_new = pin.integrate(model, q, scale * step[:nv])
            # QP solvers meet bounds to their tolerance only: project on the joint box.
            q_new[7:] = np.clip(
                q_new[7:], model.lowerPositionLimit[7:], model.upperPositionLimit[7:]
            )
            phi_new = phi + scale * step[nv:]
            if problem.merit(problem.evaluate(q_new, phi_new, with_jacobians=False)) < merit:
                break
        else:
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
