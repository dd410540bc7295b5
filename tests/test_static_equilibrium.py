"""Static-equilibrium polygon (Bretl-Lall) against analytic cases, LPs and peer libraries."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial import ConvexHull
from scipy.spatial.transform import Rotation

from mc_gym.contact import (
    ContactPatch,
    StaticEquilibriumRegion,
    contact_wrench_cone,
    in_static_equilibrium,
    static_equilibrium_halfplanes,
    static_equilibrium_polygon,
)
from mc_gym.contact.polyhedra import halfplanes_from_polygon, polygon_from_halfplanes
from mc_gym.exceptions import UnboundedRegionError
from tests.conftest import equilibrium_wrench, random_stance, vertex_force_lp


def _area(vertices: np.ndarray) -> float:
    return float(ConvexHull(vertices).volume) if len(vertices) >= 3 else 0.0


def _inside(points: np.ndarray, polygon: np.ndarray, tol: float) -> None:
    """Every point lies within tol of the convex polygon."""
    hull = ConvexHull(polygon)
    A, c = hull.equations[:, :2], hull.equations[:, 2]
    assert np.all(points @ A.T + c <= tol)


def _same_polygon(a: np.ndarray, b: np.ndarray, tol: float) -> None:
    """Each polygon's vertices lie within tol of the other."""
    _inside(a, b, tol)
    _inside(b, a, tol)


def test_flat_feet_give_convex_hull(feet) -> None:
    """Two flat feet: the polygon is the convex hull of their vertices."""
    polygon = static_equilibrium_polygon(feet)
    hull_points = np.vstack([p.vertices[:, :2] for p in feet])
    hull = hull_points[ConvexHull(hull_points).vertices]
    assert len(polygon) == len(hull)
    _same_polygon(polygon, hull, 1e-9)


def test_single_tilted_patch_is_its_projection() -> None:
    """One patch tilted below its friction angle: the patch seen from above."""
    R = Rotation.from_euler("xz", [0.3, 0.5]).as_matrix()
    patch = ContactPatch.rectangle([0.2, 0.1, 0.3], R, 0.1, 0.05, 0.9)
    polygon = static_equilibrium_polygon([patch])
    _same_polygon(polygon, patch.vertices[:, :2], 1e-9)


def test_too_steep_patch_gives_empty_region() -> None:
    """Tilted beyond the friction angle: no static equilibrium, an empty (0, 2) array."""
    R = Rotation.from_euler("x", 0.8).as_matrix()  # tan(0.8) = 1.03 > mu / sqrt(2)
    patch = ContactPatch.rectangle([0, 0, 0], R, 0.1, 0.05, 0.9)
    polygon = static_equilibrium_polygon([patch])
    assert polygon.shape == (0, 2)
    assert not StaticEquilibriumRegion([patch]).contains([0, 0, 1])


def test_opposite_walls_give_unbounded_region() -> None:
    """Squeezing between two walls with friction holds any COM: UnboundedRegionError."""
    left = ContactPatch.rectangle(
        [0, 0.5, 1], Rotation.from_euler("x", np.pi / 2).as_matrix(), 0.05, 0.05, 0.8
    )
    right = ContactPatch.rectangle(
        [0, -0.5, 1], Rotation.from_euler("x", -np.pi / 2).as_matrix(), 0.05, 0.05, 0.8
    )
    with pytest.raises(UnboundedRegionError, match="unbounded"):
        static_equilibrium_polygon([left, right])


@settings(max_examples=15, deadline=None)
@given(st.integers(2, 4), st.integers(0, 2**32 - 1))
def test_polygon_agrees_with_vertex_force_lp(n_patches: int, seed: int) -> None:
    """Random COMs are in the polygon exactly when the vertex-force LP holds them."""
    rng = np.random.default_rng(seed)
    patches = random_stance(rng, n_patches, max_tilt=0.3)
    try:
        region = StaticEquilibriumRegion(patches)
    except UnboundedRegionError:
        return
    if len(region.vertices) < 3:
        return
    low, high = region.vertices.min(axis=0) - 0.1, region.vertices.max(axis=0) + 0.1
    for com in rng.uniform(low, high, (25, 2)):
        margin = np.max(region.normals @ com - region.offsets)
        if abs(margin) < 1e-5:
            continue
        expected = vertex_force_lp(patches, equilibrium_wrench(com, np.zeros(3)), np.zeros(3))
        assert (margin < 0) == expected
        assert in_static_equilibrium(patches, com) == expected
        assert region.contains(com) == expected


def test_polygon_agrees_with_double_description(multi_contact) -> None:
    """Bretl-Lall matches the polygon cut from the full MCWC (Prop. 5) by cdd."""
    A = contact_wrench_cone(multi_contact, np.zeros(3))
    # w = [0, 0, 1, c_y, -c_x, 0] must satisfy A w <= 0
    polygon_dd = polygon_from_halfplanes(np.column_stack([-A[:, 4], A[:, 3]]), -A[:, 2])
    polygon = static_equilibrium_polygon(multi_contact)
    _same_polygon(polygon, polygon_dd, 1e-6)


def test_polygon_moves_rigidly_with_the_stance(multi_contact) -> None:
    """A yaw rotation and translation of every patch moves the polygon the same way."""
    R = Rotation.from_euler("z", 0.9).as_matrix()
    t = np.array([1.0, -2.0, 0.5])
    moved = [p.transformed(R, t) for p in multi_contact]
    polygon = static_equilibrium_polygon(multi_contact)
    expected = polygon @ R[:2, :2].T + t[:2]
    _same_polygon(static_equilibrium_polygon(moved), expected, 1e-6)


def test_thin_region_keeps_its_width() -> None:
    """A sliver of a patch (1 mm wide) gives a sliver of a region, not a segment."""
    thin = [ContactPatch([[0, 0, 0], [1, 0, 0], [1, 1e-3, 0]], [0, 0, 1], 0.5)]
    region = StaticEquilibriumRegion(thin)
    assert len(region.vertices) == 3
    assert region.contains([0.5, 2e-4])
    assert not region.contains([0.5, 0.01])


def test_matches_pypoman_projection() -> None:
    """pypoman's Bretl projection of the same LP: same area; its polygon inside ours.

    pypoman stops its expansion at a precision threshold, so it may miss vertices
    that our exact stopping rule finds (each of ours is LP-certified elsewhere).
    """
    from pypoman import project_polytope

    from mc_gym.contact import wrench_span

    rng = np.random.default_rng(7)
    patches = random_stance(rng, 4, max_tilt=0.3)
    G = wrench_span(patches, np.zeros(3))
    R = G.shape[1]
    # variables lambda >= 0; equalities f = e_z, tau_z = 0; projection c = (-tau_y, tau_x)
    ineq = (-np.eye(R), np.zeros(R))
    eq = (G[[0, 1, 2, 5]], np.array([0.0, 0.0, 1.0, 0.0]))
    proj = (np.vstack([-G[4], G[3]]), np.zeros(2))
    theirs = np.array(project_polytope(proj, ineq, eq, method="bretl", max_iter=500))
    ours = static_equilibrium_polygon(patches)
    assert abs(_area(ours) - _area(theirs)) <= 5e-3 * _area(theirs)
    _inside(theirs, ours, 1e-7)


def test_matches_hpp_centroidal_dynamics() -> None:
    """hpp-centroidal-dynamics' LP test agrees on random COMs away from the boundary."""
    import hpp_centroidal_dynamics as hcd

    rng = np.random.default_rng(11)
    patches = random_stance(rng, 3, max_tilt=0.3)
    edges = 16  # both sides approximate the circular cone finely; orientations differ
    positions = np.vstack([p.vertices for p in patches])
    normals = np.vstack([np.tile(p.normal, (len(p.vertices), 1)) for p in patches])
    mu = min(p.mu for p in patches)
    uniform = [ContactPatch(p.vertices, p.normal, mu) for p in patches]
    equilibrium = hcd.Equilibrium(
        "test", 30.0, edges, hcd.SolverLP.SOLVER_LP_CLP, True, 1000, False
    )
    equilibrium.setNewContacts(
        positions, normals, mu, hcd.EquilibriumAlgorithm.EQUILIBRIUM_ALGORITHM_LP
    )
    region = StaticEquilibriumRegion(uniform, edges=edges)
    low, high = region.vertices.min(axis=0) - 0.1, region.vertices.max(axis=0) + 0.1
    checked = 0
    for com in rng.uniform(low, high, (200, 2)):
        margin = np.max(region.normals @ com - region.offsets)
        if abs(margin) < 0.02:
            continue
        status, robustness = equilibrium.computeEquilibriumRobustness(np.array([*com, 0.8]))
        assert status == hcd.LP_STATUS_OPTIMAL
        assert (robustness >= 0) == (margin < 0)
        checked += 1
    assert checked > 100


@pytest.mark.parametrize("seed", range(8))
def test_halfplanes_of_the_cone_give_the_polygon(seed: int) -> None:
    """The half-planes read on the wrench cone (no LP) cut Bretl-Lall's polygon, by the
    polar hull from an interior point and by cddlib alike, and hold exactly the COMs
    the equilibrium LP accepts."""
    rng = np.random.default_rng(seed)
    patches = random_stance(rng, int(rng.integers(1, 4)))
    point = rng.uniform(-0.5, 0.5, 3)
    A, b = static_equilibrium_halfplanes(contact_wrench_cone(patches, point), point)
    expected = static_equilibrium_polygon(patches)
    centers = [patch.center[:2] for patch in patches]
    for polygon in (polygon_from_halfplanes(A, b), polygon_from_halfplanes(A, b, centers)):
        assert len(polygon) == len(expected)
        _same_polygon(polygon, expected, 1e-6)
    for com in rng.uniform(-0.6, 0.6, (20, 2)):
        margin = float(np.max(A @ com - b))
        if abs(margin) > 1e-6:
            assert (margin < 0) == in_static_equilibrium(patches, np.append(com, 0.7))


def test_polar_polygon_reports_unbounded_regions() -> None:
    """From an interior point, half-planes that leave a direction open are reported as
    unbounded, as cddlib does."""
    A = np.array([[1.0, 0.0], [0.0, 1.0], [-1.0, 0.0]])
    b = np.ones(3)
    for interior in ((), [np.zeros(2)]):
        with pytest.raises(
            UnboundedRegionError, match=r"^the half-planes leave the region unbounded$"
        ):
            polygon_from_halfplanes(A, b, interior)


@settings(max_examples=30, deadline=None)
@given(st.integers(min_value=0, max_value=10_000), st.booleans())
def test_halfplanes_of_a_polygon_hold_exactly_inside_it(seed: int, clockwise: bool) -> None:
    """The half-planes of a convex ring, either way round: unit rows, and a random point
    meets them all exactly when Qhull's hull of the ring contains it."""
    rng = np.random.default_rng(seed)
    hull = ConvexHull(rng.normal(size=(12, 2)))
    ring = hull.points[hull.vertices]  # counter-clockwise
    A, b = halfplanes_from_polygon(ring[::-1] if clockwise else ring)
    np.testing.assert_allclose(np.linalg.norm(A, axis=1), 1.0)
    for point in rng.normal(scale=1.5, size=(50, 2)):
        inside = np.all(hull.equations[:, :2] @ point + hull.equations[:, 2] <= 0)
        assert np.all(A @ point <= b) == inside
