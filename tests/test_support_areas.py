"""ZMP support areas (LIPM) and the COM acceleration cone (pendulum mode)."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial import ConvexHull

from mc_gym.contact import (
    GRAVITY,
    ContactPatch,
    com_acceleration_cone,
    zmp_support_area,
)
from mc_gym.exceptions import InvalidPatchError
from tests.conftest import random_stance, vertex_force_lp


def _pure_force_wrench(force: np.ndarray) -> np.ndarray:
    return np.concatenate([force, np.zeros(3)])


def test_flat_feet_zmp_area_is_the_support_hull(feet) -> None:
    """On flat ground with ample friction, the ZMP area at ground level is the convex hull."""
    sticky = [ContactPatch(p.vertices, p.normal, 2.0) for p in feet]
    area = zmp_support_area(sticky, [0.02, 0.0, 0.8], 0.0)
    points = np.vstack([p.vertices[:, :2] for p in feet])
    hull = ConvexHull(points)
    assert ConvexHull(area).volume == pytest.approx(hull.volume, rel=1e-9)
    assert np.all(area @ hull.equations[:, :2].T + hull.equations[:, 2] <= 1e-9)


def test_zmp_area_agrees_with_force_lp() -> None:
    """A ZMP is in the area exactly when a pure force through G towards it is feasible."""
    rng = np.random.default_rng(5)
    patches = random_stance(rng, 3, max_tilt=0.2)
    com = np.array([0.0, 0.0, 0.9])
    height = 0.1
    area = zmp_support_area(patches, com, height)
    hull = ConvexHull(area)
    low, high = area.min(axis=0) - 0.2, area.max(axis=0) + 0.2
    for zmp in rng.uniform(low, high, (60, 2)):
        margin = np.max(zmp @ hull.equations[:, :2].T + hull.equations[:, 2])
        if abs(margin) < 1e-5:
            continue
        force = com - np.array([*zmp, height])  # f_z = G_z - h > 0
        assert vertex_force_lp(patches, _pure_force_wrench(force), com) == (margin < 0)


def test_com_below_zmp_plane_is_rejected(feet) -> None:
    """The LIPM needs the COM above the ZMP plane."""
    with pytest.raises(InvalidPatchError) as error:
        zmp_support_area(feet, [0, 0, 0.5], 0.6)
    assert str(error.value) == "height must be finite and below the COM (com z = 0.5000 m), got 0.6"


def test_acceleration_cone_agrees_with_force_lp() -> None:
    """A COM acceleration is in the cone exactly when m (a - g) at G is a feasible force."""
    rng = np.random.default_rng(9)
    patches = random_stance(rng, 3)
    com = np.array([0.05, -0.02, 0.85])
    A, b = com_acceleration_cone(patches, com)
    assert np.allclose(b, A @ GRAVITY)
    for acc in rng.normal(size=(80, 3)) * 6.0:
        margin = np.max(A @ acc - b) / (1.0 + np.linalg.norm(acc - GRAVITY))
        if abs(margin) < 1e-6:
            continue
        force = 30.0 * (acc - GRAVITY)
        assert vertex_force_lp(patches, _pure_force_wrench(force), com) == (margin < 0)


def test_standing_still_is_feasible_and_free_fall_is_the_apex(feet) -> None:
    """Zero acceleration is inside the cone over flat feet; gravity is its apex."""
    A, b = com_acceleration_cone(feet, [0.02, 0.0, 0.8])
    assert np.all(A @ np.zeros(3) < b)
    assert np.allclose(A @ GRAVITY, b)
