r"""The QP of one SQP iteration of the multiple-shooting MPC (§5.2, eq. 40-43).

Variables :math:`z = (x(0), \dots, x(N), u(0), \dots, u(N-1))`: knot states
:math:`x = (p_G, \dot p_G, L_G)` and wrench variables in units of the weight. The cost
(eq. 40) is a constant quadratic; eq. 41 is linearised around the iterate in absolute
variables, so that the QP's solution is the next iterate (a full step).
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp

from mc_gym.contact import GRAVITY
from mc_gym.controllers.mpc.mpc_config import MpcConfig

__all__ = ["dynamics_rows", "shooting_cost"]


def shooting_cost(
    steps: np.ndarray, W: list[np.ndarray], u_off: np.ndarray, config: MpcConfig, mass: float
) -> tuple[sp.csc_matrix, np.ndarray]:
    """Eq. 40 as :math:`\\tfrac12 z^\\top H z + g^\\top z` (constant over SQP iterations).

    Args:
        steps: (N,) interval lengths [s].
        W: per interval, the (6, n_u) map from its wrench variables to the resultant.
        u_off: (N + 1,) first wrench variable of each interval; ``u_off[-1]`` is the size.
        config: the weights.
        mass: m [kg].
    """
    cfg, m, h, n, n_var = config, mass, steps, len(steps), int(u_off[-1])
    diag = np.zeros(9 * (n + 1))
    state_w = np.concatenate(
        [np.zeros(3), np.full(3, cfg.vel_weight), np.full(3, cfg.momentum_weight / m**2)]
    )
    for k in range(n):
        diag[9 * (k + 1) : 9 * (k + 2)] = 2.0 * h[k] * state_w
    blocks = [sp.diags(diag)]
    g = np.zeros(n_var)
    for k in range(n):
        WF = W[k][:3] / m  # acceleration a = WF u + g
        size = W[k].shape[1]
        block = 2.0 * h[k] * (cfg.acc_weight * WF.T @ WF + cfg.wrench_weight * np.eye(size))
        blocks.append(sp.csc_matrix(block))
        g[u_off[k] : u_off[k + 1]] = 2.0 * h[k] * cfg.acc_weight * WF.T @ GRAVITY
    # tiny proximal weight on positions keeps H positive definite
    H = sp.block_diag(blocks, format="csc") + 1e-9 * sp.identity(n_var, format="csc")
    return H.tocsc(), g


def dynamics_rows(
    X: np.ndarray,
    R: np.ndarray,
    flow: np.ndarray,
    Jx: np.ndarray,
    Jr: np.ndarray,
    W: list[np.ndarray],
    u_off: np.ndarray,
    n_var: int,
    x_init: np.ndarray,
    x_goal: np.ndarray,
) -> tuple[sp.csc_matrix, np.ndarray]:
    r"""Eq. 41 linearised, in absolute variables, plus :math:`x(0)` and eq. 43.

    :math:`x_{k+1} - J_x x_k - J_r W_k u_k = \Phi(\bar x_k, \bar r_k) - J_x \bar x_k - J_r \bar r_k`.
    """
    n = len(X) - 1
    eye9 = np.eye(9)
    b = [x_init]
    row_list = []
    for k in range(n):
        Ju = Jr[k] @ W[k]
        r_idx = np.repeat(np.arange(9), 9 + 9 + Ju.shape[1])
        c_idx = np.concatenate(
            [
                np.concatenate(
                    [
                        9 * k + np.arange(9),
                        9 * (k + 1) + np.arange(9),
                        u_off[k] + np.arange(Ju.shape[1]),
                    ]
                )
            ]
            * 9
        )
        v = np.hstack([-Jx[k], eye9, -Ju]).ravel()
        row_list.append((9 * (k + 1) + r_idx, c_idx, v))
        b.append(flow[k] - Jx[k] @ X[k] - Jr[k] @ R[k])
    r_all = np.concatenate(
        [np.arange(9)] + [r for r, _, _ in row_list] + [9 * (n + 1) + np.arange(9)]
    )
    c_all = np.concatenate([np.arange(9)] + [c for _, c, _ in row_list] + [9 * n + np.arange(9)])
    v_all = np.concatenate([np.ones(9)] + [v for _, _, v in row_list] + [np.ones(9)])
    b.append(x_goal)
    A = sp.csc_matrix((v_all, (r_all, c_all)), shape=(9 * (n + 2), n_var))
    return A, np.concatenate(b)
