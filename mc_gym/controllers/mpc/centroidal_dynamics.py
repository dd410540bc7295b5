r"""Newton-Euler centroidal dynamics and their RK4 flow with Jacobians (§5.1-5.2, eq. 15, 35).

State :math:`x = (p_G, \dot p_G, L_G)`, input the resultant contact wrench at the
world origin :math:`r = (F, T)`, :math:`T = \sum_i p_{C_i} \times f_i + \tau_i`. With the
torque moved to the COM, :math:`\tau_G = T - p_G \times F`, eq. 15 reads

.. math::

    \dot p_G = \dot p_G, \qquad \ddot p_G = F / m + g, \qquad
    \dot L_G = T - p_G \times F,

bilinear in :math:`(p_G, F)`: the cross product that makes §5.2 nonlinear. The
flow over one shooting interval is integrated by RK4 with ``substeps`` steps (the
finer forward integrator of §5.2), and differentiated through its stages for SQP.
"""

from __future__ import annotations

import numpy as np

from mc_gym.contact import GRAVITY
from mc_gym.contact.spatial import skew_matrices

__all__ = ["centroidal_flow", "centroidal_rate"]


def centroidal_rate(x: np.ndarray, r: np.ndarray, mass: float) -> np.ndarray:
    """:math:`\\dot x` for states (N, 9) and resultant wrenches (N, 6)."""
    p, v = x[:, :3], x[:, 3:6]
    F, T = r[:, :3], r[:, 3:]
    return np.hstack([v, F / mass + GRAVITY, T - np.cross(p, F)])


def centroidal_flow(
    x: np.ndarray, r: np.ndarray, steps: np.ndarray, mass: float, substeps: int
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    r"""RK4 flow :math:`x(k+1) = \Phi(x(k), r(k))` of every interval, with its Jacobians.

    Args:
        x: (N, 9) states at the start of the intervals.
        r: (N, 6) resultant wrenches (F, T), held over each interval [N, N m].
        steps: (N,) interval lengths [s].
        mass: m [kg].
        substeps: RK4 steps per interval.

    Returns:
        (N, 9) end states, (N, 9, 9) :math:`\partial \Phi / \partial x`,
        (N, 9, 6) :math:`\partial \Phi / \partial r`.
    """
    n = len(x)
    # df/dx = A(r), constant in x; df/dr = B(x), which depends on p only.
    A = np.zeros((n, 9, 9))
    A[:, 0:3, 3:6] = np.eye(3)
    A[:, 6:9, 0:3] = skew_matrices(r[:, :3])
    B_const = np.zeros((n, 9, 6))
    B_const[:, 3:6, 0:3] = np.eye(3) / mass
    B_const[:, 6:9, 3:6] = np.eye(3)

    def b_of(y: np.ndarray) -> np.ndarray:
        B = B_const.copy()
        B[:, 6:9, 0:3] = -skew_matrices(y[:, :3])
        return B

    dt = (steps / substeps)[:, None]
    dt3 = dt[:, :, None]
    state = x.copy()
    Jx = np.broadcast_to(np.eye(9), (n, 9, 9)).copy()
    Jr = np.zeros((n, 9, 6))
    for _ in range(substeps):
        k_prev = np.zeros_like(state)
        dk_dx = np.zeros((n, 9, 9))
        dk_dr = np.zeros((n, 9, 6))
        total, total_dx, total_dr = np.zeros_like(state), np.zeros_like(Jx), np.zeros_like(Jr)
        for c, w in ((0.0, 1.0), (0.5, 2.0), (0.5, 2.0), (1.0, 1.0)):
            y = state + c * dt * k_prev
            dy_dx = Jx + c * dt3 * dk_dx
            dy_dr = Jr + c * dt3 * dk_dr
            k_prev = centroidal_rate(y, r, mass)
            dk_dx = A @ dy_dx
            dk_dr = A @ dy_dr + b_of(y)
            total += w * k_prev
            total_dx += w * dk_dx
            total_dr += w * dk_dr
        state = state + dt / 6.0 * total
        Jx = Jx + dt3 / 6.0 * total_dx
        Jr = Jr + dt3 / 6.0 * total_dr
    return state, Jx, Jr
