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
joint-limit and collision velocity dampers (32-34).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import qpsolvers

from mc_gym.controllers.collision_damper import collision_rows
from mc_gym.controllers.control_contact import ControlContact
from mc_gym.controllers.control_state import ControlState
from mc_gym.controllers.controller_config import ControllerConfig
from mc_gym.controllers.joint_limit_damper import joint_limit_rows
from mc_gym.controllers.tasks import ForceTask, Task
from mc_gym.exceptions import InvalidConfigurationError
from mc_gym.planning.collision_constraints import CollisionConstraints
from mc_gym.robots import Robot
from mc_gym.scenes import Scene
from mc_gym.stance import Contact, ContactKind

__all__ = ["ControlOutput", "WholeBodyController"]

_GRAVITY = 9.81
_FORCE_BOUND = 1e5  # [N] box on the force variables: keeps the QP bounded


@dataclass(frozen=True)
class ControlOutput:
    """One control tick.

    Attributes:
        tau: joint torques [N m] (pinocchio joint order).
        qdd: joint accelerations of the QP.
        forces: world vertex forces (N, 3) per robot surface in contact [N].
        success: whether the QP was solved (else ``tau`` is the last safe command).
        status: "ok" or why the QP failed.
    """

    tau: np.ndarray
    qdd: np.ndarray
    forces: dict[str, np.ndarray]
    success: bool
    status: str


class WholeBodyController:
    """The whole-body QP: tasks, contacts and limits in, torques out.

    It reads the robot state as pinocchio (q, v) and knows nothing of the simulator.

    Args:
        robot: the robot.
        scene: the scene (surfaces for contacts, bodies for collision avoidance).
        config: settings.

    Attributes:
        tasks: the weighted tasks of eq. 26, edited freely between ticks.
        force_task: the force regularisation.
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
        self._collisions: CollisionConstraints | None = None
        self._last_tau = np.zeros(robot.model.nv - 6)
        self._tau_max = robot.model.effortLimit[6:]
        self.set_contacts([])

    def set_contacts(
        self, contacts: list[ControlContact], collision_exceptions: list[Contact] | None = None
    ) -> None:
        """The contacts to hold; bodies in contact (and those in ``collision_exceptions``,
        e.g. a foot landing) are not kept off their surface by the dampers."""
        self.contacts = [
            c.bind(
                self.robot,
                self.config.friction_form,
                self.config.friction_edges,
                self.config.support_scale,
            )
            for c in contacts
        ]
        if self.config.collisions:
            exempt = [
                Contact(c.robot_surface, c.surface.name, None, ContactKind.FREE)
                for c in self.contacts
            ] + list(collision_exceptions or [])
            self._collisions = CollisionConstraints(
                self.robot,
                self.scene,
                exempt,
                margin=0.0,
                activation=self.config.collision_influence,
            )

    def contact(self, robot_surface: str) -> ControlContact:
        """The held contact of a robot surface."""
        for contact in self.contacts:
            if contact.robot_surface == robot_surface:
                return contact
        raise KeyError(robot_surface)

    def state(self, q: np.ndarray, v: np.ndarray) -> ControlState:
        """Kinematics and dynamics at (q, v), validated."""
        if not (np.all(np.isfinite(q)) and np.all(np.isfinite(v))):
            raise InvalidConfigurationError("the robot state (q, v) holds NaN or inf")
        return ControlState.compute(self.robot, self.data, q, v)

    def solve(self, q: np.ndarray, v: np.ndarray) -> ControlOutput:
        """One tick: the QP at (q, v); on failure the last safe torques, flagged."""
        cfg = self.config
        state = self.state(q, v)
        nv, data = state.nv, state.data
        form = cfg.friction_form
        sizes = [c.variable_count for c in self.contacts]
        nz = int(sum(sizes))
        n = nv + nz
        T = _block_diag([c.force_map for c in self.contacts], nz)
        J_f = (
            np.vstack([c.vertex_jacobians(state) for c in self.contacts])
            if self.contacts
            else np.zeros((0, nv))
        )
        JtT = J_f.T @ T  # (nv, nz): generalized forces of z
        # Objective
        H = np.zeros((n, n))
        g = np.zeros(n)
        for task in self.tasks:
            J, b = task.least_squares(state)
            H[:nv, :nv] += 2.0 * task.weight * J.T @ J
            g[:nv] -= 2.0 * task.weight * J.T @ b
        H[:nv, :nv] += 2.0 * cfg.regularization * np.eye(nv)
        if nz:
            H[nv:, nv:] += self.force_task.objective(T, self.weight).H + 1e-9 * np.eye(nz)
        # Equalities: floating-base dynamics (27), fixed contacts (28).
        M, nle = data.M, data.nle
        A_rows = [np.hstack([M[:6], -JtT[:6]])]
        b_rows = [-nle[:6]]
        for contact in self.contacts:
            Jc, bc = contact.acceleration_rows(state, cfg.contact_damping)
            A_rows.append(np.hstack([Jc, np.zeros((6, nz))]))
            b_rows.append(bc)
        # Inequalities: torque limits (29), friction (31), normal-force bounds, dampers.
        torque = np.hstack([M[6:], -JtT[6:]])
        G_rows = [torque, -torque]
        h_rows = [self._tau_max - nle[6:], self._tau_max + nle[6:]]
        start = nv
        for contact, size in zip(self.contacts, sizes, strict=True):
            block = slice(start, start + size)
            F = contact.friction
            if len(F):
                rows = np.zeros((len(F), n))
                rows[:, block] = F
                G_rows.append(rows)
                h_rows.append(np.zeros(len(F)))
            normal = np.zeros(n)
            normal[block] = contact.normal_row
            if np.isfinite(contact.max_normal_force):
                G_rows.append(normal[None])
                h_rows.append(np.array([contact.max_normal_force]))
            if not contact.bilateral and cfg.min_normal_force > 0:
                G_rows.append(-normal[None])
                h_rows.append(np.array([-min(cfg.min_normal_force, contact.max_normal_force)]))
            start += size
        dampers = [
            joint_limit_rows(
                state, cfg.period, cfg.joint_influence, cfg.joint_security, cfg.joint_damping
            )
        ]
        if self._collisions is not None:
            dampers.append(
                collision_rows(
                    state,
                    self._collisions,
                    cfg.period,
                    cfg.collision_security,
                    cfg.collision_damping,
                )
            )
        for damper in dampers:
            G_rows.append(np.hstack([damper.G, np.zeros((len(damper.G), nz))]))
            h_rows.append(damper.h)
        lower = np.full(n, -np.inf)
        upper = np.full(n, np.inf)
        lower[nv:] = 0.0 if form == "V" else -_FORCE_BOUND
        upper[nv:] = _FORCE_BOUND
        if form == "V":  # bilateral contacts keep free forces
            start = nv
            for contact, size in zip(self.contacts, sizes, strict=True):
                if contact.bilateral:
                    lower[start : start + size] = -_FORCE_BOUND
                start += size
        x = qpsolvers.solve_qp(
            H,
            g,
            np.vstack(G_rows),
            np.concatenate(h_rows),
            np.vstack(A_rows),
            np.concatenate(b_rows),
            lower,
            upper,
            solver=cfg.solver,
        )
        if x is None or not np.all(np.isfinite(x)):
            return ControlOutput(self._last_tau.copy(), np.zeros(nv), {}, False, "QP infeasible")
        qdd, z = x[:nv], x[nv:]
        tau = M[6:] @ qdd + nle[6:] - JtT[6:] @ z
        tau = np.clip(tau, -self._tau_max, self._tau_max)  # the QP meets limits to its tolerance
        self._last_tau = tau
        forces, f, offset = {}, T @ z, 0
        for contact in self.contacts:
            count = 3 * contact.vertex_count
            forces[contact.robot_surface] = f[offset : offset + count].reshape(-1, 3)
            offset += count
        return ControlOutput(tau, qdd, forces, True, "ok")


def _block_diag(blocks: list[np.ndarray], columns: int) -> np.ndarray:
    rows = sum(b.shape[0] for b in blocks)
    out = np.zeros((rows, columns))
    r = c = 0
    for b in blocks:
        out[r : r + b.shape[0], c : c + b.shape[1]] = b
        r, c = r + b.shape[0], c + b.shape[1]
    return out
