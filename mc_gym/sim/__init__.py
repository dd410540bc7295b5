"""MuJoCo model assembly (robot + scene), torque stepping and headless rendering."""

from mc_gym.sim.mujoco_sim import MujocoSim

__all__ = ["MujocoSim"]
