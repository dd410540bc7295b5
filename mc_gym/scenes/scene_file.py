"""Field access on a parsed scene file that names the file and the field in every error."""

from __future__ import annotations

from typing import Any

import numpy as np

from mc_gym.exceptions import SceneError

__all__ = ["SceneFileReader"]


class SceneFileReader:
    """Field access that names the file and the field in every error."""

    def __init__(self, source: str) -> None:
        self.source = source

    def error(self, where: str, message: str) -> SceneError:
        return SceneError(f"{self.source}: {where}: {message}")

    def get(self, mapping: Any, key: str, where: str, default: Any = ...) -> Any:
        if not isinstance(mapping, dict):
            raise self.error(where, f"must be a mapping, got {mapping!r}")
        if key not in mapping:
            if default is ...:
                raise self.error(f"{where}.{key}" if where else key, "missing field")
            return default
        return mapping[key]

    def vector(self, value: Any, size: int, where: str) -> np.ndarray:
        array = np.asarray(value, dtype=float) if _is_numeric(value) else None
        if array is None or array.shape != (size,) or not np.all(np.isfinite(array)):
            raise self.error(where, f"must be {size} finite numbers, got {value!r}")
        return array


def _is_numeric(value: Any) -> bool:
    try:
        np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        return False
    return True
