r"""The weighted whole-body QP (§4.2, eq. 26-34), in the reduced variables :math:`(\ddot q, z)`.

The torques are eliminated through the equations of motion (27): with the stacked
vertex forces :math:`f = T z` (see :mod:`mc_gym.controllers.control_contact`),

.. math::

    u = \big(M \ddot q + N - J^\top T z\big)_{\text{joints}}, \qquad
    \big(M \ddot q + N - J^\top T z\big)_{\text{base}} = 0,

so the QP is

.. math::

    \min_{\ddot q, z} \sum_j w_j \|J_j \ddot q - b_j\|^2 + w_f \|T z / m g\|^2 + \epsilon \|\ddot q\|^2

subject to the base rows above, fixed contacts (28), torque limits (29) on the joint
rows, friction (30 or 31), a bound on each contact's summed normal force, and the
joint-limit and collision velocity dampers (32-34). The joint-limit dampers bound one
joint's :math:`\ddot q` each: they are the QP's box. The torque limits, which seldom
bind, join the QP only when its torques leave them (:meth:`WholeBodyController.solve`).

When the constraints cannot hold together for a tick (a damper that the contacts keep
from braking, a torque limit met at the edge of a posture), the controller degrades
as the mature whole-body controllers do rather than stopping: the physical rows —
equations of motion, fixed contacts, friction — stay hard, and the *soft* rows
:math:`G_s x \leq h_s` (torque limits, normal-force bounds, the dampers; each row scaled
to unit norm) get slack variables :math:`s \geq 0` whose squares weigh far more than
any task (:math:`w = 10^6`, against task weights of at most :math:`10^3`):

.. math::

    \min_{\ddot q, z,\ s \geq 0}\ \text{eq. 26} + w \|s\|^2
    \quad \text{s.t. hard rows}, \quad G_s x \leq h_s + s,

nearly the least violation first and then the tasks; the tick is reported as relaxed,
naming the families. (A two-stage, exactly lexicographic form — the least violation,
then the tasks within it — loses its second stage to DAQP's tolerances: the set left is
thin.)
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from mc_gym.controllers.capture_point import capture_point_rows
from mc_gym.controllers.collision_damper import CollisionDamper
from mc_gym.controllers.control_contact import ContactRows, ControlContact
from mc_gym.controllers.control_state import Constraint, ControlState, Objective
from mc_gym.controllers.controller_config import ControllerConfig
from mc_gym.controllers.dense_qp import DenseQP, solve_dense_qp
from mc_gym.controllers.joint_limit_damper import joint_limit_bounds
from mc_gym.controllers.tasks import ForceTask, Task
from mc_gym.exceptions import InvalidConfigurationError
from mc_gym.planning.collision_constraints import CollisionConstraints
from mc_gym.robots import CAPABILITIES, Robot
from mc_gym.scenes import Scene
from mc_gym.stance import Contact, ContactKind

__all__ = ["ControlOutput", "WholeBodyController"]

_GRAVITY = 9.81
_FORCE_BOUND = 1e5  # [N] box on the force variables: keeps the QP bounded
_JOINT_LIMITS = "joint-limit dampers"  # the family the box holds (the others are rows)
_TORQUE_LIMITS = "torque limits"
_TORQUE_TOLERANCE = 1e-6  # [N m] a torque limit met to DAQP's primal tolerance
_HARD = ("friction",)  # the inequality families never relaxed (the others are soft)
_RANK_TOLERANCE = 1e-6  # relative singular value of a dependent contact row
_SLACK_WEIGHT = 1e6  # w of a soft row's violation, the row at unit norm over (q̈, z)
_SLACK_TOLERANCE = 1e-6  # a slack below this is no relaxation
# The relaxed QP's solvers, in turn, when the configured one fails it: DAQP (active set)
# and ProxQP (augmented Lagrangian) both fail a few of these larger, stiffer QPs (their
# slacks weigh 10⁶ against a 10⁻⁶ regularisation) that CVXOPT's interior point solves in
# ~25 ms (tilted spiral seed 209, step 15; stairs seed 219, step 21).
_FALLBACK_SOLVERS = ("proxqp", "cvxopt")
# DAQP on the relaxed QP: the 2 212 of one execution (tilted spiral seed 200) took a
# median 127 active-set iterations, at most 2 691; one it fails spends its default
# 10 000 (~0.4 s) before the fallbacks.
_RELAXED_SETTINGS = {"daqp": {"iter_limit": 4000}}


@dataclass(frozen=True)
class ControlOutput:
    """One control tick.

    Attributes:
        tau: joint torques [N m] (pinocchio joint order).
        qdd: joint accelerations of the QP.
        forces: world vertex forces (N, 3) per robot surface in contact [N].
        success: whether the QP was solved, exactly or relaxed (else ``tau`` is the last
            safe command).
        status: "ok", "relaxed (families)" or why the QP failed.
        relaxed: the soft constraint families this tick relaxed (see the module).
    """

    tau: np.ndarray
    qdd: np.ndarray
    forces: dict[str, np.ndarray]
    success: bool
    status: str
    relaxed: tuple[str, ...] = ()


class WholeBodyController:
    """The whole-body QP: tasks, contacts and limits in, torques out.

    It reads the robot state as pinocchio (q, v) and knows nothing of the simulator.

    Args:
        robot: the robot.
        scene: the scene (surfaces for contacts, bodies for collision avoidance).
        config: settings.

    Attributes:
        tasks: the weighted tasks of eq. 26, edited freely between ticks.
        force_task: the force regularisation (read by :meth:`set_contacts`).
        contacts: the contacts held, set by :meth:`set_contacts`.
    """

    def __init__(self, robot: Robot, scene: Scene, config: ControllerConfig | None = None) -> None:
        self.robot, self.scene = robot, scene
        self.config = config or ControllerConfig()
        self.data = robot.model.createData()
        self.weight = robot.mass * _GRAVITY
        self.tasks: list[Task] = []
        self.force_task = ForceTask(self.config.force_weight)
        self.contacts: list[ControlContact] = []
        self._collisions: CollisionDamper | None = None
        self._goal: tuple[pin.Data, list[int], list[int]] | None = None  # set_goal's
        self._goal_data = robot.model.createData()  # the goal's kinematics
        self._last_tau = np.zeros(robot.model.nv - 6)
        self._tau_max = robot.model.effortLimit[6:]
        self._tau_limit = self._tau_max + _TORQUE_TOLERANCE
        self.set_contacts([])

    def set_contacts(
        self, contacts: list[ControlContact], collision_exceptions: list[Contact] | None = None
    ) -> None:
        """The contacts to hold; bodies in contact (and those in ``collision_exceptions``,
        e.g. a foot landing) are not kept off their surface by the dampers, and a held
        contact's link (fixed by its contact) is kept off nothing."""
        self.contacts = [
            c.bind(
                self.robot,
                self.config.friction_form,
                self.config.friction_edges,
                self.config.support_scale,
                self.config.friction_scale,
            )
            for c in contacts
        ]
        self._force_map = _block_diag([c.force_map for c in self.contacts])  # T
        self._fixed_cost = self._fixed_objective()
        self._friction, self._normal_rows = self._contact_rows()
        if self.config.collisions:
            exempt = [
                Contact(c.robot_surface, c.surface.name, None, ContactKind.FREE)
                for c in self.contacts
            ] + list(collision_exceptions or [])
            cfg = self.config
            pairs = CollisionConstraints(
                self.robot,
                self.scene,
                exempt,
                margin=0.0,
                activation=cfg.collision_influence,
                self_activation=cfg.self_collision_influence,
                held=[c.robot_surface for c in self.contacts],
            )
            self._collisions = CollisionDamper(
                pairs,
                cfg.period,
                cfg.collision_security,
                cfg.collision_damping,
                cfg.collision_deceleration,
                cfg.collision_refresh,
            )
            self._collisions.room(self._goal)

    def set_goal(
        self, q: np.ndarray | None, moving: Sequence[int] = (), still: Sequence[int] = ()
    ) -> None:
        """The configuration the robot is being taken to (a step's transition
        configuration), or None; a link of the ``moving`` joints (a limb going to its
        place) and one of the ``still`` ones (the trunk) that it has closer than the
        dampers' security keep only that much room (:meth:`CollisionDamper.room`)."""
        self._goal = None
        if q is not None:
            pin.framesForwardKinematics(self.robot.model, self._goal_data, q)
            self._goal = (self._goal_data, list(moving), list(still))
        if self._collisions is not None:
            self._collisions.room(self._goal)

    def contact(self, robot_surface: str) -> ControlContact:
        """The held contact of a robot surface."""
        for contact in self.contacts:
            if contact.robot_surface == robot_surface:
                return contact
        raise KeyError(robot_surface)

    def state(self, q: np.ndarray, v: np.ndarray) -> ControlState:
        """Kinematics and dynamics at (q, v), validated."""
        if not (np.isfinite(q).all() and np.isfinite(v).all()):
            raise InvalidConfigurationError("the robot state (q, v) holds NaN or inf")
        return ControlState.compute(self.robot, self.data, q, v)

    def solve(
        self, q: np.ndarray, v: np.ndarray, state: ControlState | None = None
    ) -> ControlOutput:
        """One tick: the QP at (q, v); on failure the last safe torques, flagged with
        the constraint families that make the QP infeasible.

        The torque limits (29) seldom bind: the QP is solved without them, and again
        with them only when its torques leave them. Either way the minimiser is the QP's:
        a convex cost's minimiser over a larger set that lies in the smaller set minimises
        it there too (and when the larger set is empty, so is the smaller).

        Args:
            q: configuration.
            v: velocity.
            state: :meth:`state` at (q, v), when the caller has it already.
        """
        state = state if state is not None else self.state(q, v)
        nv = state.nv
        cfg = self.config
        contact_rows = [
            c.rows(state, cfg.contact_damping, cfg.contact_press) for c in self.contacts
        ]
        # (nv, nz): generalized forces of z, J_f^T T
        JtT = np.hstack([np.zeros((nv, 0))] + [r.generalized_forces for r in contact_rows])
        families = self._inequalities(state, JtT)
        problem = DenseQP(
            *self._objective(state),
            *_stack(families.values()),
            *self._equalities(state, JtT, contact_rows),
            *self._bounds(state, JtT.shape[1]),
        )
        x = self._qp(problem)
        tau = None if x is None else self._torques(state, JtT, x)
        if tau is None or np.any(np.abs(tau) > self._tau_limit):
            # the torque limits join (or, with no solution, are there to be diagnosed)
            families = {_TORQUE_LIMITS: self._torque_limits(state, JtT), **families}
            problem = problem._replace(**_stack(families.values())._asdict())
            x = None if x is None else self._qp(problem)
            tau = None if x is None else self._torques(state, JtT, x)
        relaxed: tuple[str, ...] = ()
        if x is None or tau is None:
            if _TORQUE_LIMITS not in families:
                families = {_TORQUE_LIMITS: self._torque_limits(state, JtT), **families}
            x, relaxed = self._least_violation(problem, families, nv)
            tau = None if x is None else self._torques(state, JtT, x)
        if x is None or tau is None:
            blocking = [
                name
                for name in [*families, _JOINT_LIMITS]
                if self._qp(_relaxed(problem, families, name, nv)) is not None
            ]
            status = "QP infeasible" + (f" ({', '.join(blocking)})" if blocking else "")
            return ControlOutput(self._last_tau.copy(), np.zeros(nv), {}, False, status)
        qdd, z = x[:nv], x[nv:]
        tau = np.clip(tau, -self._tau_max, self._tau_max)  # the QP meets limits to its tolerance
        self._last_tau = tau
        forces, f, offset = {}, self._force_map @ z, 0
        for contact in self.contacts:
            count = 3 * contact.vertex_count
            forces[contact.robot_surface] = f[offset : offset + count].reshape(-1, 3)
            offset += count
        status = f"relaxed ({', '.join(relaxed)})" if relaxed else "ok"
        return ControlOutput(tau, qdd, forces, True, status, relaxed)

    def _least_violation(
        self, problem: DenseQP, families: dict[str, Constraint], nv: int
    ) -> tuple[np.ndarray | None, tuple[str, ...]]:
        """The QP with its soft rows relaxed by penalised slacks (module docstring);
        (None, ()) when even the hard rows cannot hold."""
        n = len(problem.c)
        joints = np.eye(n)[6:nv]
        soft = {k: c for k, c in families.items() if k not in _HARD}
        soft[_JOINT_LIMITS] = Constraint(
            np.vstack([joints, -joints]),
            np.concatenate([problem.upper[6:nv], -problem.lower[6:nv]]),
        )
        names = np.concatenate([np.full(len(c.h), k, dtype=object) for k, c in soft.items()])
        G, h = _stack(soft.values(), n)
        finite = np.isfinite(h)
        norms = np.linalg.norm(G, axis=1)
        keep = finite & (norms > 0)
        G, h, names = G[keep] / norms[keep, None], h[keep] / norms[keep], names[keep]
        hard = _stack((c for k, c in families.items() if k in _HARD), n)
        lower, upper = problem.lower.copy(), problem.upper.copy()
        lower[6:nv], upper[6:nv] = -np.inf, np.inf  # the joint box is among the soft rows
        m = len(h)
        H = np.zeros((n + m, n + m))
        H[:n, :n] = problem.H
        H[n:, n:] = 2.0 * _SLACK_WEIGHT * np.eye(m)
        relaxed = DenseQP(
            H,
            np.concatenate([problem.c, np.zeros(m)]),
            np.block([[hard.G, np.zeros((len(hard.h), m))], [G, -np.eye(m)]]),
            np.concatenate([hard.h, h]),
            np.hstack([problem.A, np.zeros((len(problem.b), m))]),
            problem.b,
            np.concatenate([lower, np.zeros(m)]),
            np.concatenate([upper, np.full(m, np.inf)]),
        )
        y = solve_dense_qp(
            relaxed, self.config.solver, **_RELAXED_SETTINGS.get(self.config.solver, {})
        )
        for solver in _FALLBACK_SOLVERS:
            if y is None and solver != self.config.solver:
                y = solve_dense_qp(relaxed, solver)
        if y is None:
            return None, ()
        x, slack = y[:n], y[n:]
        return x, tuple(dict.fromkeys(names[slack > _SLACK_TOLERANCE]))

    def _torques(self, state: ControlState, JtT: np.ndarray, x: np.ndarray) -> np.ndarray:
        """The joint rows of the equations of motion (27) at the QP's (q̈, z)."""
        nv = state.nv
        return state.data.M[6:] @ x[:nv] + state.data.nle[6:] - JtT[6:] @ x[nv:]

    def _qp(self, problem: DenseQP) -> np.ndarray | None:
        return solve_dense_qp(problem, self.config.solver)

    def _objective(self, state: ControlState) -> Objective:
        """Eq. 26 over (q̈, z): the weighted tasks (stacked: one product for all) on top of
        the terms that do not change between ticks."""
        nv = state.nv
        rows = [task.least_squares(state) for task in self.tasks]
        J = np.concatenate([np.zeros((0, nv))] + [J for J, _ in rows])
        b = np.concatenate([np.zeros(0)] + [b for _, b in rows])
        weights = np.repeat([2.0 * task.weight for task in self.tasks], [len(b) for _, b in rows])
        weighted = J.T * weights
        H = self._fixed_cost.copy()
        H[:nv, :nv] += weighted @ J
        c = np.zeros(len(H))
        c[:nv] = -(weighted @ b)
        return Objective(H, c)

    def _fixed_objective(self) -> np.ndarray:
        """The Hessian's terms fixed with the contacts: the regularisation of q̈ and the
        force regularisation (with a 1e-9 floor on z, which it leaves semi-definite in
        the V-form)."""
        nv, nz = self.robot.model.nv, self._force_map.shape[1]
        H = np.zeros((nv + nz, nv + nz))
        H[:nv, :nv] = 2.0 * self.config.regularization * np.eye(nv)
        if nz:
            grasps = np.concatenate(
                [np.full(3 * c.vertex_count, c.bilateral) for c in self.contacts]
            )
            forces = self.force_task.objective(self._force_map, self.weight, grasps)
            H[nv:, nv:] = forces.H + 1e-9 * np.eye(nz)
        return H

    def _equalities(
        self, state: ControlState, JtT: np.ndarray, contact_rows: list[ContactRows]
    ) -> Constraint:
        r"""Floating-base rows of the equations of motion (27), fixed contacts (28).

        Contacts that close kinematic loops through the body (a crawl's knees and
        forearms: 24 rows of rank 23 for G1) have dependent rows, whose right-hand sides
        — drifts, slip damping and press, each measured in MuJoCo's state — need not
        agree: :math:`A \ddot q = b` then has no solution at all. Their rows are replaced
        by their projection on the row space, :math:`U_r^\top A \ddot q = U_r^\top b`
        with :math:`A = U_r S_r V_r^\top` (the singular values above
        :data:`_RANK_TOLERANCE` of the largest): the least-squares consistent part of the
        contact motion, the same set when the rows are independent (left as they are)."""
        base = np.hstack([state.data.M[:6], -JtT[:6]])
        if not contact_rows:
            return Constraint(base, -state.data.nle[:6])
        A = np.vstack([rows.A for rows in contact_rows])
        b = np.concatenate([rows.b for rows in contact_rows])
        if not _independent(A):
            U, S, _ = np.linalg.svd(A, full_matrices=False)
            rank = int(np.sum(S > _RANK_TOLERANCE * S[0]))
            A, b = U[:, :rank].T @ A, U[:, :rank].T @ b
        held = np.hstack([A, np.zeros((len(A), JtT.shape[1]))])
        return Constraint(np.vstack([base, held]), np.concatenate([-state.data.nle[:6], b]))

    def _torque_limits(self, state: ControlState, JtT: np.ndarray) -> Constraint:
        """Torque limits (29): :math:`|u| \\leq u_{\\max}` on the joint rows of (27)."""
        nv, nz = state.nv, JtT.shape[1]
        M, nle = state.data.M, state.data.nle
        G = np.empty((2 * (nv - 6), nv + nz))
        G[: nv - 6, :nv] = M[6:]
        G[: nv - 6, nv:] = -JtT[6:]
        G[nv - 6 :] = -G[: nv - 6]
        return Constraint(G, np.concatenate([self._tau_max - nle[6:], self._tau_max + nle[6:]]))

    def _least_normal_force(self) -> float:
        """The least summed normal force [N] of each unilateral contact: the configured
        ``min_normal_force``, and on a stance borne on a rolling pad the planner's
        ``pad_least_force`` m g (:data:`~mc_gym.robots.CAPABILITIES`), which its
        transition configurations balance with: left to the QP, a cargo-bay knee held
        while a hand swings carried nothing, lifted off its pad and slid 2 cm (cargo
        bay seed 4, step 27). A contact being unloaded keeps the smaller of this and its
        ``max_normal_force``."""
        least = self.config.min_normal_force
        if any(c.rolling and not c.bilateral for c in self.contacts):
            least = max(least, CAPABILITIES.pad_least_force * self.weight)
        return least

    def _inequalities(self, state: ControlState, JtT: np.ndarray) -> dict[str, Constraint]:
        """Friction (31), normal-force bounds, the collision dampers and, in single
        support, the capture-point bound (the torque limits, :meth:`_torque_limits`,
        join when they bind)."""
        cfg, n = self.config, state.nv + JtT.shape[1]
        forces, least = [], self._least_normal_force()
        for contact, normal in zip(self.contacts, self._normal_rows, strict=True):
            if np.isfinite(contact.max_normal_force):
                forces.append(Constraint(normal[None], np.array([contact.max_normal_force])))
            if not contact.bilateral and least > 0:
                bound = min(least, contact.max_normal_force)
                forces.append(Constraint(-normal[None], np.array([-bound])))
        families = {"friction": self._friction, "normal-force bounds": _stack(forces, n)}
        if self._collisions is not None:
            damper = self._collisions.rows(state)
            G = np.zeros((len(damper.G), n))
            G[:, : state.nv] = damper.G
            families["collision dampers"] = Constraint(G, damper.h)
        if cfg.capture_point and len(self.contacts) == 1:
            rows = capture_point_rows(
                state, self.contacts[0], cfg.capture_scale, cfg.capture_horizon
            )
            G = np.zeros((len(rows.h), n))
            G[:, : state.nv] = rows.G
            families["capture point"] = Constraint(G, rows.h)
        return families

    def _contact_rows(self) -> tuple[Constraint, list[np.ndarray]]:
        """The rows fixed with the contacts, over (q̈, z): friction (31), and each
        contact's summed normal force."""
        nv, nz = self.robot.model.nv, self._force_map.shape[1]
        friction = np.zeros((sum(len(c.friction) for c in self.contacts), nv + nz))
        normals, start, row = [], nv, 0
        for contact in self.contacts:
            block = slice(start, start + contact.variable_count)
            friction[row : row + len(contact.friction), block] = contact.friction
            normal = np.zeros(nv + nz)
            normal[block] = contact.normal_row
            normals.append(normal)
            row, start = row + len(contact.friction), start + contact.variable_count
        return Constraint(friction, np.zeros(len(friction))), normals

    def _bounds(self, state: ControlState, nz: int) -> tuple[np.ndarray, np.ndarray]:
        """Box on (q̈, z): the joint-limit dampers on the joints' q̈; λ ≥ 0 in the V-form; a
        grasp being unloaded has every force component within its bound shared by the
        vertices (its pull and shear too)."""
        cfg, nv = self.config, state.nv
        lower = np.full(nv + nz, -np.inf)
        upper = np.full(nv + nz, np.inf)
        lower[6:nv], upper[6:nv] = joint_limit_bounds(
            state, cfg.period, cfg.joint_security, cfg.joint_deceleration
        )
        start = nv
        for contact in self.contacts:
            block = slice(start, start + contact.variable_count)
            bound = _FORCE_BOUND
            if contact.bilateral and np.isfinite(contact.max_normal_force):
                bound = min(bound, contact.max_normal_force / contact.vertex_count)
            lower[block], upper[block] = -bound, bound
            if cfg.friction_form == "V" and not contact.bilateral:
                lower[block] = 0.0
            start += contact.variable_count
        return lower, upper


def _independent(A: np.ndarray) -> bool:
    r"""Whether the rows of A are independent, by a Cholesky factorisation of
    :math:`A A^\top` with every pivot above :data:`_RANK_TOLERANCE` squared of the
    largest diagonal (the pivots' product is that of the squared singular values: a
    dependent row leaves one at round-off). A few µs for the contact rows, against
    50-130 µs for their SVD, which runs only when this fails."""
    gram = A @ A.T
    try:
        pivots = np.diag(np.linalg.cholesky(gram)) ** 2
    except np.linalg.LinAlgError:
        return False
    return bool(pivots.min() > _RANK_TOLERANCE**2 * gram.diagonal().max())


def _stack(constraints: Iterable[Constraint], n: int = 0) -> Constraint:
    """The constraints one above the other (``n`` columns when there are none)."""
    constraints = list(constraints)
    if not constraints:
        return Constraint(np.zeros((0, n)), np.zeros(0))
    return Constraint(
        np.concatenate([c.G for c in constraints]), np.concatenate([c.h for c in constraints])
    )


def _relaxed(problem: DenseQP, families: dict[str, Constraint], name: str, nv: int) -> DenseQP:
    """The QP without one constraint family: its rows, or the joint-limit box."""
    if name == _JOINT_LIMITS:
        lower, upper = problem.lower.copy(), problem.upper.copy()
        lower[6:nv], upper[6:nv] = -np.inf, np.inf
        return problem._replace(lower=lower, upper=upper)
    G, h = _stack(c for k, c in families.items() if k != name)
    return problem._replace(G=G, h=h)


def _block_diag(blocks: list[np.ndarray]) -> np.ndarray:
    rows, columns = sum(b.shape[0] for b in blocks), sum(b.shape[1] for b in blocks)
    out = np.zeros((rows, columns))
    r = c = 0
    for b in blocks:
        out[r : r + b.shape[0], c : c + b.shape[1]] = b
        r, c = r + b.shape[0], c + b.shape[1]
    return out
