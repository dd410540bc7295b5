"""Robot models (pinocchio, from example-robot-data) and their contact surfaces."""

from mc_gym.robots.capabilities import CAPABILITIES, Capabilities
from mc_gym.robots.robot import ROBOT_SURFACE_NAMES, Robot, list_robots, load_robot
from mc_gym.robots.robot_surface import RobotSurface

__all__ = [
    "CAPABILITIES",
    "ROBOT_SURFACE_NAMES",
    "Capabilities",
    "Robot",
    "RobotSurface",
    "list_robots",
    "load_robot",
]
