"""Top views of contact patches and stability regions (matplotlib, imported lazily)."""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike

from mc_gym.contact.contact_patch import ContactPatch

if TYPE_CHECKING:
    from matplotlib.axes import Axes

__all__ = ["plot_patches", "plot_polygon"]


def _axes(ax: Axes | None) -> Axes:
    if ax is not None:
        return ax
    import matplotlib.pyplot as plt

    return plt.gca()


def plot_patches(patches: Sequence[ContactPatch], ax: Axes | None = None, **style: Any) -> Axes:
    """Draw patches seen from above (x, y), with their normals' horizontal parts.

    Args:
        patches: contact patches.
        ax: axes to draw on (the current axes by default).
        style: matplotlib keyword arguments for the patch outlines.

    Returns:
        The axes.
    """
    from matplotlib.patches import Polygon

    ax = _axes(ax)
    style = {"facecolor": "0.8", "edgecolor": "0.2", "alpha": 0.8, **style}
    for patch in patches:
        ax.add_patch(Polygon(patch.vertices[:, :2], closed=True, **style))
        c, n = patch.center, patch.normal
        if np.linalg.norm(n[:2]) > 1e-3:
            ax.annotate(
                "",
                xy=(c[0] + 0.1 * n[0], c[1] + 0.1 * n[1]),
                xytext=(c[0], c[1]),
                arrowprops={"arrowstyle": "->"},
            )
    ax.set_aspect("equal")
    ax.autoscale_view()
    return ax


def plot_polygon(
    vertices: ArrayLike, ax: Axes | None = None, label: str | None = None, **style: Any
) -> Axes:
    """Draw a polygon (K, 2) such as a static-equilibrium polygon or a ZMP support area.

    Args:
        vertices: (K, 2) CCW vertices; empty draws nothing.
        ax: axes to draw on.
        label: legend label.
        style: matplotlib keyword arguments.

    Returns:
        The axes.
    """
    from matplotlib.patches import Polygon

    ax = _axes(ax)
    points = np.asarray(vertices, dtype=float).reshape(-1, 2)
    if len(points) >= 3:
        style = {"fill": False, "linewidth": 2.0, **style}
        ax.add_patch(Polygon(points, closed=True, label=label, **style))
    elif len(points):
        ax.plot(points[:, 0], points[:, 1], "o-", label=label, **style)
    ax.set_aspect("equal")
    ax.autoscale_view()
    return ax
