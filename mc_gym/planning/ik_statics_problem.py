r"""The nonlinear program of the IK-and-statics solver: constraints, Jacobians, objective.

See :mod:`mc_gym.planning.ik_statics` for the equations; this module sets up one
request and evaluates them at a point (q, φ), with φ the vertex forces in units of the
weight m g, through the compiled core (``src/ik_core/statics_problem.cpp``, bound as
``mc_gym._ik_core``): every row, its Jacobian and the objective come from there, in
place on the robot's pinocchio ``Data``; the finite-difference and verifier tests check
them.
"""

from __future__ import annotations

from functools import lru_cache
from typing import NamedTuple

import numpy as np
import pinocchio as pin

from mc_gym._ik_core import ContactRows, Sqp, StaticsProblem, pinocchio_version
from mc_gym.contact import friction_cone_face
from mc_gym.planning.collision_constraints import CollisionConstraints
from mc_gym.planning.contact_terms import ContactTerm, bears_force
from mc_gym.planning.foot_separation import FEET, use_foot_separation
from mc_gym.planning.ik_statics_config import IKStaticsConfig
from mc_gym.planning.qp_steps import qpsolvers_steps
from mc_gym.robots import CAPABILITIES, Robot
from mc_gym.scenes import Scene
from mc_gym.stance import Contact, ContactKind, Pose

__all__ = ["Evaluation", "IKStaticsProblem", "joint_box"]

if pinocchio_version != pin.__version__:  # the core shares pinocchio's Model and Data
    raise ImportError(
        f"mc_gym's compiled core was built against pinocchio {pinocchio_version}, but "
        f"pinocchio {pin.__version__} is installed: rebuild it (make venv, or pip install "
        "--no-build-isolation -e .)"
    )

GRAVITY = 9.81  # [m/s²]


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


def _pyramid_mu(term: ContactTerm) -> float:
    r"""The μ of a contact's pyramid in its contact frame: its surface's, or for a rolling
    pad, whose frame tilts up to :math:`\theta` = ``pad_tilt`` off the surface's,
    :math:`\tan(\arctan \mu - \theta)`: a force within that cone about the pad's normal
    lies within the surface's cone, however the pad tilts."""
    mu = term.surface.mu
    if not term.rolling:
        return mu
    return float(np.tan(max(np.arctan(mu) - CAPABILITIES.pad_tilt, 0.0)))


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
        self.joint_lower, self.joint_upper = joint_box(robot.model, config.joint_margin)
        self.data = robot.scratch_data
        self.weight = robot.mass * GRAVITY
        # One force-bearing contact alone is a single support, with its own polygon
        # scale and its limb's balance margin.
        bearing = [c for c in contacts if bears_force(c, config.statics)]
        single = len(bearing) == 1
        scale = config.support_scale
        if single and config.single_support_scale is not None:
            scale = config.single_support_scale
        self.terms = [
            ContactTerm.build(robot, scene.surfaces[c.env_surface], c, config.statics, scale)
            for c in contacts
        ]
        start = 0
        for term in self.terms:
            term.force_start = start
            start += term.force_size
        self.nf = start
        if single:
            self._balance_room(robot, bearing[0].robot_surface, config.balance_margin)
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
        weights = np.full(self.nv, config.alpha)
        weights[:6] *= config.base_weight
        if config.base_yaw_weight is not None:  # about the pelvis's own z axis
            weights[5] = config.alpha * config.base_yaw_weight
        diagonal = np.concatenate(
            [2 * weights + config.damping, np.full(self.nf, 2 * config.gamma)]
        )
        face = _unit_friction_face(config.friction_edges, config.inner_friction)
        # A support with a point in it (a rolling pad) has no polygon to keep the COM off
        # its edges: every bearing contact takes a least force there (a crawl's stance of
        # two pads and a palm left the palm unloaded, the COM on the pads' diagonal).
        on_points = any(t.rolling and t.bears_force for t in self.terms)
        self._core = StaticsProblem(
            robot.model,
            self.data,
            [self._core_rows(term, face, on_points) for term in self.terms],
            self.nf,
            config.statics,
            self.weight,
            self.tau_max,
            self.joint_lower,
            self.joint_upper,
            max((term.placed_area_violation for term in self.terms), default=0.0),
            q_guide,
            weights,
            config.gamma,
            config.beta,
            -1 if self.target_term is None else self.terms.index(self.target_term),
            np.zeros(3) if self.target is None else self.target,
            np.diag(diagonal),  # of α‖q ⊖ q_guide‖²_W + γ‖φ‖², constant
        )
        if self.collisions is not None:
            self._core.use_collisions(self.collisions.core)
        both_feet = set(FEET) <= {c.robot_surface for c in contacts}
        if both_feet and config.foot_separation is not None:
            use_foot_separation(self._core, robot, config.foot_separation)

    def _core_rows(self, term: ContactTerm, face: np.ndarray, on_points: bool) -> ContactRows:
        """A contact as the compiled core's rows: its frame, target or surface polygon,
        force slice with its weight-scaled wrench map, friction faces (μ applied; none
        for a bilateral grasp) and, on a support with points, its least force."""
        placed = term.target is not None
        surface = term.surface
        outward, offsets = surface.halfplanes
        points = np.zeros((1, 3)) if term.bilateral or term.rolling else term.vertices
        bears = term.bears_force
        faces = np.zeros((0, 3))
        if bears and not term.bilateral:
            faces = np.column_stack([face[:, :2], face[:, 2] * _pyramid_mu(term)])
        return ContactRows(
            term.joint_id,
            term.surface_in_joint.homogeneous,
            term.joint_to_surface,
            placed,
            term.target_inverse.homogeneous if placed else np.eye(4),
            surface.center,
            surface.rotation,
            outward,
            offsets,
            points.T,
            term.force_start if bears else -1,
            self.weight * term.wrench_map if bears else np.zeros((6, 0)),
            faces,
            term.rolling,
            np.cos(CAPABILITIES.pad_tilt) if term.rolling else 0.0,
            CAPABILITIES.pad_least_force if on_points and bears else 0.0,
        )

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

    def evaluate(self, q: np.ndarray, phi: np.ndarray, with_jacobians: bool = True) -> Evaluation:
        """Constraints (and, with ``with_jacobians``, their Jacobians) and the objective.

        The compiled core (``src/ik_core``) evaluates every row: the contact geometry,
        the collision rows (at linearisation points only: the QP keeps the step out of
        collision, the success test checks the result, and line-search points skip the
        narrow phase; they stay out of the merit), the statics, the friction pyramids, the
        feet's separation (:mod:`~mc_gym.planning.foot_separation`) and the objective; the kinematics and joint Jacobians are left in :attr:`data`."""
        eq, eq_jac, ineq, ineq_jac, cost, grad, hess, violations, merit, mirrored, in_merit = (
            self._core.evaluate(q, phi, with_jacobians)
        )
        # Without Jacobians the gradient and Hessian come back empty.
        return Evaluation(
            eq, eq_jac, ineq, ineq_jac, cost, grad, hess, violations, merit, mirrored, in_merit
        )

    def pose_on_surface(self, with_jacobian: bool = True) -> tuple[np.ndarray, np.ndarray | None]:
        r"""(x, y, yaw) of the target's free contact on its surface (as
        :meth:`EnvSurface.from_world`), after kinematics, and the Gauss-Newton Jacobian
        (3, nv) of the β term (None without ``with_jacobian``; it needs joint Jacobians).

        With :math:`o` the surface frame's origin and :math:`(t, b, n_e)` the environment
        surface's axes, the rows of x and y are those of :math:`t^\top o`, :math:`b^\top o`;
        the yaw's row is the rate about the normal, :math:`n_e^\top \omega`: the yaw's
        derivative once the contact is flat on its surface, as every feasible point has
        it. Away from flat the exact derivative of the projected yaw,
        :math:`(\alpha\, x_r \times b - \beta\, x_r \times t)^\top \omega / (\alpha^2 +
        \beta^2)` with :math:`\alpha = t^\top x_r`, :math:`\beta = b^\top x_r`, grows without
        bound as the robot x axis turns towards the normal; measured, it cost the
        car-ingress search its plan (60 s, none against 36 transitions in 19 s) and the
        tilted spiral's took 3× the IK calls.
        """
        if self.target_term is None:
            raise ValueError("the problem has no target for a free contact")
        pose, jacobian = self._core.pose_on_surface(
            self.terms.index(self.target_term), with_jacobian
        )
        return np.asarray(pose), None if jacobian is None else np.asarray(jacobian)

    def tolerances(self) -> list[tuple[str, float]]:
        """The constraint families and their tolerances, in the order a failure's reason
        names those beyond them."""
        cfg = self.config
        return [
            ("contact geometry", cfg.geometry_tol),
            ("contact area", cfg.area_tol),
            ("static equilibrium", cfg.balance_tol),
            ("torque limits", cfg.torque_tol),
            ("friction", cfg.friction_tol),
            ("joint limits", cfg.joint_limit_tol),
            ("collisions", cfg.geometry_tol),
            ("foot separation", cfg.geometry_tol),
        ]

    def sqp(self) -> Sqp:
        """The SQP over this problem (the compiled core's, ``src/ik_core/sqp.cpp``) with
        the config's iteration settings; its QP steps by the compiled DAQP, or for
        another ``config.solver`` through qpsolvers (:mod:`~mc_gym.planning.qp_steps`),
        which also writes out the elastic QP should DAQP fail on it."""
        cfg = self.config
        steps = qpsolvers_steps(cfg.solver)

        def fallback(
            values: tuple, gradient: np.ndarray, lower: np.ndarray, upper: np.ndarray, elastic: bool
        ) -> tuple[np.ndarray | None, np.ndarray | None]:
            evaluation = Evaluation(*values)._replace(cost_grad=gradient)
            return steps(evaluation, lower, upper, elastic)

        return Sqp(
            self._core,
            cfg.max_iterations,
            cfg.trust_radius,
            cfg.step_tol,
            cfg.cost_tol,
            cfg.stall_iterations,
            cfg.stall_ratio,
            self.tolerances(),
            cfg.solver == "daqp",
            fallback,
        )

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
