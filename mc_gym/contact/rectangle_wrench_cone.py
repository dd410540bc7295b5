r"""Contact wrench cone of a rectangular patch in closed form (Prop. 3 and 4).

The patch has center O, half-length X along its :math:`t` axis and half-width Y
along :math:`b`; forces act at the four corners, each in the pyramid
:math:`|f_x|, |f_y| \leq \mu f_z` (Prop. 2 with the friction of eq. 6). Its
resultant wrench :math:`w_O = (f, \tau_O)`, in the patch frame, is feasible if and
only if (eq. 6-9)

.. math::

    |f_x|, |f_y| \leq \mu f_z, \quad |\tau_{O,x}| \leq Y f_z, \quad
    |\tau_{O,y}| \leq X f_z, \quad \tau_{\min} \leq \tau_{O,z} \leq \tau_{\max},

    \tau_{\min} = -\mu (X + Y) f_z + |Y f_x - \mu \tau_{O,x}| + |X f_y - \mu \tau_{O,y}|,

    \tau_{\max} = +\mu (X + Y) f_z - |Y f_x + \mu \tau_{O,x}| - |X f_y + \mu \tau_{O,y}|.

At the center of pressure :math:`C = (x_C, y_C) = (-\tau_{O,y}, \tau_{O,x}) / f_z` the
yaw condition becomes (Prop. 4, eq. 10-12; derived from eq. 9 with
:math:`|a - b| + |a + b| = 2 \max(|a|, |b|)`)

.. math::

    |\tau_{C,z} - \tau_{\text{safe}}| \leq \mu \, d_{\text{vert}} f_z
    - \max(0, Y |f_x| - \mu |y_C| f_z) - \max(0, X |f_y| - \mu |x_C| f_z),

with :math:`d_{\text{vert}} = (X - |x_C|) + (Y - |y_C|)` the (Manhattan) distance from
C to its nearest vertex V and, when friction is small next to the COP offset
(:math:`Y |f_x| \leq \mu |y_C| f_z` and :math:`X |f_y| \leq \mu |x_C| f_z`, where the
two max terms vanish and eq. 12 holds as printed),
:math:`\tau_{\text{safe}} = (\overrightarrow{CV} \times f)_z`, the yaw moment of the
resultant force applied at the nearest vertex. In general
:math:`\tau_{\text{safe}}` is the midpoint of the interval of eq. 9 moved to C.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numpy.typing import ArrayLike

from mc_gym.contact.validation import positive
from mc_gym.exceptions import InvalidPatchError

__all__ = [
    "CopStability",
    "cop_stability",
    "rectangle_wrench_cone",
    "yaw_torque_bounds",
]


def _check_wrench(wrench: ArrayLike) -> np.ndarray:
    w = np.asarray(wrench, dtype=float)
    if w.shape != (6,) or not np.all(np.isfinite(w)):
        raise InvalidPatchError(f"wrench must be a finite (6,) vector [f; tau_O], got {w}")
    return w


def rectangle_wrench_cone(half_length: float, half_width: float, mu: float) -> np.ndarray:
    """H-representation of the rectangular contact wrench cone (Prop. 3).

    Args:
        half_length: X [m].
        half_width: Y [m].
        mu: friction coefficient of eq. 6.

    Returns:
        (16, 6) matrix A with ``A @ [f; tau_O] <= 0`` exactly on the feasible
        wrenches, expressed in the patch frame at its center O: four rows of eq. 6,
        two of eq. 7, two of eq. 8 and eight for the two absolute values of each
        yaw bound of eq. 9.
    """
    X, Y = positive(half_length, "half_length"), positive(half_width, "half_width")
    mu = positive(mu, "mu")
    rows = [
        [+1, 0, -mu, 0, 0, 0],  # eq. 6
        [-1, 0, -mu, 0, 0, 0],
        [0, +1, -mu, 0, 0, 0],
        [0, -1, -mu, 0, 0, 0],
        [0, 0, -Y, +1, 0, 0],  # eq. 7
        [0, 0, -Y, -1, 0, 0],
        [0, 0, -X, 0, +1, 0],  # eq. 8
        [0, 0, -X, 0, -1, 0],
    ]
    for sx in (+1, -1):
        for sy in (+1, -1):
            # tau_min <= tau_z:  sx (Y fx - mu tx) + sy (X fy - mu ty) - mu (X + Y) fz - tz <= 0
            rows.append([sx * Y, sy * X, -mu * (X + Y), -sx * mu, -sy * mu, -1])
            # tau_z <= tau_max:  sx (Y fx + mu tx) + sy (X fy + mu ty) - mu (X + Y) fz + tz <= 0
            rows.append([sx * Y, sy * X, -mu * (X + Y), +sx * mu, +sy * mu, +1])
    return np.array(rows, dtype=float)


def yaw_torque_bounds(
    half_length: float, half_width: float, mu: float, wrench: ArrayLike
) -> tuple[float, float]:
    r"""Yaw-torque bounds :math:`(\tau_{O,z}^{\min}, \tau_{O,z}^{\max})` of eq. 9 [N m].

    Args:
        half_length: X [m].
        half_width: Y [m].
        mu: friction coefficient.
        wrench: :math:`[f; \tau_O]` in the patch frame (only f and the tilting torques
            are used).
    """
    X, Y = positive(half_length, "half_length"), positive(half_width, "half_width")
    mu = positive(mu, "mu")
    fx, fy, fz, tx, ty, _ = _check_wrench(wrench)
    tau_min = -mu * (X + Y) * fz + abs(Y * fx - mu * tx) + abs(X * fy - mu * ty)
    tau_max = +mu * (X + Y) * fz - abs(Y * fx + mu * tx) - abs(X * fy + mu * ty)
    return float(tau_min), float(tau_max)


class CopStability(NamedTuple):
    r"""Contact stability of a rectangular patch read at its center of pressure (Prop. 4).

    Attributes:
        cop: (x_C, y_C) in the patch frame [m].
        tau_z: yaw moment at the COP :math:`\tau_{C,z}` [N m].
        tau_safe: the safe yaw moment of eq. 12 [N m].
        d_vert: Manhattan distance from the COP to its nearest vertex [m].
        yaw_margin: half-width of the admissible yaw interval around ``tau_safe``
            [N m] (negative when none exists).
        stable: eq. 10, 11 and 12 all hold.
    """

    cop: np.ndarray
    tau_z: float
    tau_safe: float
    d_vert: float
    yaw_margin: float
    stable: bool


def cop_stability(
    half_length: float, half_width: float, mu: float, wrench: ArrayLike, tol: float = 1e-9
) -> CopStability:
    r"""Evaluate Prop. 4 for a wrench :math:`[f; \tau_O]` given in the patch frame.

    Args:
        half_length: X [m].
        half_width: Y [m].
        mu: friction coefficient.
        wrench: resultant wrench at the patch center, patch frame [N, N m].
        tol: slack [N, N m] on every inequality.

    Returns:
        The COP decomposition; ``stable`` is False when :math:`f_z \leq 0` (no COP),
        except for the zero wrench.
    """
    X, Y = positive(half_length, "half_length"), positive(half_width, "half_width")
    mu = positive(mu, "mu")
    w = _check_wrench(wrench)
    fx, fy, fz, tx, ty, tz = w
    if fz <= tol:
        nan = float("nan")
        return CopStability(np.full(2, nan), nan, nan, nan, nan, bool(np.all(np.abs(w) <= tol)))
    x_c, y_c = -ty / fz, tx / fz
    tau_z = tz - (x_c * fy - y_c * fx)  # tau_C = tau_O - OC x f
    tau_min, tau_max = yaw_torque_bounds(X, Y, mu, w)
    shift = x_c * fy - y_c * fx
    tau_safe = 0.5 * (tau_min + tau_max) - shift
    d_vert = (X - abs(x_c)) + (Y - abs(y_c))
    yaw_margin = (
        mu * d_vert * fz
        - max(0.0, Y * abs(fx) - mu * abs(y_c) * fz)
        - max(0.0, X * abs(fy) - mu * abs(x_c) * fz)
    )
    stable = (
        abs(fx) <= mu * fz + tol  # eq. 10
        and abs(fy) <= mu * fz + tol
        and abs(x_c) * fz <= X * fz + tol  # eq. 11
        and abs(y_c) * fz <= Y * fz + tol
        and abs(tau_z - tau_safe) <= yaw_margin + tol  # eq. 12
    )
    return CopStability(np.array([x_c, y_c]), tau_z, tau_safe, d_vert, yaw_margin, bool(stable))
