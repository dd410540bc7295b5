"""Argument checks shared by the contact layer: each raises an error naming the field."""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike

from mc_gym.exceptions import InvalidPatchError

if TYPE_CHECKING:
    from mc_gym.contact.contact_patch import ContactPatch


def unit_normal(normal: ArrayLike, field: str = "normal") -> np.ndarray:
    """The normal scaled to unit length; it must be a finite non-zero (3,) vector."""
    n = np.asarray(normal, dtype=float)
    if n.shape != (3,):
        raise InvalidPatchError(f"{field} must have shape (3,), got {n.shape}")
    if not np.all(np.isfinite(n)):
        raise InvalidPatchError(f"{field} must be finite, got {n}")
    norm = float(np.linalg.norm(n))
    if norm < 1e-9:
        raise InvalidPatchError(f"{field} must be a non-zero vector, got {n}")
    return n / norm


def positive(value: float, field: str) -> float:
    """A positive finite float."""
    number = float(value)
    if not np.isfinite(number) or number <= 0.0:
        raise InvalidPatchError(f"{field} must be positive and finite, got {value}")
    return number


def edge_count(edges: int) -> int:
    """Number of sides of a friction polygon: an integer >= 3."""
    if int(edges) != edges or edges < 3:
        raise InvalidPatchError(f"edges must be an integer >= 3, got {edges}")
    return int(edges)


def point(value: ArrayLike, field: str = "point") -> np.ndarray:
    """A finite (3,) position."""
    p = np.asarray(value, dtype=float)
    if p.shape != (3,) or not np.all(np.isfinite(p)):
        raise InvalidPatchError(f"{field} must be a finite (3,) vector, got {p}")
    return p


def patch_list(patches: Sequence[ContactPatch]) -> list[ContactPatch]:
    """A non-empty list of ContactPatch."""
    from mc_gym.contact.contact_patch import ContactPatch

    checked = list(patches)
    if not checked:
        raise InvalidPatchError("patches must hold at least one ContactPatch, got none")
    for index, patch in enumerate(checked):
        if not isinstance(patch, ContactPatch):
            raise InvalidPatchError(
                f"patches[{index}] must be a ContactPatch, got {type(patch).__name__}"
            )
    return checked
