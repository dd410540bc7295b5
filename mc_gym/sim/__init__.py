"""MuJoCo model assembly (robot + scene), torque stepping and headless rendering."""

from mc_gym.sim.mujoco_sim import MujocoSim
from mc_gym.sim.video_writer import VideoWriter

__all__ = ["MujocoSim", "VideoWriter"]
