"""Which way a placed posture faces: the heading of a start placement and of a guide path."""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

__all__ = ["base_heading"]


def base_heading(rotation: ArrayLike) -> float:
    r"""World yaw [rad] a base orientation faces.

    The horizontal direction of the base's forward axis :math:`x_b` plus its up axis
    :math:`z_b`:

    .. math::

        \psi = \operatorname{atan2}\big((x_b + z_b)_y, (x_b + z_b)_x\big).

    Standing, :math:`z_b` is vertical and this is the yaw of :math:`x_b`; pitched
    forward past 90° (G1 on all fours: 104°), :math:`x_b` points down and back while
    :math:`z_b` points ahead, so the crawl direction, not its reverse, is the heading
    (for any pitch in (-45°, 135°) about the base's own lateral axis).
    """
    R = np.asarray(rotation, dtype=float)
    forward = R[:, 0] + R[:, 2]
    return float(np.arctan2(forward[1], forward[0]))
