"""Shared fixtures and independent reference computations for the tests."""

from __future__ import annotations

import os
from collections.abc import Iterator
from pathlib import Path

os.environ.setdefault("MUJOCO_GL", "egl")  # headless rendering, before mujoco is imported

import numpy as np
import pytest
from scipy.optimize import linprog
from scipy.spatial.transform import Rotation

from mc_gym.contact import ContactPatch

CHECKOUT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="session", autouse=True)
def no_artefacts_in_the_checkout() -> Iterator[None]:
    """Tests write their artefacts under ``tmp_path``: a checkout without ``out/`` has
    none after the session (where ``out/`` exists already, e.g. after ``make demo``,
    nothing is checked)."""
    out = CHECKOUT / "out"
    absent = not out.exists()
    yield
    if absent and out.exists():
        written = sorted(str(p.relative_to(CHECKOUT)) for p in out.rglob("*"))
        raise AssertionError(f"the tests wrote into the checkout: {', '.join(written)}")


def skew(v: np.ndarray) -> np.ndarray:
    return np.array([[0, -v[2], v[1]], [v[2], 0, -v[0]], [-v[1], v[0], 0]])


def vertex_force_lp(
    patches: list[ContactPatch],
    wrench: np.ndarray,
    point: np.ndarray,
    edges: int = 4,
    inner: bool = True,
    slack: float = 0.0,
) -> bool:
    """Prop. 2 as an LP over vertex forces in face form: is ``wrench`` at ``point`` feasible?

    Independent of the library's rays and double description: the unknowns are the
    3D vertex forces, constrained by ``patch.force_face`` (H-form cones) and summing
    to the wrench. ``slack`` relaxes the sum by that much (infinity norm).
    """
    blocks, faces = [], []
    for patch in patches:
        for vertex in patch.vertices:
            blocks.append(np.vstack([np.eye(3), skew(vertex - point)]))
            faces.append(patch.force_face(edges, inner))
    n = 3 * len(blocks)
    A_eq = np.hstack(blocks)
    A_ub = np.zeros((sum(len(f) for f in faces), n))
    row = 0
    for k, face in enumerate(faces):
        A_ub[row : row + len(face), 3 * k : 3 * k + 3] = face
        row += len(face)
    bounds = [(None, None)] * n
    if slack > 0.0:
        A_ub = np.vstack([A_ub, A_eq, -A_eq])
        b_ub = np.concatenate([np.zeros(row), wrench + slack, -wrench + slack])
        result = linprog(np.zeros(n), A_ub=A_ub, b_ub=b_ub, bounds=bounds, method="highs")
    else:
        result = linprog(
            np.zeros(n),
            A_ub=A_ub,
            b_ub=np.zeros(row),
            A_eq=A_eq,
            b_eq=wrench,
            bounds=bounds,
            method="highs",
        )
    return bool(result.status == 0)


def equilibrium_wrench(com_xy: np.ndarray, point: np.ndarray) -> np.ndarray:
    """Contact wrench at ``point`` holding a unit weight whose COM is at ``com_xy`` (eq. 15)."""
    f = np.array([0.0, 0.0, 1.0])
    c = np.array([com_xy[0], com_xy[1], 0.0])
    return np.concatenate([f, np.cross(c - point, f)])


def random_rotation(rng: np.random.Generator, max_tilt: float) -> np.ndarray:
    """A rotation with random yaw and a normal tilted up to ``max_tilt`` [rad] from +z."""
    yaw = Rotation.from_euler("z", rng.uniform(-np.pi, np.pi))
    axis = rng.normal(size=3)
    axis[2] = 0.0
    axis /= np.linalg.norm(axis)
    tilt = Rotation.from_rotvec(rng.uniform(0.0, max_tilt) * axis)
    return (tilt * yaw).as_matrix()


def random_stance(rng: np.random.Generator, n_patches: int, max_tilt: float = 0.4):
    """Feet-sized rectangles scattered around the origin, tilted, random friction."""
    patches = []
    for _ in range(n_patches):
        center = np.array([rng.uniform(-0.4, 0.4), rng.uniform(-0.4, 0.4), rng.uniform(0, 0.3)])
        patches.append(
            ContactPatch.rectangle(
                center,
                random_rotation(rng, max_tilt),
                rng.uniform(0.03, 0.12),
                rng.uniform(0.02, 0.06),
                rng.uniform(0.3, 1.0),
            )
        )
    return patches


@pytest.fixture
def feet() -> list[ContactPatch]:
    """Two flat G1-sized feet side by side."""
    return [
        ContactPatch.rectangle([0.0, 0.1, 0.0], np.eye(3), 0.11, 0.05, 0.7),
        ContactPatch.rectangle([0.05, -0.1, 0.0], np.eye(3), 0.11, 0.05, 0.7),
    ]


@pytest.fixture
def multi_contact() -> list[ContactPatch]:
    """Feet on uneven ground and a hand on a wall: the demo's stance."""
    from mc_gym.demo import demo_stance

    return demo_stance()


def on_surface_points(robot, data, name: str) -> np.ndarray:
    """World points of a robot surface that must lie on the surface it touches: its
    polygon's vertices, or the centre of a rolling pad (which may pivot on it)."""
    if robot.surfaces[name].rolling:
        return robot.surface_placement(data, name).translation[None]
    return robot.surface_vertices(data, name)


def support_patch(robot, data, name: str, surface, bilateral: bool = False) -> ContactPatch:
    """The contact patch a robot surface supports the robot by, on its surface's plane:
    its polygon, or for a rolling pad (a point contact) a 1 mm square about its centre."""
    points = robot.surface_vertices(data, name)
    if robot.surfaces[name].rolling:
        centre = robot.surface_placement(data, name).translation
        square = np.array([[-1, -1], [1, -1], [1, 1], [-1, 1]]) * 5e-4
        points = centre + square @ surface.rotation[:, :2].T
    flat = points - np.outer((points - surface.center) @ surface.normal, surface.normal)
    return ContactPatch(flat, surface.normal, surface.mu, bilateral)
