"""Centre-of-mass position task."""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from mc_gym.controllers.control_state import ControlState
from mc_gym.controllers.tasks.task import Task, TaskRows

__all__ = ["ComTask"]


class ComTask(Task):
    r"""COM at a target: :math:`e = c(q) - c^*`, :math:`J = J_{com}`, drift
    :math:`\ddot c|_{\ddot q = 0}`.

    Args:
        target: :math:`c^*` [m].
        weight: task weight. Balance comes first: a swinging body's task (weight 300,
            stiffness 200) asks for accelerations some 20 times the COM task's, so at
            weight 1 000 the QP traded the COM for the swing, and a hand reaching up
            tipped G1 over its heels (car ingress, step 1); at 10⁴ it does not.
        stiffness: task stiffness [1/s²].
    """

    def __init__(self, target: ArrayLike, weight: float = 1e4, stiffness: float = 50.0) -> None:
        super().__init__(weight, stiffness)
        self.target = np.asarray(target, dtype=float).copy()

    def rows(self, state: ControlState) -> TaskRows:
        data = state.data
        J = data.Jcom
        return TaskRows(J, state.com_drift, data.com[0] - self.target, J @ state.v)
