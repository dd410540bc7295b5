"""Plotting helpers draw patches and polygons from above."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt
import numpy as np

from mc_gym.contact import static_equilibrium_polygon
from mc_gym.contact.plotting import plot_patches, plot_polygon


def test_plots_add_one_artist_per_shape(feet) -> None:
    """Each patch and each polygon becomes one matplotlib patch; empty polygons draw nothing."""
    fig, ax = plt.subplots()
    plot_patches(feet, ax)
    plot_polygon(static_equilibrium_polygon(feet), ax, label="static equilibrium")
    plot_polygon(np.zeros((0, 2)), ax)
    assert len(ax.patches) == len(feet) + 1
    outline = ax.patches[-1].get_xy()[:, :2]
    assert np.isclose(outline[:, 0].max(), 0.16) and np.isclose(outline[:, 1].min(), -0.15)
    plt.close(fig)
