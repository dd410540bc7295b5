"""Contact force regularisation: spread the load, keep forces small."""

from __future__ import annotations

import numpy as np

from mc_gym.controllers.control_state import Objective
from mc_gym.exceptions import McGymError

__all__ = ["ForceTask"]


class ForceTask:
    r"""The cost :math:`w \sum_i \kappa_i \|f_i\|^2` on the world-frame vertex forces, in
    units of the robot's weight :math:`m g` (so ``weight`` does not depend on the
    robot): among the force distributions that realise the motion, the most even
    one, with the grasps (:math:`\kappa_i` = ``grasp_factor``) loaded only as much as
    they must be — a gripper's wrist is the weakest joint of a limb.

    Args:
        weight: :math:`w`.
        grasp_factor: :math:`\kappa` of the vertices of bilateral contacts (1 for others).
    """

    def __init__(self, weight: float = 1e-3, grasp_factor: float = 20.0) -> None:
        if not (weight > 0 and grasp_factor > 0):
            raise McGymError(
                f"force task weight and grasp factor must be positive, got {weight}, {grasp_factor}"
            )
        self.weight, self.grasp_factor = float(weight), float(grasp_factor)

    def objective(
        self, force_map: np.ndarray, robot_weight: float, grasp_rows: np.ndarray
    ) -> Objective:
        r"""Cost over the force variables z with :math:`f = T z` (``force_map`` T);
        ``grasp_rows`` marks the rows of f that belong to bilateral contacts."""
        kappa = np.where(grasp_rows, self.grasp_factor, 1.0)
        scale = self.weight / robot_weight**2
        H = 2.0 * scale * force_map.T @ (kappa[:, None] * force_map)
        return Objective(H, np.zeros(force_map.shape[1]))
