"""Settings of the inverse kinematics-and-statics solver (§3.2)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Annotated

from mc_gym.exceptions import TaskConfigError
from mc_gym.robots.capabilities import CAPABILITIES
from mc_gym.schema import (
    EXTENT,
    Bounds,
    NonNegativeFloat,
    OneOf,
    PositiveFloat,
    PositiveInt,
    check_fields,
)

__all__ = ["IKStaticsConfig"]

SHRINK = Bounds(0.0, 1.0, strict=True)  # a scale in (0, 1]
FrictionEdges = Annotated[int, Bounds(3)]


def qp_solvers() -> list[str]:
    """The QP solvers qpsolvers finds installed."""
    import qpsolvers

    return list(qpsolvers.available_solvers)


@dataclass(frozen=True)
class IKStaticsConfig:
    """Weights of obj₁/obj₂ (eq. 24-25), tolerances and SQP settings.

    Attributes:
        alpha: weight of the distance to the guide configuration (α).
        beta: weight of the distance of a free contact to its target pose (β) [1/m²].
        gamma: weight of the squared contact forces, in units of the weight m g (γ).
        base_weight: relative weight of the free-flyer coordinates in the distance
            (the yaw's too unless ``base_yaw_weight`` is set).
        base_yaw_weight: relative weight of the free flyer's turn about its own z axis
            (the pelvis's yaw when upright); None: ``base_weight``. At 0.1 the pelvis
            turns freely (103° in one transition of the tilted spiral, the stance sole
            then sliding); 1.0 makes it as dear as a joint (see ``free_limbs_at_rest``).
        free_limbs_at_rest: the α term's default guide (no ``q_guide``) holds the joints
            that carry no contact, the legs' excepted, at the standing posture
            (:mod:`~mc_gym.planning.rest_guide`), not where the last transition left
            them. Off by default: with ``base_yaw_weight=1.0`` the tilted spiral's
            seeds 0–9 and 200–209 executed 10 plans of 20 against 6, but stairs seeds
            2, 3 and 5 stop (README).
        damping: Levenberg-Marquardt damping on the configuration step.
        max_iterations: SQP iterations before giving up.
        stall_iterations: an infeasible solve whose constraint violation did not fall
            below ``stall_ratio`` times its best of before over this many iterations
            has stalled: it gives up (most failures stall this way, far from
            ``max_iterations``). 4 rather than 6: on the recorded requests
            (``benchmarks/ik_requests.py``) 21 % less solve time, 6 of 944 solves
            lost.
        stall_ratio: see ``stall_iterations``.
        trust_radius: largest configuration step per iteration [rad or m].
        geometry_tol: contact position and orientation tolerance [m, rad].
        area_tol: how far [m] a contact polygon may leave its surface's polygon (a
            placed contact's is given; the controller re-solving from measured contacts
            tolerates a few millimetres of overhang).
        balance_tol: Newton-Euler residual tolerance, relative to m g.
        torque_tol: torque-limit tolerance [N m].
        friction_tol: friction-pyramid tolerance, relative to m g.
        joint_limit_tol: joint-limit tolerance [rad].
        joint_margin: how far [rad] the joints keep inside their limits (0: up to them;
            a controller whose joint-limit dampers keep a security distance can only
            track configurations that keep at least as much).
        balance_margin: the same [rad] for the joints of the limb of a stance's only
            force-bearing contact, by which a controller balances on it.
        step_tol: a configuration step below this norm ends the iterations.
        cost_tol: a feasible iterate whose QP step predicts a smaller decrease of the
            objective ends the iterations.
        support_scale: force-bearing polygons shrunk about their vertex mean by this
            factor for the balance (constraint 1): the centre of pressure, and the COM of
            a stance, keep a margin from the edges that a controller needs.
        single_support_scale: the same for a stance's only force-bearing contact (a
            swing's stance sole): its centre of pressure and the COM keep farther from
            the edges, the room the controller balances the swing in (None:
            ``support_scale``).
        torque_margin: fraction of each joint's effort limit held in reserve: static
            torques stay below ``(1 - torque_margin)`` times the limit.
        friction_edges: sides of the linearized friction pyramid.
        inner_friction: inner (True) or outer pyramid (eq. 2-5).
        solver: the QP subproblems' solver: "daqp" (the default) in the compiled SQP,
            any other qpsolvers backend through Python (:mod:`~mc_gym.planning.qp_steps`).
        statics: False for pure inverse kinematics: no forces, no balance, no torques.
        collisions: avoid collisions with the scene and between robot links.
        collision_margin: smallest distance kept between bodies [m] (the controller's
            collision dampers' security distance and a slack), but for pairs already
            closer at the warm start, which only may not come closer
            (:meth:`~mc_gym.planning.collision_constraints.CollisionConstraints.hold`).
        self_collision_margin: the same between two links, but the link of a contact
            being placed, which keeps ``collision_margin`` from the others (0: with a
            margin, the SQP lost the way round a leg for an arm reaching from a seated
            start).
        contact_sink: how deep [m] the pieces of a contact's link and of the link
            before it, other than the pad that makes the contact, may reach into its
            surface: as deep as the simulator's check tolerates
            (:func:`mc_gym.sim.penetration.penetrations`, 5 mm; G1's wrist pitch link
            reaches 4.6 mm past a flat palm). None exempts them against that surface,
            as the controller's dampers do.
        foot_separation: how far [m] the left sole's centre stays on the left of the
            right one's, along the pelvis's lateral axis, in a request with both feet
            among its contacts (:mod:`~mc_gym.planning.foot_separation`; None: the feet may
            cross).
        hanging_foot_travel: the farthest [m] a transition of
            :func:`~mc_gym.planning.apply_move` may move a foot whose leg touches
            nothing in both its stances (a check after the solve, not a row of it;
            None: no bound). The IK swings a hanging foot as a counterweight (0.4 m as
            a hand takes the stairs' rail), and the next swing from there can stick
            against the stance leg (stairs, seeds 200-209: 8 of 10 plans executed
            with 0.25 m, 7 without; README).
        reach_check: refuse, before any iteration, a request with two contacts farther
            apart than the kinematic chain between them can span (a necessary
            condition: :mod:`mc_gym.planning.reach_bound`).
    """

    alpha: NonNegativeFloat = 1.0
    beta: NonNegativeFloat = 10.0
    gamma: NonNegativeFloat = 1e-2
    base_weight: NonNegativeFloat = 0.1
    base_yaw_weight: NonNegativeFloat | None = None
    free_limbs_at_rest: bool = False
    damping: NonNegativeFloat = 1e-4
    max_iterations: PositiveInt = 150
    stall_iterations: PositiveInt = 4
    stall_ratio: Annotated[float, SHRINK] = 0.9
    trust_radius: PositiveFloat = 0.3
    geometry_tol: PositiveFloat = 1e-4
    area_tol: NonNegativeFloat = 1e-4
    balance_tol: PositiveFloat = 1e-5
    torque_tol: NonNegativeFloat = 1e-3
    friction_tol: NonNegativeFloat = 1e-6
    joint_limit_tol: NonNegativeFloat = 1e-8
    joint_margin: NonNegativeFloat = CAPABILITIES.joint_margin
    balance_margin: NonNegativeFloat = CAPABILITIES.balance_margin
    step_tol: NonNegativeFloat = 1e-6
    cost_tol: NonNegativeFloat = 1e-6
    support_scale: Annotated[float, SHRINK] = 0.6
    single_support_scale: Annotated[float, SHRINK] | None = 0.4
    torque_margin: Annotated[float, Bounds(0.0, 1.0)] = CAPABILITIES.torque_margin
    friction_edges: FrictionEdges = 4
    inner_friction: bool = True
    solver: Annotated[str, OneOf(qp_solvers)] = "daqp"
    statics: bool = True
    collisions: bool = True
    collision_margin: NonNegativeFloat = CAPABILITIES.collision_margin
    self_collision_margin: NonNegativeFloat = 0.0
    contact_sink: NonNegativeFloat | None = 0.005
    reach_check: bool = True
    foot_separation: Annotated[float, EXTENT] | None = CAPABILITIES.foot_separation
    hanging_foot_travel: NonNegativeFloat | None = 0.25

    def __post_init__(self) -> None:
        check_fields(self, TaskConfigError)
