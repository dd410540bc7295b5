r"""The nonlinear program of the IK-and-statics solver: constraints, Jacobians, objective.

See :mod:`mc_gym.planning.ik_statics` for the equations; this module evaluates them
at a point (q, φ), with φ the vertex forces in units of the weight m g.
"""

from __future__ import annotations

from functools import lru_cache
from typing import NamedTuple

import numpy as np
import pinocchio as pin

from mc_gym.contact import friction_cone_face
from mc_gym.planning.collision_constraints import CollisionConstraints
from mc_gym.planning.contact_terms import ContactTerm
from mc_gym.planning.ik_statics_config import IKStaticsConfig
from mc_gym.robots import Robot
from mc_gym.scenes import Scene
from mc_gym.stance import Contact, ContactKind, Pose

__all__ = ["ConstraintRows", "Evaluation", "IKStaticsProblem", "joint_box"]

GRAVITY = 9.81  # [m/s²]
MERIT_WEIGHT = 100.0  # the ℓ1 merit's initial penalty
PENALTY_MARGIN = 1.1  # the penalty is kept this factor above the largest multiplier


class Evaluation(NamedTuple):
    """Constraint values and Jacobians at (q, φ)."""

    eq: np.ndarray
    eq_jac: np.ndarray  # w.r.t. [dq, dφ]
    ineq: np.ndarray  # <= 0
    ineq_jac: np.ndarray
    cost: float
    cost_grad: np.ndarray  # empty without Jacobians
    cost_hess: np.ndarray  # empty without Jacobians
    violations: dict[str, float]
    merit_violation: float  # ℓ1 violation of every constraint but the collision rows
    # (k, 2) inequality rows (upper, lower) of two-sided limits |y| <= b, b >= 0: the
    # lower row is the upper's negation, and at most one of the two can be violated.
    mirrored: np.ndarray = np.zeros((0, 2), dtype=int)
    # (m_in,) the inequality rows in the merit (all but the collision rows).
    in_merit: np.ndarray = np.zeros(0, dtype=bool)


class ConstraintRows:
    """Accumulates constraint rows (and their Jacobians) as the problem is evaluated."""

    def __init__(self, size: int, with_jacobians: bool) -> None:
        self.size, self.with_jacobians = size, with_jacobians
        self.eq: list[np.ndarray] = []
        self.eq_jac: list[np.ndarray] = []
        self.ineq: list[np.ndarray] = []
        self.ineq_jac: list[np.ndarray] = []
        self.violation = 0.0
        self.rows_in = 0  # inequality rows so far
        self.mirrored: list[tuple[int, int]] = []
        self.outside_merit: list[np.ndarray] = []  # inequality rows left out of the merit

    def equality(self, values: np.ndarray, jacobian: np.ndarray | None) -> None:
        self.eq.append(values)
        self.violation += float(np.abs(values).sum())
        if self.with_jacobians and jacobian is not None:
            self.eq_jac.append(jacobian)

    def inequality(
        self, values: np.ndarray, jacobian: np.ndarray | None, in_merit: bool = True
    ) -> None:
        self.ineq.append(values)
        if in_merit:
            self.violation += float(np.maximum(values, 0.0).sum())
        else:
            self.outside_merit.append(np.arange(self.rows_in, self.rows_in + len(values)))
        self.rows_in += len(values)
        if self.with_jacobians and jacobian is not None:
            self.ineq_jac.append(jacobian)

    def two_sided(self, values: np.ndarray, bound: np.ndarray, jacobian: np.ndarray | None) -> None:
        """``|values + jacobian dx| <= bound`` (``bound`` >= 0) as an upper and a lower
        row per entry, recorded as mirrored pairs (:attr:`Evaluation.mirrored`)."""
        start = self.rows_in
        self.inequality(values - bound, jacobian)
        self.inequality(-values - bound, None if jacobian is None else -jacobian)
        upper = np.arange(start, start + len(values))
        self.mirrored.extend(zip(upper.tolist(), (upper + len(values)).tolist(), strict=True))

    def stacked(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        empty = np.zeros((0, self.size))
        return (
            np.concatenate(self.eq) if self.eq else np.zeros(0),
            np.vstack(self.eq_jac) if self.eq_jac else empty,
            np.concatenate(self.ineq) if self.ineq else np.zeros(0),
            np.vstack(self.ineq_jac) if self.ineq_jac else empty,
        )


class IKStaticsProblem:
    """The nonlinear program for one call of the solver."""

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
        self.penalty = MERIT_WEIGHT  # of the ℓ1 merit: see raise_penalty
        self.joint_lower, self.joint_upper = joint_box(robot.model, config.joint_margin)
        self.data = robot.scratch_data
        self.weight = robot.mass * GRAVITY
        self.terms = [
            ContactTerm.build(
                robot, scene.surfaces[c.env_surface], c, config.statics, config.support_scale
            )
            for c in contacts
        ]
        start = 0
        for term in self.terms:
            term.force_start = start
            start += term.force_size
        self.nf = start
        # The force-bearing terms with their weight-scaled wrench maps (φ to joint wrench).
        self._bearing = [(t, self.weight * t.wrench_map) for t in self.terms if t.bears_force]
        self._loaded_joints = sorted({t.joint_id for t, _ in self._bearing})
        if len(self._bearing) == 1:  # a single support
            surface = self._bearing[0][0].contact.robot_surface
            self._balance_room(robot, surface, config.balance_margin)
        self._zero_forces = [pin.Force.Zero() for _ in range(robot.model.njoints)]
        self.nv = robot.model.nv
        self.q_guide = q_guide
        free = [t for t in self.terms if t.contact.kind is ContactKind.FREE]
        self.target_term = free[0] if target is not None and free else None
        self.target = None if target is None else np.asarray(target, dtype=float)
        # A reserve of each limit for the controller that will execute the stance.
        self.tau_max = (1.0 - config.torque_margin) * robot.model.effortLimit[6:]
        self.collisions = (
            CollisionConstraints(
                robot,
                scene,
                contacts,
                config.collision_margin,
                contact_sink=config.contact_sink,
                self_margin=config.self_collision_margin,
            )
            if config.collisions
            else None
        )
        self.W = np.full(self.nv, config.alpha)
        self.W[:6] *= config.base_weight
        diagonal = np.concatenate([2 * self.W + config.damping, np.full(self.nf, 2 * config.gamma)])
        self.base_hessian = np.diag(diagonal)  # of α‖q ⊖ q_guide‖²_W + γ‖φ‖², constant
        face = _unit_friction_face(config.friction_edges, config.inner_friction)
        self.faces = {}  # friction faces in the contact frame, per unilateral contact
        for term in self.terms:
            if term.bears_force and not term.bilateral:
                mu = term.surface.mu
                self.faces[id(term)] = np.column_stack([face[:, :2], face[:, 2] * mu])
        # Friction rows are linear in φ: their Jacobian is constant.
        self.friction_jacobians = {}
        for term in self.terms:
            if id(term) in self.faces:
                face = self.faces[id(term)]
                count = len(term.vertices)
                jacobian = np.zeros((count * len(face), self.nv + self.nf))
                block = np.kron(np.eye(count), face)
                start = self.nv + term.force_start
                jacobian[:, start : start + 3 * count] = block
                self.friction_jacobians[id(term)] = jacobian

    def fext(self, phi: np.ndarray) -> list[pin.Force]:
        """Vertex forces summed into one spatial force per joint, in the joint frames."""
        wrenches = np.zeros((self.model.njoints, 6))
        for term, wrench_map in self._bearing:
            block = phi[term.force_start : term.force_start + term.force_size]
            wrenches[term.joint_id] += wrench_map @ block
        forces = self._zero_forces.copy()
        for joint in self._loaded_joints:
            forces[joint] = pin.Force(wrenches[joint])
        return forces

    def _balance_room(self, robot: Robot, surface: str, margin: float) -> None:
        """The joints between the base and a single support keep ``margin`` from their
        limits (the joint box, where it is wider)."""
        model = robot.model
        limb = [j for j in model.supports[robot.surface_joints[surface]] if j > 1]  # 1: base
        index = np.array([model.joints[j].idx_q - 7 for j in limb], dtype=int)
        lower, upper = joint_box(model, margin)
        self.joint_lower[index] = np.maximum(self.joint_lower[index], lower[index])
        self.joint_upper[index] = np.minimum(self.joint_upper[index], upper[index])

    def hold_close_pairs(self, q_init: np.ndarray) -> None:
        """Bodies closer than the collision margin at the warm start keep their distance
        instead (:meth:`CollisionConstraints.hold`)."""
        if self.collisions is not None:
            pin.forwardKinematics(self.model, self.data, q_init)
            self.collisions.hold(self.data)

    def integrate(self, q: np.ndarray, dq: np.ndarray) -> np.ndarray:
        """q ⊕ dq on the configuration manifold, projected on the joint box (QP solvers
        meet the step's bounds to their tolerance only)."""
        moved = pin.integrate(self.model, q, dq)
        moved[7:] = np.clip(moved[7:], self.joint_lower, self.joint_upper)
        return moved

    def evaluate(self, q: np.ndarray, phi: np.ndarray, with_jacobians: bool = True) -> Evaluation:
        """Constraints (and, with ``with_jacobians``, their Jacobians) and the objective."""
        model, data = self.model, self.data
        pin.forwardKinematics(model, data, q)
        if with_jacobians:
            pin.computeJointJacobians(model, data, q)
        rows = ConstraintRows(self.nv + self.nf, with_jacobians)
        violations = self._geometry(rows)
        if self.collisions is not None and with_jacobians:
            # Only at linearisation points: the QP keeps the step out of collision, the
            # success test checks the result, and line-search points skip the narrow phase.
            g, G = self.collisions.evaluate(data, with_jacobians)
            rows.inequality(g, self._padded(G), in_merit=False)
            violations["collisions"] = float(g.max(initial=0.0))
        if self.config.statics:
            violations |= self._statics(rows, q, phi)
        violations["friction"] = self._friction(rows, phi)
        lower, upper = self.joint_lower, self.joint_upper
        violations["joint limits"] = float(
            np.maximum(np.maximum(lower - q[7:], q[7:] - upper), 0.0).max()
        )
        cost, grad, hess = self._objective(q, phi, with_jacobians)
        mirrored = np.array(rows.mirrored, dtype=int).reshape(-1, 2)
        in_merit = np.ones(rows.rows_in, dtype=bool)
        for outside in rows.outside_merit:
            in_merit[outside] = False
        return Evaluation(
            *rows.stacked(), cost, grad, hess, violations, rows.violation, mirrored, in_merit
        )

    def _geometry(self, rows: ConstraintRows) -> dict[str, float]:
        """Contact placement equalities and free-contact inequalities."""
        geometry = 0.0
        area = max((term.placed_area_violation for term in self.terms), default=0.0)
        jacobians = rows.with_jacobians
        for term in self.terms:
            r, J = term.equality(self.model, self.data, jacobians)
            rows.equality(r, None if J is None else self._padded(J))
            geometry = max(geometry, float(np.abs(r).max()))
            if term.target is None:  # free contacts: inside the surface, facing it
                g, G = term.containment(self.model, self.data, jacobians)
                rows.inequality(g, None if G is None else self._padded(G))
                area = max(area, float(g.max(initial=0.0)))
        return {"contact geometry": geometry, "contact area": area}

    def _padded(self, jacobian: np.ndarray) -> np.ndarray:
        """A configuration Jacobian widened with zero columns for the forces."""
        return np.hstack([jacobian, np.zeros((len(jacobian), self.nf))]) if self.nf else jacobian

    def _statics(self, rows: ConstraintRows, q: np.ndarray, phi: np.ndarray) -> dict[str, float]:
        """Newton-Euler balance (free-flyer rows) and torque limits (joint rows)."""
        model, data, nv = self.model, self.data, self.nv
        fext = self.fext(phi)
        tau = pin.computeStaticTorque(model, data, q, fext)
        jacobian = None
        if rows.with_jacobians:
            D_f = np.zeros((nv, self.nf))
            for term, wrench_map in self._bearing:
                # d tau / d phi = -J^T (joint wrench of the forces), J in the joint frame
                J = pin.getJointJacobian(model, data, term.joint_id, pin.ReferenceFrame.LOCAL)
                D_f[:, term.force_start : term.force_start + term.force_size] = -J.T @ wrench_map
            jacobian = np.hstack([pin.computeStaticTorqueDerivatives(model, data, q, fext), D_f])
        rows.equality(
            tau[:6] / self.weight, None if jacobian is None else jacobian[:6] / self.weight
        )
        rows.two_sided(tau[6:], self.tau_max, None if jacobian is None else jacobian[6:])
        return {
            "static equilibrium": float(np.abs(tau[:6]).max() / self.weight),
            "torque limits": float(np.maximum(np.abs(tau[6:]) - self.tau_max, 0.0).max()),
        }

    def _friction(self, rows: ConstraintRows, phi: np.ndarray) -> float:
        """Friction pyramids, linear in φ."""
        violation = 0.0
        if not self.faces:
            return violation
        for term in self.terms:
            face = self.faces.get(id(term))
            if face is None:
                continue
            block = phi[term.force_start : term.force_start + term.force_size].reshape(-1, 3)
            values = (block @ face.T).ravel()
            violation = max(violation, float(values.max(initial=0.0)))
            rows.inequality(
                values, self.friction_jacobians[id(term)] if rows.with_jacobians else None
            )
        return violation

    def _objective(
        self, q: np.ndarray, phi: np.ndarray, with_jacobians: bool = True
    ) -> tuple[float, np.ndarray, np.ndarray]:
        """obj₁ / obj₂ (eq. 24-25) with its Gauss-Newton gradient and Hessian (empty
        without ``with_jacobians``: a line-search point needs the cost only)."""
        cfg, nf = self.config, self.nf
        r_guide = pin.difference(self.model, self.q_guide, q)
        cost = float(r_guide @ (self.W * r_guide)) + cfg.gamma * float(phi @ phi)
        if not with_jacobians:
            if self.target_term is not None and self.target is not None:
                pose, _ = self.target_term.pose_on_surface(self.model, self.data, False)
                error = pose - self.target
                error[2] = (error[2] + np.pi) % (2 * np.pi) - np.pi
                cost += cfg.beta * float(error @ error)
            return cost, np.zeros(0), np.zeros((0, 0))
        grad = np.concatenate([2 * self.W * r_guide, 2 * cfg.gamma * phi])
        hess = self.base_hessian.copy()  # QP backends may write into their matrices
        if self.target_term is not None and self.target is not None:
            pose, J_pose = self.target_term.pose_on_surface(self.model, self.data)
            assert J_pose is not None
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
            "contact area": cfg.area_tol,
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

    def merit(self, evaluation: Evaluation) -> float:
        """ℓ1 merit of the line search; collision rows are left to the QP constraints."""
        return evaluation.cost + self.penalty * evaluation.merit_violation

    def raise_penalty(self, evaluation: Evaluation, multipliers: np.ndarray) -> None:
        r"""Keep the merit's penalty :math:`\nu` above the QP's multipliers of the merit's
        rows, :math:`\nu \geq 1.1 \, \|\lambda\|_\infty` (never lowered).

        The :math:`\ell_1` merit :math:`c(x) + \nu \|\text{violation}(x)\|_1` is exact when
        :math:`\nu` exceeds the multipliers at a solution (Nocedal and Wright, Numerical
        Optimization, Thm. 17.3): with a smaller :math:`\nu` its minimisers leave the
        constraints where the objective pulls harder than :math:`\nu`, and the line
        search stalls a hair from feasibility. ``multipliers`` are those of the plain
        QP step: inequality rows, then equality rows."""
        rows = np.concatenate([evaluation.in_merit, np.ones(len(evaluation.eq), dtype=bool)])
        if len(multipliers) != len(rows) or not len(rows):
            return
        largest = float(np.abs(multipliers[rows]).max())
        self.penalty = max(self.penalty, PENALTY_MARGIN * largest)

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


def joint_box(model: pin.Model, margin: float) -> tuple[np.ndarray, np.ndarray]:
    """The actuated joints' limits moved ``margin`` [rad] inwards (a range narrower than
    twice the margin shrinks to its middle)."""
    lower, upper = model.lowerPositionLimit[7:], model.upperPositionLimit[7:]
    inset = np.minimum(margin, 0.5 * (upper - lower))
    return lower + inset, upper - inset


@lru_cache(maxsize=8)
def _unit_friction_face(edges: int, inner: bool) -> np.ndarray:
    """Faces of the μ = 1 pyramid about +z, t = +x; scale the z column by μ."""
    face = friction_cone_face([0, 0, 1], 1.0, edges, inner, tangent=[1, 0, 0])
    face.setflags(write=False)
    return face
