"""Penetrations the simulator finds at a configuration: the check that the planner's
collision model (coal, :mod:`mc_gym.planning.collision_constraints`) agrees with
MuJoCo's geoms."""

from __future__ import annotations

from collections.abc import Iterable
from typing import NamedTuple

import mujoco
from numpy.typing import ArrayLike

from mc_gym.robots.robot import pad_name
from mc_gym.sim.mujoco_sim import MujocoSim
from mc_gym.stance import Contact

__all__ = ["Penetration", "penetrations"]


class Penetration(NamedTuple):
    """One MuJoCo contact deeper than the tolerance."""

    first: str  # body of geom1 (a robot link, or ``surface_<name>``, ``world``)
    second: str  # body of geom2
    distance: float  # signed distance [m], negative inside
    self_collision: bool  # both geoms on the robot


def penetrations(
    sim: MujocoSim, q: ArrayLike, contacts: Iterable[Contact], depth: float = 5e-3
) -> list[Penetration]:
    """MuJoCo contacts deeper than ``depth`` [m] at configuration ``q``, but the pad of
    each contact against the surface it touches (those make the contact).

    Args:
        sim: the simulator of the robot in the scene (its state is overwritten).
        q: the configuration (pinocchio's convention).
        contacts: the contacts made at ``q``.
        depth: the penetration tolerated [m].

    Returns:
        The deeper contacts, deepest first.
    """
    sim.set_configuration(q)
    model, data = sim.model, sim.data
    exempt = {
        (
            mujoco.mj_name2id(
                model, mujoco.mjtObj.mjOBJ_GEOM, pad_name(sim.robot.surfaces, c.robot_surface)
            ),
            mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, f"surface_{c.env_surface}"),
        )
        for c in contacts
    }
    robot_bodies = set(range(1, model.nbody)) - {
        model.body(f"surface_{name}").id for name in (sim.scene.surfaces if sim.scene else ())
    }
    found = []
    for i in range(data.ncon):
        contact = data.contact[i]
        if contact.dist >= -depth:
            continue
        g1, g2 = int(contact.geom1), int(contact.geom2)
        if (g1, g2) in exempt or (g2, g1) in exempt:
            continue
        b1, b2 = int(model.geom_bodyid[g1]), int(model.geom_bodyid[g2])
        found.append(
            Penetration(
                model.body(b1).name,
                model.body(b2).name,
                float(contact.dist),
                b1 in robot_bodies and b2 in robot_bodies,
            )
        )
    return sorted(found, key=lambda p: p.distance)
