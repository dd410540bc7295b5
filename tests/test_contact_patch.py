"""ContactPatch validation, frames and rigid transforms."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from mc_gym.contact import ContactPatch
from mc_gym.exceptions import InvalidPatchError, McGymError

SQUARE = [[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]]


def test_rectangle_frame_and_vertices() -> None:
    """A rectangle's frame is the given rotation and its vertices are ±X, ±Y about its center."""
    c = np.cos(0.3)
    s = np.sin(0.3)
    R = np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])
    patch = ContactPatch.rectangle([1, 2, 3], R, 0.2, 0.1, 0.5)
    assert np.allclose(patch.rotation, R)
    assert np.allclose(patch.center, [1, 2, 3])
    assert np.allclose(patch.local_vertices(), [[-0.2, -0.1], [0.2, -0.1], [0.2, 0.1], [-0.2, 0.1]])


def test_clockwise_vertices_are_stored_counter_clockwise() -> None:
    """Either winding is accepted; vertices are stored CCW about the normal."""
    patch = ContactPatch(SQUARE[::-1], [0, 0, 1], 0.5)
    turn = np.cross(patch.vertices[1] - patch.vertices[0], patch.vertices[2] - patch.vertices[1])
    assert turn @ patch.normal > 0


def test_normal_is_normalised_and_arrays_read_only() -> None:
    """The normal is stored unit length and the patch's arrays cannot be edited."""
    patch = ContactPatch(SQUARE, [0, 0, 3], 0.5)
    assert np.allclose(patch.normal, [0, 0, 1])
    with pytest.raises(ValueError):
        patch.vertices[0, 0] = 5.0


def test_transformed_patch_moves_rigidly() -> None:
    """transformed(R, t) maps vertices and normal by the rigid transform."""
    patch = ContactPatch(SQUARE, [0, 0, 1], 0.5)
    R = np.array([[0, 0, 1], [0, 1, 0], [-1, 0, 0]], dtype=float)
    moved = patch.transformed(R, [1, 0, 0])
    assert np.allclose(moved.normal, R @ patch.normal)
    assert np.allclose(
        np.sort(moved.vertices, axis=0), np.sort(patch.vertices @ R.T + [1, 0, 0], axis=0)
    )


@pytest.mark.parametrize(
    ("vertices", "normal", "mu", "message"),
    [
        (
            [[0, 0, 0], [1, 0, 0]],
            [0, 0, 1],
            0.5,
            "ContactPatch.vertices must have shape (N, 3) with N >= 3, got (2, 3)",
        ),
        (
            [[0, 0, 0], [1, np.nan, 0], [1, 1, 0]],
            [0, 0, 1],
            0.5,
            "ContactPatch.vertices must be finite, got [ 1. nan  0.] at row 1",
        ),
        (SQUARE, [0, 0, 0], 0.5, "ContactPatch.normal must be a non-zero vector, got [0. 0. 0.]"),
        (SQUARE, [0, 0, 1], 0.0, "ContactPatch.mu must be positive and finite, got 0.0"),
        (SQUARE, [0, 0, 1], -1.0, "ContactPatch.mu must be positive and finite, got -1.0"),
        (
            [[0, 0, 0], [1, 0, 0], [1, 1, 0.1], [0, 1, 0]],
            [0, 0, 1],
            0.5,
            "ContactPatch.vertices must be coplanar in the plane orthogonal to the normal, "
            "vertex 2 is +0.075000 m off it",
        ),
        (
            SQUARE,
            [1, 0, 0],
            0.5,
            "ContactPatch.vertices must be coplanar in the plane orthogonal to the normal, "
            "vertex 0 is -0.500000 m off it",
        ),
        (
            [[0, 0, 0], [2, 0, 0], [1, 0.2, 0], [2, 2, 0], [0, 2, 0]],
            [0, 0, 1],
            0.5,
            "ContactPatch.vertices must form a strictly convex polygon, "
            "the turn at vertex 2 goes the wrong way",
        ),
        (
            [[0, 0, 0], [0, 0, 0], [1, 1, 0]],
            [0, 0, 1],
            0.5,
            "ContactPatch.vertices must be distinct, vertices 0 and 1 coincide",
        ),
    ],
)
def test_bad_patches(vertices, normal, mu, message: str) -> None:
    """A malformed patch raises InvalidPatchError (a McGymError) naming the field."""
    with pytest.raises(InvalidPatchError) as error:
        ContactPatch(vertices, normal, mu)
    assert str(error.value) == message
    assert isinstance(error.value, McGymError)


def test_bad_rectangle_sizes() -> None:
    """Rectangle half sizes must be positive; the rotation must be proper."""
    with pytest.raises(
        InvalidPatchError, match=r"^half_width must be positive and finite, got -0.1$"
    ):
        ContactPatch.rectangle([0, 0, 0], np.eye(3), 0.1, -0.1, 0.5)
    with pytest.raises(InvalidPatchError, match="det = -1"):
        ContactPatch.rectangle([0, 0, 0], np.diag([1.0, 1.0, -1.0]), 0.1, 0.1, 0.5)


def test_shares_friction_plane() -> None:
    """Two unilateral patches share a friction plane when their vertices are coplanar and
    their vertex rays coincide: a quarter turn of a square pyramid keeps them, an eighth
    turn, another friction, another height or a grasp does not."""
    tilt = Rotation.from_rotvec([0.2, -0.1, 0.3]).as_matrix()

    def sole(x: float, yaw: float = 0.0, mu: float = 0.7, z: float = 0.0, bilateral=False):
        R = tilt @ Rotation.from_rotvec([0, 0, yaw]).as_matrix()
        return ContactPatch.rectangle(tilt @ [x, 0, z], R, 0.1, 0.05, mu, bilateral)

    base = sole(0.0)
    assert base.shares_friction_plane(sole(0.3))
    assert base.shares_friction_plane(sole(0.3, yaw=0.5 * np.pi))
    assert not base.shares_friction_plane(sole(0.3, yaw=0.25 * np.pi))
    assert base.shares_friction_plane(sole(0.3, yaw=0.25 * np.pi), edges=8)
    assert not base.shares_friction_plane(sole(0.3, mu=0.5))
    assert not base.shares_friction_plane(sole(0.3, z=0.01))
    assert not base.shares_friction_plane(sole(0.3, bilateral=True))
