"""The robot's visual meshes (its URDF's ``<visual>`` elements) and their world poses."""

from __future__ import annotations

import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pinocchio as pin

from mc_gym.exceptions import RobotError
from mc_gym.robots import Robot
from mc_gym.robots.robot import robots_data_dir

__all__ = ["VisualMesh", "mesh_poses", "robot_meshes"]

_PACKAGE = "package://example-robot-data/robots/"
_DEFAULT_COLOR = (0.7, 0.7, 0.7)


@dataclass(frozen=True, eq=False)
class VisualMesh:
    """One visual element of a link.

    Attributes:
        frame: pinocchio frame id of the link.
        origin: the element's placement in the link frame.
        vertices: (N, 3) float32, in the element's frame, scaled [m].
        faces: (M, 3) uint32 vertex indices.
        color: RGB in [0, 1] (the URDF material's).
    """

    frame: int
    origin: pin.SE3
    vertices: np.ndarray
    faces: np.ndarray
    color: tuple[float, float, float]


def _rgb(element: ET.Element | None) -> tuple[float, float, float] | None:
    color = None if element is None else element.find("color")
    if color is None:
        return None
    r, g, b = (float(c) for c in color.get("rgba", "0.7 0.7 0.7 1").split()[:3])
    return (r, g, b)


def _floats(element: ET.Element | None, key: str) -> np.ndarray:
    """Three numbers of an ``<origin>`` attribute (zeros when absent)."""
    text = "0 0 0" if element is None else element.get(key, "0 0 0")
    return np.array([float(v) for v in text.split()])


def _geometry(geometry: ET.Element, data_dir: Path) -> tuple[np.ndarray, np.ndarray]:
    import trimesh

    mesh = geometry.find("mesh")
    if mesh is not None:
        path = mesh.get("filename", "").replace(_PACKAGE, f"{data_dir}/")
        loaded: Any = trimesh.load(path, force="mesh")
        scale = np.array([float(s) for s in mesh.get("scale", "1 1 1").split()])
        return np.asarray(loaded.vertices) * scale, np.asarray(loaded.faces)
    if (box := geometry.find("box")) is not None:
        shape = trimesh.creation.box(extents=[float(s) for s in box.get("size", "").split()])
    elif (cylinder := geometry.find("cylinder")) is not None:
        shape = trimesh.creation.cylinder(
            radius=float(cylinder.get("radius", 0)), height=float(cylinder.get("length", 0))
        )
    elif (sphere := geometry.find("sphere")) is not None:
        shape = trimesh.creation.icosphere(radius=float(sphere.get("radius", 0)))
    else:
        raise RobotError(f"unknown URDF visual geometry {[c.tag for c in geometry]}")
    return np.asarray(shape.vertices), np.asarray(shape.faces)


def robot_meshes(robot: Robot) -> list[VisualMesh]:
    """Every visual element of the robot's URDF whose link is a frame of its model."""
    root = ET.parse(robot.urdf).getroot()
    data_dir = robots_data_dir()
    materials = {m.get("name"): _rgb(m) for m in root.findall("material")}
    meshes = []
    for link in root.findall("link"):
        name = link.get("name", "")
        if not robot.model.existFrame(name):
            continue
        frame = robot.model.getFrameId(name)
        for visual in link.findall("visual"):
            geometry = visual.find("geometry")
            if geometry is None:
                continue
            origin = visual.find("origin")
            xyz, rpy = _floats(origin, "xyz"), _floats(origin, "rpy")
            material = visual.find("material")
            color = _rgb(material) or materials.get(
                None if material is None else material.get("name")
            )
            vertices, faces = _geometry(geometry, data_dir)
            meshes.append(
                VisualMesh(
                    frame,
                    pin.SE3(pin.rpy.rpyToMatrix(*rpy), xyz),
                    vertices.astype(np.float32),
                    faces.astype(np.uint32),
                    color or _DEFAULT_COLOR,
                )
            )
    return meshes


def mesh_poses(
    robot: Robot, meshes: list[VisualMesh], q: np.ndarray
) -> list[tuple[np.ndarray, np.ndarray]]:
    """World (position, quaternion w x y z) of each mesh at configuration ``q``."""
    data = robot.model.createData()
    pin.framesForwardKinematics(robot.model, data, q)
    poses = []
    for mesh in meshes:
        placement = data.oMf[mesh.frame] * mesh.origin
        x, y, z, w = pin.Quaternion(placement.rotation).coeffs()
        poses.append((placement.translation.copy(), np.array([w, x, y, z])))
    return poses
