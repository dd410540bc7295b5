"""What realises a transition in a contact task: the statics alone, or the whole-body
QP and FSM in MuJoCo (the simulator judges the outcome)."""

from __future__ import annotations

from dataclasses import dataclass, field

import mujoco
import numpy as np

from mc_gym.controllers.controller_config import ControllerConfig
from mc_gym.controllers.execute import execute_plan
from mc_gym.controllers.fsm_config import FSMConfig
from mc_gym.planning.plan import Plan
from mc_gym.planning.transition import Transition
from mc_gym.robots import Robot
from mc_gym.scenes import Scene, scene_reference
from mc_gym.sim import MujocoSim
from mc_gym.stance import Contact, Stance

__all__ = ["Outcome", "StaticsLowLevel", "WbcLowLevel"]

# Everything the integration needs, grippers (equality activations, mocap) included.
_STATE = mujoco.mjtState.mjSTATE_INTEGRATION


@dataclass
class Outcome:
    """Where a transition left the robot.

    Attributes:
        success: the transition completed.
        failure: ``""``, or ``controller``, ``slipped``, ``bumped`` or ``fell``.
        reason: the low level's words.
        stance: the stance now (the old one after a failure).
        q: the configuration now.
        v: the velocity now.
        timing: wall time [s] by part.
    """

    success: bool
    failure: str
    reason: str
    stance: Stance
    q: np.ndarray
    v: np.ndarray
    timing: dict[str, float] = field(default_factory=dict)


class StaticsLowLevel:
    """The robot is placed at the transition configuration, at rest."""

    def __init__(self, robot: Robot) -> None:
        self.robot = robot
        self.sim: MujocoSim | None = None

    def reset(self, scene: Scene, q: np.ndarray) -> None:
        """A new episode in ``scene`` from ``q``."""
        self.scene = scene
        if self.sim is not None and self.sim.scene is not scene:
            self.sim.close()
            self.sim = None

    def execute(self, stance: Stance, transition: Transition) -> Outcome:
        """Place the robot at the transition's configuration."""
        v = np.zeros(self.robot.model.nv)
        return Outcome(True, "", "", transition.stance, transition.q, v)

    def view(self, q: np.ndarray) -> MujocoSim:
        """The simulation showing the robot at ``q`` (built on first use)."""
        if self.sim is None:
            self.sim = MujocoSim(self.robot, self.scene)
        self.sim.set_configuration(q)
        return self.sim


class WbcLowLevel:
    """The contact FSM and the whole-body QP execute the transition in MuJoCo.

    A failure other than a fall puts the simulation back in its state before the
    transition (the robot stays where it was); a fall is left as it is.
    """

    def __init__(
        self, robot: Robot, controller: ControllerConfig, fsm: FSMConfig, mpc: str = "centroidal"
    ) -> None:
        self.robot, self.controller, self.fsm, self.mpc = robot, controller, fsm, mpc
        self.sim: MujocoSim | None = None

    def reset(self, scene: Scene, q: np.ndarray) -> None:
        """A new episode in ``scene`` from ``q``, at rest."""
        self.scene = scene
        if self.sim is None or self.sim.scene is not scene:
            if self.sim is not None:
                self.sim.close()
            self.sim = MujocoSim(self.robot, scene)
        self.sim.set_configuration(q)

    def execute(self, stance: Stance, transition: Transition) -> Outcome:
        """Run the FSM and the controller through the transition."""
        sim, scene = self.sim, self.scene
        assert sim is not None
        saved = np.empty(mujoco.mj_stateSize(sim.model, _STATE))
        mujoco.mj_getState(sim.model, sim.data, saved, _STATE)
        plan = Plan(
            scene_reference(scene),
            scene.seed,
            self.robot.name,
            [stance, transition.stance],
            [sim.configuration(), transition.q],
            {},
            dict(scene.parameters),
        )
        result = execute_plan(sim, plan, self.controller, self.fsm, reset=False, mpc=self.mpc)
        parts = ("fsm", "controller", "physics")
        timing = {**result.timing, "judge": result.wall_time - sum(result.timing[k] for k in parts)}
        if result.success:
            return Outcome(True, "", "", self._measured(transition.stance), *self._state(), timing)
        failure = _failure(result.reason)
        if failure != "fell":
            mujoco.mj_setState(sim.model, sim.data, saved, _STATE)
            mujoco.mj_forward(sim.model, sim.data)
        return Outcome(False, failure, result.reason, stance, *self._state(), timing)

    def _state(self) -> tuple[np.ndarray, np.ndarray]:
        assert self.sim is not None
        return self.sim.configuration(), self.sim.velocity()

    def _measured(self, stance: Stance) -> Stance:
        """The stance as MuJoCo has it: each contact at its body's pose on its surface."""
        assert self.sim is not None
        contacts = []
        for contact in stance:
            position, rotation = self.sim.surface_pose(contact.robot_surface)
            pose, _, _ = self.scene.surfaces[contact.env_surface].from_world(position, rotation)
            contacts.append(Contact(contact.robot_surface, contact.env_surface, pose))
        return Stance(contacts)

    def view(self, q: np.ndarray) -> MujocoSim:
        """The simulation, as it is."""
        assert self.sim is not None
        return self.sim


def _failure(reason: str) -> str:
    """The failure kind in an execution's reason."""
    for word, kind in (("fell", "fell"), ("slipped", "slipped"), (" hit ", "bumped")):
        if word in reason:
            return kind
    return "controller"
