"""Contact force regularisation: spread the load, keep forces small."""

from __future__ import annotations

import numpy as np

from mc_gym.controllers.control_state import Objective
from mc_gym.exceptions import McGymError

__all__ = ["ForceTask"]


class ForceTask:
    r"""The cost :math:`w \|f\|^2` on the stacked world-frame vertex forces, in units
    of the robot's weight :math:`m g` (so ``weight`` does not depend on the robot):
    among the force distributions that realise the motion, the most even one.

    Args:
        weight: :math:`w`.
    """

    def __init__(self, weight: float = 1e-3) -> None:
        if not weight > 0:
            raise McGymError(f"force task weight must be positive, got {weight}")
        self.weight = float(weight)

    def objective(self, force_map: np.ndarray, robot_weight: float) -> Objective:
        r"""Cost over the force variables z with :math:`f = T z` (``force_map`` T)."""
        scale = self.weight / robot_weight**2
        return Objective(2.0 * scale * force_map.T @ force_map, np.zeros(force_map.shape[1]))
