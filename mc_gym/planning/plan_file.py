"""Plan files read back: every field checked against the robot and the scene it names.

A plan that loads is one :func:`~mc_gym.controllers.execute_plan` can trust: known
robot and scene, contacts by known surface names on allowed pairs, finite
configurations of the robot's size with a unit base quaternion and joints within
their limits, and each configuration q_i making the contacts of σ_{i-1} and σ_i at
their poses (within :data:`PLACEMENT_TOL` and :data:`TILT_TOL`).
"""

from __future__ import annotations

from typing import Any

import numpy as np
import pinocchio as pin

from mc_gym.exceptions import McGymError, PlanError, SceneError
from mc_gym.planning.plan import Plan
from mc_gym.robots import CAPABILITIES, Robot, list_robots, load_robot
from mc_gym.scenes import Scene, load_scene
from mc_gym.schema import FieldReader, NonNegativeInt, join
from mc_gym.stance import AddContact, Contact, ContactKind, Move, RemoveContact, Stance

__all__ = ["PLACEMENT_TOL", "TILT_TOL", "read_plan"]

PLAN_FIELDS = (
    "scene",
    "seed",
    "robot",
    "stances",
    "configurations",
    "stats",
    "parameters",
    "moves",
)
CONTACT_FIELDS = ("robot_surface", "env_surface", "pose", "kind")
PLACEMENT_TOL = 0.01  # [m] between a contact's pose and where its configuration puts it
TILT_TOL = np.deg2rad(5.0)  # [rad] the same for its orientation (tilt and yaw; a rolling
# pad's tilt beyond the capabilities' pad_tilt, and not its yaw: it turns on its centre)
JOINT_TOL = 1e-6  # [rad] past a joint limit


def read_plan(payload: Any, source: str = "") -> Plan:
    """The plan of :meth:`Plan.to_json`'s data (see the module docstring).

    Raises:
        PlanError: naming ``source`` (when given), the field and the value.
    """
    reader = FieldReader(PlanError, source)
    payload = reader.mapping(payload, "", PLAN_FIELDS)
    robot_name = reader.name(reader.get(payload, "robot", ""), list_robots(), "robot", "robot")
    robot = load_robot(robot_name)
    scene_name = reader.text(reader.get(payload, "scene", ""), "scene")
    seed = reader.typed(reader.get(payload, "seed", ""), NonNegativeInt | None, "seed")
    parameters = reader.mapping(payload.get("parameters") or {}, "parameters")
    try:
        scene = load_scene(scene_name, seed=seed, robot=robot_name, **parameters)
    except SceneError as error:
        raise reader.error("scene", f"cannot load {scene_name!r}: {error}") from None
    stances = [
        _stance(reader, items, f"stances[{i}]", robot, scene)
        for i, items in enumerate(reader.items(reader.get(payload, "stances", ""), "stances", True))
    ]
    configurations = [
        _configuration(reader, q, f"configurations[{i}]", robot)
        for i, q in enumerate(
            reader.items(reader.get(payload, "configurations", ""), "configurations")
        )
    ]
    moves = [
        _move(reader, item, f"moves[{i}]", robot, scene)
        for i, item in enumerate(reader.items(payload.get("moves", []), "moves"))
    ]
    stats = reader.mapping(payload.get("stats") or {}, "stats")
    try:
        plan = Plan(scene_name, seed, robot_name, stances, configurations, stats, parameters, moves)
    except McGymError as error:
        raise PlanError(f"{source}: {error}" if source else str(error)) from None
    _check_contacts_made(reader, plan, robot, scene)
    return plan


def _stance(reader: FieldReader, items: Any, where: str, robot: Robot, scene: Scene) -> Stance:
    contacts: list[Contact] = []
    kinds = [kind.value for kind in ContactKind]
    for j, item in enumerate(reader.items(items, where, non_empty=True)):
        at = join(where, j)
        item = reader.mapping(item, at, CONTACT_FIELDS)
        robot_surface = reader.name(
            reader.get(item, "robot_surface", at),
            robot.surfaces,
            join(at, "robot_surface"),
            "robot surface",
        )
        env_surface = reader.name(
            reader.get(item, "env_surface", at), scene.surfaces, join(at, "env_surface"), "surface"
        )
        kind = reader.name(item.get("kind", "fixed"), kinds, join(at, "kind"), "contact kind")
        pose = reader.get(item, "pose", at)
        if pose is not None or kind != ContactKind.FREE.value:
            pose = tuple(reader.vector(pose, 3, join(at, "pose")))
        if (robot_surface, env_surface) not in scene.allowed_pairs:
            raise reader.error(at, f"{robot_surface} may not touch {env_surface} in {scene.name}")
        if robot_surface in (c.robot_surface for c in contacts):
            raise reader.error(join(at, "robot_surface"), f"{robot_surface} makes two contacts")
        contacts.append(Contact(robot_surface, env_surface, pose, ContactKind(kind)))
    return Stance(contacts)


def _configuration(reader: FieldReader, value: Any, where: str, robot: Robot) -> np.ndarray:
    model = robot.model
    q = reader.vector(value, model.nq, where)
    if abs(np.linalg.norm(q[3:7]) - 1.0) > 1e-6:
        raise reader.error(where, f"the base quaternion q[3:7] must be unit, got {q[3:7].tolist()}")
    low, high = model.lowerPositionLimit, model.upperPositionLimit
    outside = np.flatnonzero((q[7:] < low[7:] - JOINT_TOL) | (q[7:] > high[7:] + JOINT_TOL))
    if outside.size:
        k = 7 + int(outside[0])
        raise reader.error(
            f"{where}[{k}]", f"{q[k]} is outside the joint limits [{low[k]}, {high[k]}]"
        )
    return q


def _move(reader: FieldReader, item: Any, where: str, robot: Robot, scene: Scene) -> Move:
    item = reader.mapping(item, where, ("remove", "add", "on", "target"))
    if "remove" in item:
        reader.mapping(item, where, ("remove",))
        return RemoveContact(
            reader.name(item["remove"], robot.surfaces, join(where, "remove"), "robot surface")
        )
    robot_surface = reader.name(
        reader.get(item, "add", where), robot.surfaces, join(where, "add"), "robot surface"
    )
    env_surface = reader.name(
        reader.get(item, "on", where), scene.surfaces, join(where, "on"), "surface"
    )
    target = item.get("target")
    if target is not None:
        target = tuple(reader.vector(target, 3, join(where, "target")))
    return AddContact(robot_surface, env_surface, target)


def _check_contacts_made(reader: FieldReader, plan: Plan, robot: Robot, scene: Scene) -> None:
    """Each q_i makes the contacts of σ_{i-1} and σ_i at their poses."""
    data = robot.model.createData()
    for i, q in enumerate(plan.configurations):
        pin.framesForwardKinematics(robot.model, data, q)
        made = plan.stances[i].contacts | (plan.stances[i - 1].contacts if i else frozenset())
        for contact in sorted(made, key=lambda c: c.robot_surface):
            surface = scene.surfaces[contact.env_surface]
            placement = robot.surface_placement(data, contact.robot_surface)
            pose, distance, tilt = surface.from_world(placement.translation, placement.rotation)
            offset = (
                0.0 if contact.pose is None else np.hypot(*np.subtract(pose[:2], contact.pose[:2]))
            )
            turn = (
                0.0
                if contact.pose is None
                else abs(np.angle(np.exp(1j * (pose[2] - contact.pose[2]))))
            )
            if robot.surfaces[contact.robot_surface].rolling:  # it pivots on its centre
                tilt, turn = max(0.0, tilt - CAPABILITIES.pad_tilt), 0.0
            if max(abs(distance), offset) > PLACEMENT_TOL or max(tilt, turn) > TILT_TOL:
                raise reader.error(
                    f"configurations[{i}]",
                    f"does not make {contact.robot_surface}@{contact.env_surface} at its pose "
                    f"{contact.pose}: {1e3 * max(abs(distance), offset):.0f} mm and "
                    f"{np.rad2deg(max(tilt, turn)):.1f} deg off",
                )
