"""Settings of the whole-body QP controller (§4.2)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Annotated

from mc_gym.exceptions import TaskConfigError
from mc_gym.planning.ik_statics_config import FrictionEdges, qp_solvers
from mc_gym.robots.capabilities import CAPABILITIES
from mc_gym.schema import Bounds, NonNegativeFloat, OneOf, PositiveFloat, PositiveInt, check_fields

__all__ = ["ControllerConfig"]


@dataclass(frozen=True)
class ControllerConfig:
    """Whole-body QP settings.

    Attributes:
        period: control period :math:`\\bar t` [s] (500 Hz by default).
        solver: QP solver, a qpsolvers backend name (``daqp`` is called directly).
        friction_form: ``"H"`` (faces, eq. 31) or ``"V"`` (edges, eq. 30).
        friction_edges: sides of the linearized friction pyramid.
        contact_damping: damping of a contact's residual velocity [1/s] (eq. 28).
        contact_press: how far [m] a held unilateral contact is pressed into its surface
            (:mod:`~mc_gym.controllers.control_contact`: soft contacts bear load a little
            inside).
        force_weight: weight of the force regularisation, forces in units of m g.
        regularization: Tikhonov weight on the joint accelerations.
        joint_security: joint-limit damper security distance [rad].
        joint_deceleration: deceleration the joint-limit damper brakes with [rad/s²].
        collisions: collision-avoidance dampers on.
        collision_influence: collision damper influence distance :math:`d_i` [m].
        self_collision_influence: the same between robot bodies (arms move slowly
            near the body: a short one keeps few pairs active).
        collision_security: collision damper security distance :math:`d_s` [m].
        collision_damping: collision damper coefficient ξ [m/s].
        collision_deceleration: deceleration the collision damper brakes with [m/s²].
        collision_refresh: control ticks between two narrow phases (distances carried
            forward with their rates in between).
        support_scale: contact polygons shrunk about their vertex mean by this factor:
            a centre-of-pressure margin (contacts in the simulator are soft).
        friction_scale: the friction coefficient the QP holds each unilateral contact
            by, as a share of its surface's μ: a margin against slipping. At the full μ
            the tilted spiral's stance soles slid (MuJoCo's contact points on their
            cones under the torsion of a swing, README).
        min_normal_force: smallest summed normal force per fixed unilateral contact [N].
        capture_point: in single support, the capture point kept over the sole
            (:mod:`~mc_gym.controllers.capture_point`).
        capture_scale: the polygon it is kept in: the sole shrunk to this, below
            ``support_scale``.
        capture_horizon: its approach to the polygon's edges, distance over speed [s].
    """

    period: PositiveFloat = 0.002
    solver: Annotated[str, OneOf(qp_solvers)] = "daqp"
    friction_form: Annotated[str, OneOf(("H", "V"))] = "H"
    friction_edges: FrictionEdges = 4
    contact_damping: NonNegativeFloat = 20.0
    contact_press: NonNegativeFloat = 0.001
    force_weight: NonNegativeFloat = 1e-3
    regularization: NonNegativeFloat = 1e-6
    joint_security: NonNegativeFloat = CAPABILITIES.joint_security
    joint_deceleration: PositiveFloat = 20.0
    collisions: bool = True
    collision_influence: PositiveFloat = 0.05
    self_collision_influence: PositiveFloat = 0.02
    collision_security: NonNegativeFloat = CAPABILITIES.collision_security
    collision_damping: PositiveFloat = 0.5
    collision_deceleration: PositiveFloat = 10.0
    collision_refresh: PositiveInt = 4
    support_scale: Annotated[float, Bounds(0.0, 1.0, strict=True)] = 0.8
    friction_scale: Annotated[float, Bounds(0.0, 1.0, strict=True)] = 1.0
    min_normal_force: NonNegativeFloat = 0.0
    capture_point: bool = True
    capture_scale: Annotated[float, Bounds(0.0, 1.0, strict=True)] = 0.6
    capture_horizon: PositiveFloat = 0.1

    def __post_init__(self) -> None:
        check_fields(self, TaskConfigError)
        if self.capture_scale > self.support_scale:
            raise TaskConfigError(
                "capture_scale: the capture point's polygon must lie in the force polygon, "
                f"got capture_scale {self.capture_scale} > support_scale {self.support_scale}"
            )
        if (
            not min(self.collision_influence, self.self_collision_influence)
            > (self.collision_security)
            >= 0
        ):
            raise TaskConfigError(
                "collision_security: collision dampers need influence > security >= 0, got "
                f"{self.collision_influence} and {self.collision_security}"
            )
