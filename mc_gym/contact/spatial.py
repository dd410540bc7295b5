"""Cross-product matrices, shared by the wrench and Jacobian computations."""

from __future__ import annotations

import numpy as np

__all__ = ["skew", "skew_matrices"]


def skew(v: np.ndarray) -> np.ndarray:
    """Cross-product matrix: ``skew(a) @ b == np.cross(a, b)``."""
    return np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])


def skew_matrices(vectors: np.ndarray) -> np.ndarray:
    """Cross-product matrices (N, 3, 3) of the rows of ``vectors`` (N, 3)."""
    x, y, z = np.asarray(vectors, dtype=float).T
    zero = np.zeros_like(x)
    return np.stack([[zero, -z, y], [z, zero, -x], [-y, x, zero]]).transpose(2, 0, 1)
