"""Robot models (pinocchio, from example-robot-data) and their contact surfaces."""

from mc_gym.robots.robot import ROBOT_SURFACE_NAMES, Robot, list_robots, load_robot
from mc_gym.robots.robot_surface import RobotSurface

__all__ = ["ROBOT_SURFACE_NAMES", "Robot", "RobotSurface", "list_robots", "load_robot"]
