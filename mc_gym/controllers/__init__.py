"""Whole-body QP controller (§4.2), contact finite-state machine (§4.1), centroidal MPC (§5)."""

from mc_gym.controllers.contact_fsm import ContactFSM
from mc_gym.controllers.control_contact import ControlContact
from mc_gym.controllers.control_state import ControlState
from mc_gym.controllers.controller_config import ControllerConfig
from mc_gym.controllers.execute import ExecutionResult, execute_plan
from mc_gym.controllers.fsm_config import FSMConfig
from mc_gym.controllers.mpc import (
    LinearizedCentroidalMPC,
    LinearizedMPC,
    MpcConfig,
    MpcSolution,
    NonlinearCentroidalMPC,
)
from mc_gym.controllers.whole_body_controller import ControlOutput, WholeBodyController

__all__ = [
    "ContactFSM",
    "ControlContact",
    "ControlOutput",
    "ControlState",
    "ControllerConfig",
    "ExecutionResult",
    "FSMConfig",
    "LinearizedCentroidalMPC",
    "LinearizedMPC",
    "MpcConfig",
    "MpcSolution",
    "NonlinearCentroidalMPC",
    "WholeBodyController",
    "execute_plan",
]
