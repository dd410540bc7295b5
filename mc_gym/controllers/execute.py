"""Execute a plan in MuJoCo: FSM + whole-body QP at the control rate, judged by the simulator."""

from __future__ import annotations

import json
import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from mc_gym.controllers.contact_fsm import ContactFSM
from mc_gym.controllers.controller_config import ControllerConfig
from mc_gym.controllers.fsm_config import FSMConfig
from mc_gym.controllers.mpc import MpcConfig
from mc_gym.controllers.mpc_com_reference import MpcComReference, make_mpc
from mc_gym.controllers.whole_body_controller import WholeBodyController
from mc_gym.exceptions import InvalidConfigurationError, InvalidStanceError
from mc_gym.planning.plan import Plan
from mc_gym.robots.robot import padded_surfaces
from mc_gym.sim import MujocoSim

__all__ = ["ExecutionResult", "execute_plan"]

_GRAVITY = 9.81
_SLIP = 0.02  # [m] a held contact moving more than this has slipped
_FALL = 0.25  # [m] the COM this far below its step's target: a fall
_BUMP = 0.2  # relative to m g: a scene force this large on a body not in contact
_JUDGE_EVERY = 5  # control ticks between two looks for a fall, a slip or a bump


@dataclass
class ExecutionResult:
    """What the simulator showed.

    Attributes:
        success: every step executed, no fall, slip, bump or controller failure, and
            the final stance's bodies on their surfaces in MuJoCo.
        reason: why not, or "".
        sim_time: simulated time [s].
        wall_time: wall-clock time [s].
        steps: plan steps completed.
        timing: wall time [s] by part: ``fsm`` (state machine, its re-solved transitions
            and MPC solves included), ``controller`` (QP assembly and solve), ``physics``
            (MuJoCo).
        mpc: with an MPC, its ``solves``, ``failures`` (steps it could not plan, left to
            the minimum-jerk reference) and ``solve_time`` [s] (part of ``fsm``).
        log: per control tick, ``t``, ``com`` (MuJoCo's), ``com_target`` (the COM task's
            reference), ``forces`` (the force [N] of MuJoCo's contacts on each robot
            body, named by its padded surface: a sole's includes its arch), ``qp_ok``,
            ``relaxed`` (the constraint families the QP relaxed, see
            :class:`~mc_gym.controllers.WholeBodyController`), ``tau``, ``state``;
            and the controller's ``qp_forces`` (world vertex forces per held contact).
    """

    success: bool
    reason: str
    sim_time: float
    wall_time: float
    steps: int
    timing: dict[str, float] = field(default_factory=dict)
    mpc: dict[str, float] = field(default_factory=dict)
    log: dict[str, list] = field(default_factory=dict)


def _plain(parameters: dict) -> object:
    """Parameters as a plan file holds them (tuples become lists)."""
    return json.loads(json.dumps(parameters))


def _check(sim: MujocoSim, plan: Plan) -> None:
    if plan.robot != sim.robot.name:
        raise InvalidStanceError(
            f"the plan is for robot {plan.robot!r}, the simulation has {sim.robot.name!r}"
        )
    scene = sim.scene
    if scene is None:
        raise InvalidStanceError("the simulation has no scene to execute a plan in")
    same = plan.scene in (scene.name, scene.source) and plan.seed == scene.seed
    if not same or _plain(plan.parameters) != _plain(scene.parameters):
        raise InvalidStanceError(
            f"the plan is for scene {plan.scene!r} (seed {plan.seed}, {plan.parameters}), "
            f"the simulation has {scene.name!r} (seed {scene.seed}, {scene.parameters})"
        )
    q, v = sim.configuration(), sim.velocity()
    if not (np.all(np.isfinite(q)) and np.all(np.isfinite(v))):
        raise InvalidConfigurationError("the simulation state holds NaN or inf")


def execute_plan(
    sim: MujocoSim,
    plan: Plan,
    controller_config: ControllerConfig | None = None,
    fsm_config: FSMConfig | None = None,
    on_tick: Callable[[MujocoSim, float], None] | None = None,
    reset: bool = True,
    on_step: Callable[[int, str], None] | None = None,
    mpc: str = "centroidal",
    replan_period: float = 0.1,
    mpc_config: MpcConfig | None = None,
) -> ExecutionResult:
    """Run the plan until done or failed.

    Args:
        sim: the simulation of the plan's robot and scene.
        plan: the plan.
        controller_config: whole-body QP settings (its ``period`` is the control period).
        fsm_config: FSM timings.
        on_tick: called after each control tick (e.g. to record video frames).
        reset: start from the plan's first configuration at rest; False goes on from
            the simulation's state (a Gymnasium task executes one step at a time).
        on_step: called with the plan step and its move in words
            (``ContactFSM.describe``) when a step starts (e.g. for a progress bar).
        mpc: the centroidal MPC that plans each step's COM motion, replanned every
            ``replan_period`` [s]: ``"linear"`` (§5.3), ``"centroidal"`` (§5.5, the
            default: as many plans executed as without an MPC — walk 3/3, stairs 2/2;
            stairs 9/10 over ten seeds — with a COM tracking error 2–2.5× smaller, for
            ~2 ms a replanning),
            ``"nonlinear"`` (§5.2), or ``"none"`` (minimum-jerk COM motions).
        replan_period: MPC replanning period [s].
        mpc_config: MPC settings (default:
            :data:`~mc_gym.controllers.mpc_com_reference.EXECUTION_CONFIG`).

    Raises:
        InvalidStanceError: a plan for another robot or scene, or stances that do not chain.
        InvalidConfigurationError: NaN in the simulation state.
    """
    _check(sim, plan)
    scene, robot = sim.scene, sim.robot
    assert scene is not None
    controller = WholeBodyController(robot, scene, controller_config)
    model = make_mpc(mpc, robot.mass, mpc_config)
    reference = None if model is None else MpcComReference(model, replan_period)
    fsm = ContactFSM(controller, scene, plan, fsm_config, reference)
    if reset:
        sim.set_configuration(plan.configurations[0])
    period = controller.config.period
    substeps = max(1, round(period / sim.model.opt.timestep))
    weight = robot.mass * _GRAVITY
    log: dict[str, list] = {
        k: []
        for k in (
            "t",
            "com",
            "com_target",
            "forces",
            "qp_ok",
            "relaxed",
            "tau",
            "state",
            "qp_forces",
        )
    }
    anchors: dict[str, np.ndarray] = {}
    reason, t, ticks, step = "", 0.0, 0, -1
    timing = dict.fromkeys(("fsm", "controller", "physics"), 0.0)
    started = time.perf_counter()
    surface_joint = sim.surface_joints
    bodies = padded_surfaces(sim.robot.surfaces)  # one name per body: a sole, not its arch
    budget = sum(
        fsm.config.com_duration + fsm.config.swing_duration + fsm.config.settle_duration + 1.0
        for _ in plan.stances
    ) * (fsm.config.timeout_factor + 1)
    while not fsm.done and t < budget:
        tick = time.perf_counter()
        q, v = sim.configuration(), sim.velocity()
        state = controller.state(q, v)
        forces = sim.surface_forces()
        fsm.update(t, state, forces)
        timing["fsm"] += time.perf_counter() - tick
        if on_step is not None and fsm.step != step:
            step = fsm.step
            on_step(step, fsm.describe())
        if fsm.failure:
            reason = fsm.failure
            break
        for name in fsm.grasped - sim.grasped:
            sim.grasp(name)
        for name in sim.grasped - fsm.grasped:
            sim.release(name)
        tick = time.perf_counter()
        output = controller.solve(q, v, state)
        timing["controller"] += time.perf_counter() - tick
        log["t"].append(t)
        log["com"].append(sim.com())
        log["com_target"].append(fsm.com_task.target.copy())
        log["forces"].append({n: norm for n in bodies if (norm := math.hypot(*forces[n].tolist()))})
        log["qp_ok"].append(output.success)
        log["relaxed"].append(output.relaxed)
        log["tau"].append(output.tau)
        log["state"].append(fsm.state)
        log["qp_forces"].append(output.forces)
        if not output.success:
            reason = f"controller: {output.status} in {fsm.describe()}, {fsm.state}"
            break
        tick = time.perf_counter()
        sim.step(output.tau, substeps)
        timing["physics"] += time.perf_counter() - tick
        t += substeps * sim.model.opt.timestep
        if on_tick is not None:
            on_tick(sim, t)
        ticks += 1
        if ticks % _JUDGE_EVERY == 0:
            reason = _judge(sim, controller, fsm, anchors, surface_joint, weight)
            if reason:
                break
    else:
        if not fsm.done:
            reason = f"time budget of {budget:.0f} s spent in {fsm.describe()}"
    if not reason and fsm.done:
        reason = _final_check(sim, plan)
    stats = {} if reference is None else {
        "solves": reference.solves, "failures": reference.failures,
        "solve_time": reference.solve_time,
    }  # fmt: skip
    return ExecutionResult(
        success=not reason,
        reason=reason,
        sim_time=t,
        wall_time=time.perf_counter() - started,
        steps=max(0, min(fsm.step, len(plan.stances)) - 1),
        timing=timing,
        mpc=stats,
        log=log,
    )


def _judge(
    sim: MujocoSim,
    controller: WholeBodyController,
    fsm: ContactFSM,
    anchors: dict[str, np.ndarray],
    surface_joint: dict[str, int],
    weight: float,
) -> str:
    """Fall, slip or bump, read from MuJoCo."""
    held = {c.robot_surface for c in controller.contacts}
    for name in list(anchors):
        if name not in held:
            del anchors[name]
    for name in held:
        position, _ = sim.surface_pose(name)
        slip = math.dist(position, anchors.setdefault(name, position))
        if slip > _SLIP:
            return f"{fsm.describe()}: {name} slipped {slip:.3f} m"
    if sim.com()[2] < fsm.com_task.target[2] - _FALL:
        return f"{fsm.describe()}: fell (COM {sim.com()[2]:.2f} m high)"
    model = sim.robot.model
    allowed = set()
    for name in fsm.touching:
        joint = surface_joint[name]
        allowed |= {joint, model.parents[joint]}
    for joint, other, force in sim.scene_contacts():
        if joint not in allowed and (norm := math.hypot(*force.tolist())) > _BUMP * weight:
            return f"{fsm.describe()}: {model.names[int(joint)]} hit {other} ({norm:.0f} N)"
    return ""


def _final_check(sim: MujocoSim, plan: Plan) -> str:
    """Every contact of the last stance touches its surface in MuJoCo (a closed gripper
    holds it by its weld)."""
    touching = {(joint, name) for joint, name, _ in sim.scene_contacts()}
    for contact in plan.stances[-1]:
        if contact.robot_surface in sim.grasped:
            continue
        if (sim.surface_joints[contact.robot_surface], contact.env_surface) not in touching:
            return f"at the end, {contact.robot_surface} does not touch {contact.env_surface}"
    return ""
