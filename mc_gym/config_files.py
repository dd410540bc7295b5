"""Where the configuration files are: the copy a wheel installs in the package
(``mc_gym/configs``: CMakeLists.txt installs ``configs/`` there), else ``configs/`` of
the source checkout the package runs from (an editable install: its edits count)."""

from __future__ import annotations

from pathlib import Path

__all__ = ["config_dir"]

_PACKAGE = Path(__file__).resolve().parent


def config_dir(kind: str) -> Path:
    """The directory of one kind of configuration file (``scenes``, ``robots``,
    ``agents``)."""
    installed = _PACKAGE / "configs" / kind
    return installed if installed.is_dir() else _PACKAGE.parent / "configs" / kind
