"""Friction cones: circular (eq. 1), linearized inner/outer (eq. 2-5), span and face (eq. 20)."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

from mc_gym.contact import (
    friction_cone_face,
    friction_cone_span,
    in_friction_cone,
    tangent_basis,
)
from mc_gym.contact.polyhedra import cone_face_from_span
from mc_gym.exceptions import InvalidPatchError

unit_vectors = st.tuples(*[st.floats(-1, 1)] * 3).filter(lambda v: np.linalg.norm(v) > 0.1)


def test_tangent_basis_is_a_direct_frame() -> None:
    """The contact frame (t, b, n) is a rotation whose last column is the normal."""
    n = np.array([0.3, -0.2, 0.9])
    R = tangent_basis(n)
    assert np.allclose(R.T @ R, np.eye(3))
    assert np.isclose(np.linalg.det(R), 1.0)
    assert np.allclose(R[:, 2], n / np.linalg.norm(n))


def test_four_sided_inner_span_matches_eq_20() -> None:
    """For 4 edges, the inner rays are n ± mu/sqrt(2) t ± mu/sqrt(2) b (eq. 20)."""
    mu = 0.6
    rays = friction_cone_span([0, 0, 1], mu, tangent=[1, 0, 0])
    a = mu / np.sqrt(2)
    expected = {(sx * a, sy * a, 1.0) for sx in (-1, 1) for sy in (-1, 1)}
    assert {tuple(np.round(r, 12)) for r in rays.T} == {tuple(np.round(e, 12)) for e in expected}


def test_four_sided_faces_match_eq_4_5() -> None:
    """Inner faces are |f.t|, |f.b| <= mu/sqrt(2) f.n, outer ones |f.t|, |f.b| <= mu f.n."""
    mu = 0.5
    for inner, mu_tilde in ((True, mu / np.sqrt(2)), (False, mu)):
        F = friction_cone_face([0, 0, 1], mu, inner=inner, tangent=[1, 0, 0])
        expected = {(1, 0, -mu_tilde), (-1, 0, -mu_tilde), (0, 1, -mu_tilde), (0, -1, -mu_tilde)}
        assert {tuple(np.round(row, 12) + 0.0) for row in F} == {
            tuple(np.round(e, 12)) for e in expected
        }


@pytest.mark.parametrize("edges", [3, 4, 6, 8, 16])
@pytest.mark.parametrize("inner", [True, False])
def test_span_and_face_describe_the_same_cone(edges: int, inner: bool) -> None:
    """Double description of the span gives the face matrix's half-spaces."""
    n = np.array([0.2, 0.1, 1.0])
    span = friction_cone_span(n, 0.8, edges, inner)
    face = friction_cone_face(n, 0.8, edges, inner)
    assert np.all(face @ span <= 1e-12)
    # each face holds exactly two consecutive rays
    assert np.all(np.sum(np.isclose(face @ span, 0.0, atol=1e-12), axis=1) == 2)
    enumerated = cone_face_from_span(span)
    unit_face = face / np.linalg.norm(face, axis=1, keepdims=True)
    assert len(enumerated) == edges
    for row in enumerated:
        assert np.min(np.linalg.norm(unit_face - row, axis=1)) < 1e-9


@settings(max_examples=60, deadline=None)
@given(unit_vectors, st.floats(0.1, 2.0), st.integers(3, 12), st.integers(0, 2**32 - 1))
def test_inner_circular_outer_nesting(normal, mu: float, edges: int, seed: int) -> None:
    """Inner pyramid ⊂ circular cone ⊂ outer pyramid (Fig. 4), on random forces."""
    rng = np.random.default_rng(seed)
    inner = friction_cone_face(normal, mu, edges, inner=True)
    outer = friction_cone_face(normal, mu, edges, inner=False)
    for force in rng.normal(size=(200, 3)) * 10:
        if np.all(inner @ force <= 0) and not np.allclose(force, 0):
            assert in_friction_cone(force, normal, mu, tol=1e-9)
        if in_friction_cone(force, normal, mu):
            assert np.all(outer @ force <= 1e-9)


@settings(max_examples=30, deadline=None)
@given(unit_vectors, st.floats(0.1, 2.0), st.integers(0, 2**32 - 1))
def test_cones_rotate_with_their_frame(normal, mu: float, seed: int) -> None:
    """Rotating normal and tangent rotates the rays and faces: rigid-transform invariance."""
    R = Rotation.random(random_state=seed).as_matrix()
    t = tangent_basis(normal)[:, 0]
    span = friction_cone_span(normal, mu, 6, tangent=t)
    rotated = friction_cone_span(R @ np.asarray(normal), mu, 6, tangent=R @ t)
    assert np.allclose(
        R @ (span / np.linalg.norm(span, axis=0)), rotated / np.linalg.norm(rotated, axis=0)
    )
    assert np.allclose(
        friction_cone_face(normal, mu, 6, tangent=t) @ R.T,
        friction_cone_face(R @ np.asarray(normal), mu, 6, tangent=R @ t),
    )


def test_circular_membership_boundary() -> None:
    """Eq. 1: shear equal to mu times pressure is in; zero or negative pressure is out."""
    assert in_friction_cone([0.5, 0.0, 1.0], [0, 0, 1], 0.5)
    assert not in_friction_cone([0.51, 0.0, 1.0], [0, 0, 1], 0.5)
    assert not in_friction_cone([0.0, 0.0, 0.0], [0, 0, 1], 0.5)
    assert not in_friction_cone([0.0, 0.0, -1.0], [0, 0, 1], 0.5)


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"normal": [0, 0, 0], "mu": 0.5}, "normal must be a non-zero vector, got [0. 0. 0.]"),
        ({"normal": [0, np.nan, 1], "mu": 0.5}, "normal must be finite, got [ 0. nan  1.]"),
        ({"normal": [0, 0, 1], "mu": 0.0}, "mu must be positive and finite, got 0.0"),
        ({"normal": [0, 0, 1], "mu": 0.5, "edges": 2}, "edges must be an integer >= 3, got 2"),
    ],
)
def test_bad_cone_arguments(kwargs: dict, message: str) -> None:
    """Malformed cone arguments raise InvalidPatchError naming the field and value."""
    with pytest.raises(InvalidPatchError) as error:
        friction_cone_span(**kwargs)
    assert str(error.value) == message
