r"""Joint position and velocity limits as velocity dampers (§4.2.1, last paragraph).

For a joint at distance :math:`d = q - q_{\min}` from its limit, inside the influence
distance :math:`d_i`, the velocity one control period :math:`\bar t` ahead may not
approach the limit faster than the damper allows:

.. math::

    \dot q + \bar t \ddot q \geq -\xi \frac{d - d_s}{d_i - d_s},

the same at the upper limit (the ratio floored at 0: a joint pushed past :math:`d_s`
stops there); and :math:`|\dot q + \bar t \ddot q| \leq \dot q_{\max}`.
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
    state: ControlState,
    period: float,
    influence: float = 0.1,
    security: float = 0.01,
    damping: float = 1.0,
) -> Constraint:
    """Dampers for the actuated joints near a limit, and velocity limits.

    Args:
        state: robot state.
        period: :math:`\\bar t` [s].
        influence: :math:`d_i` [rad].
        security: :math:`d_s` [rad].
        damping: :math:`\\xi` [rad/s].
    """
    model, q, v = state.robot.model, state.q[7:], state.v[6:]
    n, nv = len(q), state.nv
    lower = q - model.lowerPositionLimit[7:]
    upper = model.upperPositionLimit[7:] - q
    speed = model.velocityLimit[6:]
    G, h = [], []
    eye = np.eye(nv)[6:]
    # Past the security distance a joint may not go further, but is not asked back
    # within one period (unbounded torques): the QP stays feasible where the simulator
    # pushed it.
    gain_lower = np.maximum((lower - security) / (influence - security), 0.0)
    gain_upper = np.maximum((upper - security) / (influence - security), 0.0)
    for k in range(n):
        if lower[k] < influence:  # -(v + t qdd) <= xi (d - ds) / (di - ds)
            G.append(-period * eye[k])
            h.append(v[k] + damping * gain_lower[k])
        if upper[k] < influence:
            G.append(period * eye[k])
            h.append(-v[k] + damping * gain_upper[k])
    rows = np.vstack([period * eye, -period * eye, *([np.array(G)] if G else [])])
    limits = np.concatenate([speed - v, speed + v, np.array(h)])
    return Constraint(rows.reshape(-1, nv), limits)
