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
period (the QP stays feasible). Each joint's rows bound its own acceleration only, so
they are bounds of the QP's box, :math:`\ddot q_{\min} \leq \ddot q \leq \ddot q_{\max}`,
with the allowed speed :math:`s = \min(\dot q_{\max}, \max(\sqrt{2 a (d - d_s)^+},\
\dot q_{\to} - a \bar t))` towards each limit (:math:`\dot q_{\to}` the approach speed):

.. math::

    \ddot q_{\min} = -(s_{\min} + \dot q) / \bar t, \qquad
    \ddot q_{\max} = (s_{\max} - \dot q) / \bar t,

never empty (:math:`s \geq 0`).
"""

from __future__ import annotations

import numpy as np

from mc_gym.controllers.control_state import ControlState

__all__ = ["joint_limit_bounds"]


def joint_limit_bounds(
    state: ControlState, period: float, security: float = 0.01, deceleration: float = 20.0
) -> tuple[np.ndarray, np.ndarray]:
    """Bounds (lower, upper) on the actuated joints' accelerations [rad/s²]: braking
    dampers at the position limits, and the velocity limits.

    Args:
        state: robot state.
        period: :math:`\\bar t` [s].
        security: :math:`d_s` [rad].
        deceleration: :math:`a` [rad/s²].
    """
    model, q, v = state.robot.model, state.q[7:], state.v[6:]
    speed = model.velocityLimit[6:]

    def allowed(distance: np.ndarray, approach: np.ndarray) -> np.ndarray:
        braking = np.sqrt(2.0 * deceleration * np.maximum(distance - security, 0.0))
        # Faster than allowed already (the simulator is not the model): brake at a.
        return np.minimum(speed, np.maximum(braking, approach - deceleration * period))

    lower = -(allowed(q - model.lowerPositionLimit[7:], -v) + v) / period
    upper = (allowed(model.upperPositionLimit[7:] - q, v) - v) / period
    return lower, upper
