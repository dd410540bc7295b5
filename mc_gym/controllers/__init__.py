"""Whole-body QP controller (§4.2), contact finite-state machine (§4.1), centroidal MPC (§5)."""

__all__: list[str] = []
