"""A 3-D viewer of plans and executions in the browser (``mc-gym view``, viser)."""

from mc_gym.viewer.plan_viewer import PlanViewer
from mc_gym.viewer.robot_meshes import VisualMesh, mesh_poses, robot_meshes
from mc_gym.viewer.stance_statics import StanceStatics, stance_statics

__all__ = [
    "PlanViewer",
    "StanceStatics",
    "VisualMesh",
    "mesh_poses",
    "robot_meshes",
    "stance_statics",
]
