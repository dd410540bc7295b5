"""Cross products and their matrices, shared by the wrench and Jacobian computations."""

from __future__ import annotations

import numpy as np

__all__ = ["cross_rows", "skew", "skew_matrices"]


def skew(v: np.ndarray) -> np.ndarray:
    """Cross-product matrix: ``skew(a) @ b == np.cross(a, b)``."""
    return np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])


def skew_matrices(vectors: np.ndarray) -> np.ndarray:
    """Cross-product matrices (N, 3, 3) of the rows of ``vectors`` (N, 3)."""
    x, y, z = np.asarray(vectors, dtype=float).T
    zero = np.zeros_like(x)
    return np.stack([[zero, -z, y], [z, zero, -x], [-y, x, zero]]).transpose(2, 0, 1)


def cross_rows(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Row-wise cross products of (K, 3) arrays (``np.cross``'s axis handling costs more
    than the arithmetic on a few rows)."""
    return np.column_stack(
        [
            a[:, 1] * b[:, 2] - a[:, 2] * b[:, 1],
            a[:, 2] * b[:, 0] - a[:, 0] * b[:, 2],
            a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0],
        ]
    )
