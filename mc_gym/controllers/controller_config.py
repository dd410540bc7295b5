"""Settings of the whole-body QP controller (§4.2)."""

from __future__ import annotations

from dataclasses import dataclass

from mc_gym.exceptions import McGymError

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
        min_normal_force: smallest summed normal force per fixed unilateral contact [N].
    """

    period: float = 0.002
    solver: str = "daqp"
    friction_form: str = "H"
    friction_edges: int = 4
    contact_damping: float = 20.0
    contact_press: float = 0.001
    force_weight: float = 1e-3
    regularization: float = 1e-6
    joint_security: float = 0.01
    joint_deceleration: float = 20.0
    collisions: bool = True
    collision_influence: float = 0.05
    self_collision_influence: float = 0.02
    collision_security: float = 0.005
    collision_damping: float = 0.5
    collision_deceleration: float = 10.0
    collision_refresh: int = 4
    support_scale: float = 0.8
    min_normal_force: float = 0.0

    def __post_init__(self) -> None:
        if self.friction_form not in ("H", "V"):
            raise McGymError(f"friction_form must be 'H' or 'V', got {self.friction_form!r}")
        if not self.period > 0:
            raise McGymError(f"period must be positive, got {self.period}")
        if (
            not min(self.collision_influence, self.self_collision_influence)
            > (self.collision_security)
            >= 0
        ):
            raise McGymError(
                "collision dampers need influence > security >= 0, got "
                f"{self.collision_influence} and {self.collision_security}"
            )
