"""Tasks of the weighted whole-body QP (eq. 26), one per file."""

from mc_gym.controllers.tasks.angular_momentum_task import AngularMomentumTask
from mc_gym.controllers.tasks.body_task import BodyTask
from mc_gym.controllers.tasks.com_task import ComTask
from mc_gym.controllers.tasks.force_task import ForceTask
from mc_gym.controllers.tasks.posture_task import PostureTask
from mc_gym.controllers.tasks.task import Task, TaskRows

__all__ = [
    "AngularMomentumTask",
    "BodyTask",
    "ComTask",
    "ForceTask",
    "PostureTask",
    "Task",
    "TaskRows",
]
