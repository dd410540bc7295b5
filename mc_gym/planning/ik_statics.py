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
:math:`\partial \tau_s / \partial f = -J^\top` — and solves a QP inside a trust region
(:mod:`~mc_gym.planning.qp_steps`: DAQP, elastic when the linearisation is
inconsistent). An :math:`\ell_1` merit :math:`c(x) + \nu \|\text{violation}(x)\|_1`
(every constraint but the collision rows, which the QP keeps) with backtracking over
the steps 1, ½, ¼, ⅛ decides the step; its penalty starts at 100 and is kept at
:math:`\nu \geq 1.1 \, \|\lambda\|_\infty` over the plain QPs' multipliers of the merit's
rows (never lowered): the merit is exact when :math:`\nu` exceeds the multipliers at a
solution (Nocedal and Wright, Numerical Optimization, Thm. 17.3), and with a smaller
:math:`\nu` its minimisers leave the constraints where the objective pulls harder, the
line search stalling a hair from feasibility. A full step doubles the trust region
(up to ``trust_radius``), a shortened one halves it; when no step lowers the merit, a
least-norm step onto the linearised constraints (the objective dropped) is taken if it
lowers the violation, else the region shrinks fourfold down to 0.1 mm. The solve ends
at a feasible point whose step predicts a decrease below ``cost_tol`` or moves less
than ``step_tol``; it gives up when the violation has not fallen below
``stall_ratio`` times its earlier best over ``stall_iterations`` iterations (after up
to three restoration steps), or after ``max_iterations``. Success is judged on the true
nonlinear constraints, collision avoidance (constraint 5,
:mod:`mc_gym.planning.collision_constraints`) included.

The evaluation of the constraints, their Jacobians and the objective, the iterations,
the QP steps (DAQP's C library) and the line search are compiled C++
(``src/ik_core/sqp.cpp``, through :meth:`IKStaticsProblem.sqp
<mc_gym.planning.ik_statics_problem.IKStaticsProblem.sqp>`); the request's checks and
set-up are here.

Before the SQP, a necessary condition: two contacts farther apart than the kinematic
chain between their surfaces can ever span (:mod:`mc_gym.planning.reach_bound`)
fail at once, with no iteration.
"""

from __future__ import annotations

import time
from collections.abc import Iterable

import numpy as np

from mc_gym.exceptions import InvalidStanceError
from mc_gym.planning.contact_terms import bears_force
from mc_gym.planning.ik_statics_config import IKStaticsConfig
from mc_gym.planning.ik_statics_problem import IKStaticsProblem, joint_box
from mc_gym.planning.reach_bound import unreachable_pair
from mc_gym.planning.rest_guide import rest_guide
from mc_gym.planning.statics_result import StaticsResult
from mc_gym.robots import Robot
from mc_gym.scenes import Scene
from mc_gym.stance import Contact, Pose

__all__ = ["solve_ik_statics"]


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
    q, phi, iterations, success, reason, cost, violations = problem.sqp().solve(q, phi)
    return StaticsResult(
        success=success,
        q=q,
        forces=problem.world_forces(q, phi),
        cost=cost,
        iterations=iterations,
        solve_time=time.perf_counter() - started,
        reason=reason,
        violations=violations,
    )
