r"""Minimum-jerk interpolation, the reference profile of the FSM's tasks.

.. math::

    s(\theta) = 10\theta^3 - 15\theta^4 + 6\theta^5, \quad \theta = t / T \in [0, 1],

with zero velocity and acceleration at both ends.
"""

from __future__ import annotations

import numpy as np

__all__ = ["min_jerk"]


def min_jerk(t: float, duration: float) -> tuple[float, float, float]:
    """(s, ds/dt, d²s/dt²) at time t of a profile from 0 to 1 over ``duration`` [s]."""
    theta = float(np.clip(t / duration, 0.0, 1.0))
    s = theta**3 * (10 - 15 * theta + 6 * theta**2)
    if theta >= 1.0:
        return 1.0, 0.0, 0.0
    ds = 30 * theta**2 * (1 - theta) ** 2 / duration
    dds = 60 * theta * (1 - theta) * (1 - 2 * theta) / duration**2
    return s, ds, dds
