"""Prop. 3 (closed-form CWC), Prop. 4 (at the COP) and Prop. 2 (vertex-force LP) agree."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from mc_gym.contact import (
    ContactPatch,
    cop_stability,
    rectangle_wrench_cone,
    yaw_torque_bounds,
)
from mc_gym.contact.contact_wrench_cone import wrench_span
from mc_gym.contact.polyhedra import cone_face_from_span
from tests.conftest import vertex_force_lp


def _random_wrenches(rng: np.random.Generator, X: float, Y: float, mu: float, n: int) -> np.ndarray:
    """Wrenches near the cone boundary: scaled so that about half are feasible."""
    fz = rng.uniform(0.1, 2.0, n)
    f_t = rng.uniform(-1.3, 1.3, (n, 2)) * mu * fz[:, None]
    tau = rng.uniform(-1.3, 1.3, (n, 3)) * np.array([Y, X, mu * (X + Y)]) * fz[:, None]
    return np.column_stack([f_t, fz, tau])


@settings(max_examples=25, deadline=None)
@given(st.floats(0.02, 0.3), st.floats(0.02, 0.3), st.floats(0.1, 1.5), st.integers(0, 2**32 - 1))
def test_prop3_prop4_and_vertex_lp_agree(X: float, Y: float, mu: float, seed: int) -> None:
    """On random wrenches, Prop. 3, Prop. 4 and the LP of Prop. 2 give the same verdict."""
    rng = np.random.default_rng(seed)
    patch = ContactPatch.rectangle([0, 0, 0], np.eye(3), X, Y, mu)
    A = rectangle_wrench_cone(X, Y, mu)
    scale = np.array([1, 1, 1, Y, X, X + Y])  # margins comparable across rows
    for w in _random_wrenches(rng, X, Y, mu, 40):
        margin = np.max(A @ w) / np.max(np.abs(w) / scale)
        if abs(margin) < 1e-6:
            continue  # on the boundary, up to round-off
        prop3 = bool(margin <= 0)
        # Prop. 3 uses the outer 4-sided pyramid |fx|, |fy| <= mu fz at each vertex
        assert vertex_force_lp([patch], w, np.zeros(3), inner=False) == prop3
        assert cop_stability(X, Y, mu, w).stable == prop3


def test_prop3_is_the_facet_enumeration_of_the_vertex_rays() -> None:
    """Double description of the corner rays gives exactly the 16 rows of Prop. 3."""
    X, Y, mu = 0.11, 0.05, 0.7
    patch = ContactPatch.rectangle([0, 0, 0], np.eye(3), X, Y, mu)
    enumerated = cone_face_from_span(wrench_span([patch], np.zeros(3), inner=False))
    A = rectangle_wrench_cone(X, Y, mu)
    A /= np.linalg.norm(A, axis=1, keepdims=True)
    assert len(enumerated) == 16
    for row in A:
        assert np.min(np.linalg.norm(enumerated - row, axis=1)) < 1e-9


def test_yaw_bounds_are_not_symmetric() -> None:
    """With tilting torques and shear, tau_min != -tau_max (the remark after eq. 9)."""
    tau_min, tau_max = yaw_torque_bounds(0.1, 0.05, 0.5, [0.1, 0.0, 1.0, 0.02, 0.0, 0.0])
    assert tau_min < tau_max
    assert not np.isclose(tau_min, -tau_max)


def test_cop_form_at_center_of_a_pure_normal_force() -> None:
    """A pure normal force at the center: COP at O, safe yaw 0, margin mu (X + Y) fz."""
    result = cop_stability(0.1, 0.05, 0.5, [0, 0, 2.0, 0, 0, 0])
    assert np.allclose(result.cop, 0.0)
    assert result.tau_safe == pytest.approx(0.0)
    assert result.d_vert == pytest.approx(0.15)
    assert result.yaw_margin == pytest.approx(0.5 * 0.15 * 2.0)
    assert result.stable


def test_safe_yaw_torque_is_the_moment_at_the_nearest_vertex() -> None:
    """With small shear, tau_safe = (CV x f)_z for V the vertex nearest the COP (eq. 12)."""
    X, Y, mu = 0.1, 0.05, 0.8
    f = np.array([0.05, -0.03, 1.0])
    cop = np.array([0.06, 0.03])
    tau_o = np.cross(np.append(cop, 0.0), f)  # zero yaw moment at the COP
    result = cop_stability(X, Y, mu, np.concatenate([f, tau_o]))
    vertex = np.array([X, Y, 0.0])
    assert np.allclose(result.cop, cop)
    assert result.tau_safe == pytest.approx(np.cross(vertex - np.append(cop, 0), f)[2])
    assert result.d_vert == pytest.approx((X - 0.06) + (Y - 0.03))


def test_no_pressure_is_unstable_but_zero_wrench_is_stable() -> None:
    """f_z <= 0 has no COP and is unstable, except the zero wrench."""
    assert not cop_stability(0.1, 0.1, 0.5, [0, 0, -1.0, 0, 0, 0]).stable
    assert cop_stability(0.1, 0.1, 0.5, np.zeros(6)).stable
