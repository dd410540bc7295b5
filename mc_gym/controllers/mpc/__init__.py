"""Centroidal model-predictive control (chapter §5): linearized, linearized centroidal, nonlinear."""

from mc_gym.controllers.mpc.com_polytope import ComPolytope
from mc_gym.controllers.mpc.linearized_centroidal_mpc import LinearizedCentroidalMPC
from mc_gym.controllers.mpc.linearized_mpc import LinearizedMPC
from mc_gym.controllers.mpc.mpc_config import MpcConfig
from mc_gym.controllers.mpc.mpc_horizon import MpcHorizon
from mc_gym.controllers.mpc.mpc_solution import MpcSolution
from mc_gym.controllers.mpc.nonlinear_centroidal_mpc import NonlinearCentroidalMPC

__all__ = [
    "ComPolytope",
    "LinearizedCentroidalMPC",
    "LinearizedMPC",
    "MpcConfig",
    "MpcHorizon",
    "MpcSolution",
    "NonlinearCentroidalMPC",
]
