r"""Joint position and velocity limits as velocity dampers (§4.2.1, last paragraph).

The chapter's linear damper :math:`\dot q \geq -\xi (d - d_s)/(d_i - d_s)` asks a joint
that enters the influence zone fast to brake within one control period, which no
torque can do. This damper bounds the approach speed by the speed from which the
joint can still stop before :math:`d_s` at a deceleration :math:`a` — the braking
law, which stays feasible from one period to the next — one period ahead:

.. math::

    \dot q + \bar t \ddot q \geq -\sqrt{2 a \max(d - d_s, 0)}, \qquad d = q - q_{\min},

the same at the upper limit; and :math:`|\dot q + \bar t \ddot q| \leq \dot q_{\max}`.
A joint pushed past :math:`d_s` may not go further, but is not asked back at once, and
one approaching faster than allowed is asked to brake at :math:`a`, not within one
period (the QP stays feasible).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from mc_gym.controllers.control_state import ControlState

__all__ = ["Constraint", "joint_limit_rows"]


class Constraint(NamedTuple):
    r"""Linear inequalities :math:`G x \leq h` on the joint accelerations."""

    G: np.ndarray
    h: np.ndarray


def joint_limit_rows(
    state: ControlState, period: float, security: float = 0.01, deceleration: float = 20.0
) -> Constraint:
    """Braking dampers for the actuated joints near a limit, and velocity limits.

    Args:
        state: robot state.
        period: :math:`\\bar t` [s].
        security: :math:`d_s` [rad].
        deceleration: :math:`a` [rad/s²].
    """
    model, q, v = state.robot.model, state.q[7:], state.v[6:]
    nv = state.nv
    speed = model.velocityLimit[6:]
    eye = np.eye(nv)[6:]
    rows, limits = [period * eye, -period * eye], [speed - v, speed + v]
    for sign, distance in (
        (-1.0, q - model.lowerPositionLimit[7:]),
        (1.0, model.upperPositionLimit[7:] - q),
    ):
        allowed = np.sqrt(2.0 * deceleration * np.maximum(distance - security, 0.0))
        near = np.flatnonzero(allowed < speed)  # elsewhere the velocity limit binds first
        approach = sign * v[near]  # speed towards the limit
        # Faster than allowed already (the simulator is not the model): brake at a.
        bound = np.maximum(allowed[near], approach - deceleration * period)
        # lower: -(v + t qdd) <= bound;  upper: v + t qdd <= bound
        rows.append(sign * period * eye[near])
        limits.append(bound - approach)
    return Constraint(np.vstack(rows), np.concatenate(limits))
