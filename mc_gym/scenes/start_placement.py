"""Start configurations: a named posture placed rigidly on the start contacts."""

from __future__ import annotations

from typing import Any

import numpy as np
import pinocchio as pin

from mc_gym.contact import StaticEquilibriumRegion
from mc_gym.robots import Robot
from mc_gym.scenes.base_heading import base_heading
from mc_gym.scenes.env_surface import EnvSurface
from mc_gym.scenes.scene import contact_patches
from mc_gym.schema import EXTENT, FieldReader
from mc_gym.stance import Contact, Stance

__all__ = ["PLACEMENT_TOL", "TILT_TOL", "check_static_equilibrium", "place_start"]

PLACEMENT_TOL = 5e-3  # [m] distance of a start contact to its surface plane
TILT_TOL = np.deg2rad(3.0)  # [rad] angle between a start contact's normal and its surface's


def place_start(
    reader: FieldReader, robot: Robot, surfaces: dict[str, EnvSurface], spec: Any
) -> tuple[Stance, np.ndarray]:
    """Place a named posture rigidly on the start contacts.

    ``contacts`` is a list of ``{robot, env}`` or, to rest every contact surface of
    the posture (``posture_contacts`` of the robot file) on one surface, a mapping
    ``{env, position, heading}``. The first contact anchors the posture: its robot surface is put flat on its
    environment surface at world ``position`` (x, y [m], the height read off the
    surface), the robot turned about the surface normal so that it faces world
    ``heading`` [rad] (:func:`~mc_gym.scenes.base_heading.base_heading`: the base's
    forward axis, unless the posture pitches it past vertical). Every other listed contact must then lie on its surface (within
    :data:`PLACEMENT_TOL` and :data:`TILT_TOL`, inside its polygon); its pose is read
    off the placed configuration.
    """
    spec = reader.mapping(spec, "start", ("posture", "contacts"))
    posture = reader.name(
        reader.get(spec, "posture", "start"), robot.postures, "start.posture", "posture"
    )
    items = reader.get(spec, "contacts", "start")
    if isinstance(items, dict):  # every contact of the posture, on one surface
        items = reader.mapping(items, "start.contacts", ("env", "position", "heading"))
        env = reader.get(items, "env", "start.contacts")
        names = robot.posture_contacts.get(posture)
        if not names:
            raise reader.error(
                "start.contacts", f"posture {posture!r} of {robot.name} lists no contacts"
            )
        items = [{**items, "robot": names[0], "env": env}] + [
            {"robot": n, "env": env} for n in names[1:]
        ]
    parsed: list[tuple[str, str]] = []
    for index, item in enumerate(reader.items(items, "start.contacts", non_empty=True)):
        where = f"start.contacts[{index}]"
        item = reader.mapping(item, where, ("robot", "env", "position", "heading"))
        robot_surface = reader.name(
            reader.get(item, "robot", where), robot.surfaces, f"{where}.robot", "robot surface"
        )
        env_surface = reader.name(
            reader.get(item, "env", where), surfaces, f"{where}.env", "surface"
        )
        if robot_surface in (r for r, _ in parsed):
            raise reader.error(f"{where}.robot", f"{robot_surface} makes two start contacts")
        parsed.append((robot_surface, env_surface))
    anchor_robot, anchor_env = parsed[0]
    anchor = items[0]
    xy = reader.vector(
        reader.get(anchor, "position", "start.contacts[0]"),
        2,
        "start.contacts[0].position",
        EXTENT,
    )
    heading = reader.number(anchor.get("heading", 0.0), "start.contacts[0].heading")
    if abs(surfaces[anchor_env].normal[2]) < 0.2:
        raise reader.error(
            "start.contacts[0].env", f"cannot anchor a start posture on the steep {anchor_env!r}"
        )
    q = _anchored(robot, robot.postures[posture], surfaces[anchor_env], anchor_robot, xy, heading)
    data = robot.model.createData()
    pin.framesForwardKinematics(robot.model, data, q)

    contacts = []
    for index, (robot_surface, env_surface) in enumerate(parsed):
        surface = surfaces[env_surface]
        placement = robot.surface_placement(data, robot_surface)
        local_pose, distance, tilt = surface.from_world(placement.translation, placement.rotation)
        where = f"start.contacts[{index}]"
        if abs(distance) > PLACEMENT_TOL or tilt > TILT_TOL:
            raise reader.error(
                where,
                f"posture {posture!r} puts {robot_surface} {distance * 1e3:+.1f} mm off {env_surface}"
                f" and {np.rad2deg(tilt):.1f} deg from its normal",
            )
        if not surface.contains(robot.surface_vertices(data, robot_surface)):
            raise reader.error(where, f"{robot_surface} is not inside the polygon of {env_surface}")
        contacts.append(Contact(robot_surface, env_surface, local_pose))
    return Stance(contacts), q


def _anchored(
    robot: Robot,
    posture: np.ndarray,
    surface: EnvSurface,
    robot_surface: str,
    xy: np.ndarray,
    heading: float,
) -> np.ndarray:
    """The posture moved rigidly so that ``robot_surface`` lies on ``surface`` (see place_start)."""
    n = surface.normal
    c = surface.center
    point = np.array([xy[0], xy[1], c[2] - (n[0] * (xy[0] - c[0]) + n[1] * (xy[1] - c[1])) / n[2]])
    local = surface.rotation.T @ (point - c)
    q = posture.copy()
    data = robot.model.createData()
    pin.framesForwardKinematics(robot.model, data, q)
    current = robot.surface_placement(data, robot_surface)
    position, rotation = surface.to_world((float(local[0]), float(local[1]), 0.0))
    base = pin.SE3(rotation, position) * current.inverse() * pin.XYZQUATToSE3(q[:7])
    # Turn about the surface normal, through the contact point, to the wanted world heading.
    to_point = pin.SE3(np.eye(3), position)
    for _ in range(3):  # exact on a level surface; converges on a tilted one
        turn = pin.SE3(
            pin.AngleAxis(heading - base_heading(base.rotation), n).matrix(), np.zeros(3)
        )
        base = to_point * turn * to_point.inverse() * base
    q[:7] = pin.SE3ToXYZQUAT(base)
    return q


def check_static_equilibrium(
    reader: FieldReader,
    robot: Robot,
    surfaces: dict[str, EnvSurface],
    stance: Stance,
    q: np.ndarray,
) -> None:
    data = robot.model.createData()
    pin.framesForwardKinematics(robot.model, data, q)
    region = StaticEquilibriumRegion(contact_patches(robot, surfaces, stance, data))
    com = robot.com(q)
    if not region.contains(com):
        raise reader.error(
            "start", f"the COM {np.round(com, 3).tolist()} is not in static equilibrium"
        )
