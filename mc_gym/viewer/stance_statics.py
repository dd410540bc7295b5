"""What the viewer draws of a stance: contact polygons, contact forces, COM and the
static-equilibrium polygon (§2.2.3) at a configuration."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin
from scipy.optimize import nnls

from mc_gym.contact import static_equilibrium_polygon, wrench_span
from mc_gym.exceptions import UnboundedRegionError
from mc_gym.robots import Robot
from mc_gym.scenes import Scene
from mc_gym.scenes.scene import contact_patches
from mc_gym.stance import Stance

__all__ = ["StanceStatics", "stance_statics"]

_GRAVITY = 9.81
_REGULARISATION = 1e-3  # on the vertex-force magnitudes: spreads the weight over contacts


@dataclass(frozen=True)
class StanceStatics:
    """A stance at a configuration, seen as statics.

    Attributes:
        com: centre of mass [m].
        polygons: per robot surface in contact, its world vertices (N, 3) on the
            environment surface's plane [m].
        forces: per robot surface bearing force, (centroid [m], force [N]) of the
            least-squares vertex forces in their friction pyramids that hold the
            robot's weight at this COM (zero when no such forces exist).
        support: (K, 2) static-equilibrium polygon of COM positions (x, y) [m];
            (0, 2) when empty, None when unbounded (a grasp can carry the robot).
        balanced: whether the forces balance the weight (the COM is in ``support``).
    """

    com: np.ndarray
    polygons: dict[str, np.ndarray]
    forces: dict[str, tuple[np.ndarray, np.ndarray]]
    support: np.ndarray | None
    balanced: bool


def stance_statics(robot: Robot, scene: Scene, stance: Stance, q: np.ndarray) -> StanceStatics:
    """Contact polygons, forces, COM and support polygon of ``stance`` at ``q``.

    The forces solve a non-negative least-squares problem over the generators
    :math:`u_{ij}` of each contact vertex's friction pyramid (eq. 21):

    .. math::

        \\min_{\\lambda \\geq 0} \\| S \\lambda - w_G \\|^2 + \\epsilon^2 \\|\\lambda\\|^2,
        \\quad w_G = (0, 0, m g, 0, 0, 0) \\text{ at the COM.}
    """
    data = robot.model.createData()
    pin.framesForwardKinematics(robot.model, data, q)
    com = np.array(pin.centerOfMass(robot.model, data, q))
    contacts = list(stance)
    patches = contact_patches(robot, scene.surfaces, stance, data)
    polygons = {c.robot_surface: p.vertices for c, p in zip(contacts, patches, strict=True)}
    bearing = [(c, p) for c, p in zip(contacts, patches, strict=True) if c.kind == "fixed"]
    forces: dict[str, tuple[np.ndarray, np.ndarray]] = {}
    support: np.ndarray | None = np.zeros((0, 2))
    balanced = False
    if bearing:
        spans = [wrench_span([p], com) for _, p in bearing]
        span = np.hstack(spans)
        weight = np.array([0.0, 0.0, robot.mass * _GRAVITY, 0.0, 0.0, 0.0])
        scale = np.sqrt(robot.mass * _GRAVITY)
        lhs = np.vstack([span, _REGULARISATION * np.eye(span.shape[1])])
        rhs = np.concatenate([weight, np.zeros(span.shape[1])])
        weights, _ = nnls(lhs / scale, rhs / scale, maxiter=50 * span.shape[1])
        balanced = bool(np.linalg.norm(span @ weights - weight) < 1e-2 * weight[2])
        start = 0
        for (contact, patch), block in zip(bearing, spans, strict=True):
            part = weights[start : start + block.shape[1]]
            start += block.shape[1]
            force = block[:3] @ part if balanced else np.zeros(3)
            forces[contact.robot_surface] = (patch.vertices.mean(axis=0), force)
        try:
            support = static_equilibrium_polygon([p for _, p in bearing])
        except UnboundedRegionError:
            support = None
    return StanceStatics(com, polygons, forces, support, balanced)
