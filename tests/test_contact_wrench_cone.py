"""Multi-contact wrench cone: span (eq. 21) and facet enumeration (Prop. 5, eq. 22)."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

from mc_gym.contact import ContactPatch, contact_wrench_cone, rectangle_wrench_cone, wrench_span
from mc_gym.contact.polyhedra import cone_face_from_span
from mc_gym.exceptions import InvalidPatchError
from tests.conftest import random_stance, vertex_force_lp


def _probe_wrenches(span: np.ndarray, rng: np.random.Generator, n: int) -> np.ndarray:
    """Random wrenches around the cone: combinations of generators plus noise."""
    combos = span @ rng.exponential(size=(span.shape[1], n))
    noise = rng.normal(size=(6, n)) * np.linalg.norm(combos, axis=0) * 0.3
    return (combos + noise).T


@settings(max_examples=12, deadline=None)
@given(st.integers(1, 4), st.integers(0, 2**32 - 1))
def test_face_matrix_agrees_with_vertex_force_lp(n_patches: int, seed: int) -> None:
    """A_O w <= 0 exactly when the vertex-force LP finds forces summing to w."""
    rng = np.random.default_rng(seed)
    patches = random_stance(rng, n_patches)
    point = rng.uniform(-0.5, 0.5, 3)
    A = contact_wrench_cone(patches, point)
    span = wrench_span(patches, point)
    assert np.all(A @ span <= 1e-7)
    for w in _probe_wrenches(span, rng, 30):
        margin = np.max(A @ w) / np.linalg.norm(w)
        if abs(margin) < 1e-6:
            continue
        assert vertex_force_lp(patches, w, point) == (margin < 0)


@pytest.mark.parametrize("yaw", [0.0, 0.7])
def test_single_rectangle_is_prop3(yaw: float) -> None:
    """One rectangle: the enumerated cone equals Prop. 3 with mu/sqrt(2) (inner pyramid)."""
    X, Y, mu = 0.1, 0.06, 0.8
    R = Rotation.from_euler("z", yaw).as_matrix()
    patch = ContactPatch.rectangle([0.3, -0.2, 0.1], R, X, Y, mu)
    A = contact_wrench_cone([patch], patch.center)
    # Prop. 3 in the patch frame; map world wrenches to it.
    T = np.kron(np.eye(2), R.T)
    expected = rectangle_wrench_cone(X, Y, mu / np.sqrt(2)) @ T
    expected /= np.linalg.norm(expected, axis=1, keepdims=True)
    assert len(A) == 16
    for row in expected:
        assert np.min(np.linalg.norm(A - row, axis=1)) < 1e-9


def test_coplanar_feet_are_handled() -> None:
    """Coplanar flat feet (a degenerate set) give a consistent cone; no facet is lost."""
    feet = [
        ContactPatch.rectangle([0.0, 0.1, 0.0], np.eye(3), 0.11, 0.05, 0.7),
        ContactPatch.rectangle([0.0, -0.1, 0.0], np.eye(3), 0.11, 0.05, 0.7),
    ]
    A = contact_wrench_cone(feet, [0.0, 0.0, 0.8])
    rng = np.random.default_rng(3)
    span = wrench_span(feet, [0.0, 0.0, 0.8])
    for w in _probe_wrenches(span, rng, 60):
        margin = np.max(A @ w) / np.linalg.norm(w)
        if abs(margin) > 1e-6:
            assert vertex_force_lp(feet, w, np.array([0.0, 0.0, 0.8])) == (margin < 0)


def test_nearly_coplanar_feet_are_handled() -> None:
    """Feet a micrometre out of plane: the cone still holds every generator."""
    tilt = Rotation.from_euler("x", 1e-7).as_matrix()
    feet = [
        ContactPatch.rectangle([0.0, 0.1, 1e-6], tilt, 0.11, 0.05, 0.7),
        ContactPatch.rectangle([0.0, -0.1, 0.0], np.eye(3), 0.11, 0.05, 0.7),
    ]
    A = contact_wrench_cone(feet, [0.0, 0.0, 0.8])
    assert np.all(A @ wrench_span(feet, [0.0, 0.0, 0.8]) <= 1e-7)


def test_cone_moves_with_its_reference_point() -> None:
    """A_P [f; tau_P] = A_O [f; tau_O] for tau_P = tau_O + PO x f: the same cone."""
    rng = np.random.default_rng(0)
    patches = random_stance(rng, 3)
    origin, P = np.zeros(3), np.array([0.3, -0.1, 0.9])
    A_O, A_P = contact_wrench_cone(patches, origin), contact_wrench_cone(patches, P)
    for w in _probe_wrenches(wrench_span(patches, origin), rng, 50):
        w_P = np.concatenate([w[:3], w[3:] + np.cross(origin - P, w[:3])])
        m_O, m_P = np.max(A_O @ w), np.max(A_P @ w_P)
        if min(abs(m_O), abs(m_P)) > 1e-6 * np.linalg.norm(w):
            assert (m_O < 0) == (m_P < 0)


def test_bilateral_patch_contains_pulling_wrenches() -> None:
    """A bilateral grasp drops the cone: it takes any wrench, so its cone has no face."""
    grasp = ContactPatch.rectangle([0, 0, 1], np.eye(3), 0.02, 0.02, 0.5, bilateral=True)
    assert contact_wrench_cone([grasp], [0, 0, 1]).shape == (0, 6)
    with pytest.raises(InvalidPatchError, match=r"^patches must hold at least one ContactPatch"):
        contact_wrench_cone([], [0, 0, 0])


@pytest.mark.parametrize("seed", range(6))
def test_coplanar_patches_enter_by_their_hull(seed: int) -> None:
    """Soles in one tilted plane with one friction cone give, from the vertices of their
    joint hull only, the facets of the enumeration of every vertex's rays."""
    rng = np.random.default_rng(seed)
    R = Rotation.from_rotvec(rng.uniform(-0.3, 0.3, 3)).as_matrix()
    origin = rng.uniform(-0.3, 0.3, 3)
    patches = []
    for index in range(int(rng.integers(2, 4))):
        turn = Rotation.from_rotvec([0, 0, 0.5 * np.pi * rng.integers(4)]).as_matrix()
        offset = R[:, :2] @ [rng.uniform(-0.1, 0.1), 0.2 * index]
        patches.append(ContactPatch.rectangle(origin + offset, R @ turn, 0.1, 0.05, 0.6))
    point = rng.uniform(-0.5, 0.5, 3)
    A = contact_wrench_cone(patches, point)
    span = wrench_span(patches, point)
    full = cone_face_from_span(span)
    assert A.shape == full.shape
    distance = np.abs(A[:, None, :] - full[None, :, :]).max(axis=2)
    assert distance.min(axis=0).max() < 1e-8 and distance.min(axis=1).max() < 1e-8
