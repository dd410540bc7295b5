"""Whole-body QP controller, contact FSM and plan execution, judged from MuJoCo's state."""

from __future__ import annotations

import dataclasses
import re
from pathlib import Path

import mujoco
import numpy as np
import pinocchio as pin
import pytest

from mc_gym.controllers import (
    ContactFSM,
    ControlContact,
    ControllerConfig,
    ControlState,
    FSMConfig,
    WholeBodyController,
    execute_plan,
)
from mc_gym.controllers.collision_witnesses import CollisionWitnesses
from mc_gym.controllers.control_state import Constraint
from mc_gym.controllers.dense_qp import DenseQP, solve_dense_qp
from mc_gym.controllers.min_jerk import min_jerk
from mc_gym.controllers.tasks import AngularMomentumTask, BodyTask, ComTask, PostureTask
from mc_gym.exceptions import InvalidConfigurationError, InvalidStanceError
from mc_gym.planning import AddContact, Contact, Plan, RemoveContact, StanceSearch, solve_ik_statics
from mc_gym.planning.collision_constraints import CollisionConstraints
from mc_gym.robots import CAPABILITIES, load_robot
from mc_gym.scenes import load_scene
from mc_gym.sim import MujocoSim
from mc_gym.stance import ContactKind


@pytest.fixture(scope="module")
def walk():
    scene = load_scene("walk", distance=0.5)
    return load_robot(scene.robot), scene


@pytest.fixture(scope="module")
def walk_plan(walk) -> Plan:
    robot, scene = walk
    plan = StanceSearch(robot, scene).plan(time_limit=60.0)
    assert plan is not None
    return plan


def _standing(robot, scene, config: ControllerConfig | None = None) -> WholeBodyController:
    controller = WholeBodyController(robot, scene, config)
    controller.set_contacts(
        [ControlContact(c.robot_surface, scene.surfaces[c.env_surface]) for c in scene.start]
    )
    controller.tasks = [
        ComTask(robot.com(scene.q_start)),
        PostureTask(scene.q_start),
        AngularMomentumTask(),
    ]
    return controller


def _check_output(robot, scene, output, tol: float = 1e-6) -> None:
    """Torques inside their limits; vertex forces inside their (inner) friction pyramids."""
    assert np.all(np.abs(output.tau) <= robot.model.effortLimit[6:] + tol)
    surface = scene.surfaces["floor"]
    for forces in output.forces.values():
        for f in forces:  # the inner pyramid lies inside the circular cone (eq. 1)
            normal = float(f @ surface.normal)
            assert normal >= -tol
            assert np.linalg.norm(f - normal * surface.normal) <= surface.mu * normal + tol


@pytest.mark.parametrize("solver", ["daqp", "proxqp"])
def test_standing_balance_for_five_seconds(walk, solver: str) -> None:
    """Standing 5 s: the COM stays within 5 mm in MuJoCo, the feet do not move, and
    every tick's torques and forces respect their limits and cones."""
    robot, scene = walk
    sim = MujocoSim(robot, scene)
    controller = _standing(robot, scene, ControllerConfig(solver=solver))
    com, feet = sim.com(), {s: sim.surface_pose(s)[0] for s in ("left_foot", "right_foot")}
    for _ in range(2500):
        output = controller.solve(sim.configuration(), sim.velocity())
        assert output.success, output.status
        _check_output(robot, scene, output)
        sim.step(output.tau)
    assert np.linalg.norm(sim.com() - com) < 5e-3
    for name, position in feet.items():
        assert np.linalg.norm(sim.surface_pose(name)[0] - position) < 1e-3


def test_recovers_from_a_push_at_the_pelvis(walk) -> None:
    """A 60 N push on the pelvis for 0.1 s: the robot keeps its feet and its COM returns."""
    robot, scene = walk
    sim = MujocoSim(robot, scene)
    controller = _standing(robot, scene)
    com = sim.com()
    pelvis = sim.model.body("pelvis").id
    deviation = 0.0
    for k in range(1500):
        sim.data.xfrc_applied[pelvis, :3] = [60.0, 0.0, 0.0] if 100 <= k < 150 else 0.0
        output = controller.solve(sim.configuration(), sim.velocity())
        assert output.success, output.status
        sim.step(output.tau)
        deviation = max(deviation, float(np.linalg.norm(sim.com() - com)))
    assert deviation > 2e-3  # the push moved it
    assert np.linalg.norm(sim.com() - com) < 5e-3
    assert np.linalg.norm(sim.velocity()) < 0.05


def test_the_friction_scale_bounds_the_vertex_forces(walk) -> None:
    """A COM pulled 0.15 m sideways asks for more friction than the floor gives: with
    ``friction_scale`` s every vertex force stays in the inner pyramid of s μ (each
    tangential component at most s μ / √2 of the normal one), which the unscaled QP
    exceeds."""
    robot, scene = walk
    q, v = scene.q_start, np.zeros(robot.model.nv)
    surface = scene.surfaces["floor"]
    tangents = surface.rotation[:, :2]

    def largest_ratio(scale: float) -> float:
        controller = _standing(robot, scene, ControllerConfig(friction_scale=scale))
        controller.tasks[0] = ComTask(robot.com(q) + np.array([0.0, 0.15, 0.0]))
        output = controller.solve(q, v)
        assert output.success, output.status
        forces = np.concatenate(list(output.forces.values()))
        normal = forces @ surface.normal
        loaded = normal > 1.0  # [N]; the others carry nothing
        assert loaded.any()
        return float(np.max(np.abs(forces[loaded] @ tangents) / normal[loaded, None]))

    bound = 0.5 * scene.surfaces["floor"].mu / np.sqrt(2.0)
    assert largest_ratio(0.5) <= bound + 1e-6
    assert largest_ratio(1.0) > 1.5 * bound


def test_h_and_v_friction_forms_agree(walk) -> None:
    """Eq. 30 and eq. 31 describe the same cones: the same accelerations and wrench."""
    robot, scene = walk
    q = scene.q_start
    v = np.zeros(robot.model.nv)
    outputs = [
        _standing(robot, scene, ControllerConfig(friction_form=form)).solve(q, v)
        for form in ("H", "V")
    ]
    np.testing.assert_allclose(outputs[0].qdd, outputs[1].qdd, atol=1e-4)
    for name in outputs[0].forces:
        np.testing.assert_allclose(
            outputs[0].forces[name].sum(axis=0), outputs[1].forces[name].sum(axis=0), atol=1e-2
        )


def _tasks(robot, scene, q0: np.ndarray, at_target: bool):
    """One task of each kind; ``at_target``: posture and body at their targets (where
    their neglected drift terms vanish), else 5 cm / a random posture away."""
    data = robot.model.createData()
    pin.framesForwardKinematics(robot.model, data, q0)
    hand = robot.surface_placement(data, "left_hand")
    offset = 0.0 if at_target else 0.05
    return [
        ComTask(robot.com(scene.q_start) + np.array([0.02, 0.0, -0.01])),
        PostureTask(q0 if at_target else robot.q_home),
        BodyTask(robot, "left_hand", pin.SE3(hand.rotation, hand.translation + offset)),
        AngularMomentumTask(),
    ]


@pytest.mark.parametrize("index", range(4), ids=["com", "posture", "body", "momentum"])
def test_task_jacobians_and_drifts_match_finite_differences(walk, index: int) -> None:
    """For every task, along a motion q(t) with velocity v and acceleration a: J v is
    the time derivative of the error (away from the target), and J a + drift that of
    J v (at the target, where every drift term is exact)."""
    robot, scene = walk
    rng = np.random.default_rng(index)
    model = robot.model
    q0 = pin.integrate(model, scene.q_start, 0.05 * rng.normal(size=model.nv))
    v, a = rng.normal(size=model.nv), rng.normal(size=model.nv)
    data = model.createData()

    def rows(task, t: float):
        # q(t) = q0 ⊕ (v t + a t²/2): its velocity is dIntegrate · (v + a t)
        step = v * t + 0.5 * a * t**2
        dq = pin.dIntegrate(model, q0, step, pin.ArgumentPosition.ARG1)
        q = pin.integrate(model, q0, step)
        return task.rows(ControlState.compute(robot, data, q, dq @ (v + a * t)))

    h = 1e-5
    away = _tasks(robot, scene, q0, at_target=False)[index]
    if not isinstance(away, AngularMomentumTask):  # its "error" is the momentum itself
        now, ahead, behind = rows(away, 0.0), rows(away, h), rows(away, -h)
        np.testing.assert_allclose(
            now.velocity, (ahead.error - behind.error) / (2 * h), rtol=1e-4, atol=1e-5
        )
    task = _tasks(robot, scene, q0, at_target=True)[index]
    now, ahead, behind = rows(task, 0.0), rows(task, h), rows(task, -h)
    np.testing.assert_allclose(
        now.jacobian @ a + now.drift, (ahead.velocity - behind.velocity) / (2 * h), atol=1e-3
    )


def test_damper_pairs_match_the_planner_narrow_phase_and_finite_differences(walk) -> None:
    """Along a slow random motion (the coherence bound skipping pairs), the dampers'
    pairs within their influence distance are those of every pair through coal, with
    no bound, distance for distance; and each row's dd/dq, applied to
    a velocity, is the time derivative of that pair's coal distance (to GJK's tolerance)."""
    robot, scene = walk
    model = robot.model
    contacts = [Contact(c.robot_surface, c.env_surface, None, "free") for c in scene.start]
    pairs = CollisionConstraints(
        robot, scene, contacts, margin=0.0, activation=0.05, self_activation=0.02
    )
    witnesses = CollisionWitnesses(pairs)
    every = [(i, j, False) for i, j in pairs.env_pairs] + [
        (a, b, True) for a, b in pairs.self_pairs
    ]
    rng = np.random.default_rng(0)
    data = model.createData()
    q = pin.integrate(model, scene.q_start, 0.1 * rng.normal(size=model.nv))
    step = 0.004 * rng.normal(size=model.nv)
    h = 1e-3  # coal's distances are exact to ~1e-6 m; the witness points slide
    for _ in range(40):
        q = pin.integrate(model, q, step)
        v = rng.normal(size=model.nv)
        rows = witnesses.rows(ControlState.compute(robot, data, q, v))
        g, _ = pairs.evaluate_pairs(data, every, False)  # every pair, no bound
        within = np.flatnonzero(-g < np.where([p[2] for p in every], 0.02, 0.05))
        np.testing.assert_allclose(rows.distance, -g[within], atol=1e-9)
        near = [every[k] for k in within]
        ahead, behind = (
            pairs.evaluate_pairs(
                _kinematics(model, pin.integrate(model, q, s * h * v)), near, False
            )[0]
            for s in (1, -1)
        )
        np.testing.assert_allclose(
            rows.jacobian @ v, (behind - ahead) / (2 * h), rtol=5e-2, atol=2e-3
        )


def test_the_dampers_let_two_links_come_as_close_as_the_goal_has_them(walk) -> None:
    """G1's right thigh raised (hip pitch -1.37 rad) puts its hip roll link 3.3 mm from
    the pelvis, inside the 5 mm security: the pair may only creep closer, unless the
    configuration the controller takes the right leg to has them closer still (raised
    to -1.6 rad: the planner keeps links a step does not place at no margin from each
    other); then the leg may close on the pelvis (the trunk) at the braking speed down
    to that distance, sqrt(2 a (d - d_goal)). A goal that has them apart, or that moves
    another limb, changes nothing."""
    robot, scene = walk
    model = robot.model
    pitch = model.joints[model.getJointId("right_hip_pitch_joint")].idx_q

    def raised(angle: float) -> np.ndarray:
        q = scene.q_start.copy()
        q[pitch] = angle
        return q

    controller = WholeBodyController(robot, scene)
    damper = controller._collisions
    assert damper is not None

    def pair_distance(q: np.ndarray) -> tuple[int, float]:
        rows = CollisionWitnesses(damper.pairs).rows(controller.state(q, np.zeros(model.nv)))
        for row, k in enumerate(rows.pair):
            first, second, own = damper.pairs._pair(int(k))
            names = {damper.pairs.robot_bodies[first].name, damper.pairs.robot_bodies[second].name}
            if own and names == {"pelvis_contour_link_0", "right_hip_roll_link_0"}:
                return row, float(rows.distance[row])
        raise AssertionError("the pair is not within its influence distance")

    goal = raised(-1.6)
    _, closest = pair_distance(goal)
    row, distance = pair_distance(raised(-1.37))  # the state's kinematics last
    assert 0.0 < closest < distance < damper.security
    state = controller.state(raised(-1.37), np.zeros(model.nv))

    def allowed() -> float:
        damper._rows = None  # a narrow phase now
        return float(damper.rows(state).h[row])  # at rest: the approach speed allowed

    creep = allowed()
    assert creep == pytest.approx(2e-3)
    leg = [model.getJointId(f"right_{name}_joint") for name in ("hip_pitch", "hip_roll")]
    pelvis = [model.getJointId("root_joint")]
    controller.set_goal(goal, leg, pelvis)
    assert allowed() == pytest.approx(np.sqrt(2.0 * damper.deceleration * (distance - closest)))
    controller.set_goal(goal, pelvis, leg)  # either way round
    assert allowed() == pytest.approx(np.sqrt(2.0 * damper.deceleration * (distance - closest)))
    for moving, still in (([model.getJointId("left_hip_roll_joint")], pelvis), (leg, leg)):
        controller.set_goal(goal, moving, still)  # another limb; the leg against itself
        assert allowed() == pytest.approx(creep)
    controller.set_goal(raised(-0.5), leg, pelvis)  # the thigh lowered: the pair apart
    assert allowed() == pytest.approx(creep)
    controller.set_goal(None)
    assert allowed() == pytest.approx(creep)


def _kinematics(model: pin.Model, q: np.ndarray) -> pin.Data:
    data = model.createData()
    pin.forwardKinematics(model, data, q)
    return data


def test_collision_damper_keeps_a_foot_off_a_stair_edge() -> None:
    """After a weight shift, a swing foot lifted and driven into a stair's riser stops
    at the security distance with the dampers on (no penetration in MuJoCo), and runs
    into the riser without them."""
    scene = load_scene("stairs", seed=0)
    robot = load_robot(scene.robot)
    floor, step = scene.surfaces["floor"], scene.surfaces["step_1"]
    riser = float(step.vertices[:, 0].min())  # the stairs climb along +x
    depths = {}
    for collisions in (True, False):
        sim = MujocoSim(robot, scene)
        controller = WholeBodyController(robot, scene, ControllerConfig(collisions=collisions))
        controller.set_contacts([ControlContact(n, floor) for n in ("left_foot", "right_foot")])
        foot = BodyTask(robot, "left_foot", pin.SE3.Identity(), stiffness=40.0)
        start = foot.pose(controller.state(sim.configuration(), sim.velocity()))
        com_start, shift = robot.com(scene.q_start), np.array([0.0, -0.085, 0.0])
        com = ComTask(com_start)
        controller.tasks = [com, PostureTask(scene.q_start), AngularMomentumTask()]
        deepest = 0.0
        for k in range(3500):
            s, ds, dds = min_jerk(k * 0.002, 1.5)  # weight onto the right foot
            com.target = com_start + s * shift
            com.target_velocity, com.target_acceleration = ds * shift, dds * shift
            if k == 800:  # release and lift the left foot...
                controller.set_contacts([ControlContact("right_foot", floor)])
                lifted = start.translation + np.array([0.0, 0.0, 0.06])
                foot.target = pin.SE3(start.rotation, lifted)
                controller.tasks.append(foot)
            if k == 1300:  # ...and drive it 5 cm past the riser, below the tread
                through = np.array([riser + 0.05, start.translation[1], 0.06])
                foot.target = pin.SE3(start.rotation, through)
            output = controller.solve(sim.configuration(), sim.velocity())
            assert output.success, output.status
            sim.step(output.tau)
            deepest = max(deepest, _penetration(sim, "step_1"))
        depths[collisions] = deepest
        assert step.center[2] > sim.surface_pose("left_foot")[0][2] > 0.03  # still below
    assert depths[True] < 5e-4
    assert depths[False] > 1.5e-3


def _penetration(sim: MujocoSim, surface: str) -> float:
    deepest = 0.0
    for k in range(sim.data.ncon):
        contact = sim.data.contact[k]
        names = {sim.model.geom(g).name for g in (contact.geom1, contact.geom2)}
        if f"surface_{surface}" in names:
            deepest = max(deepest, -float(contact.dist))
    return deepest


def test_executes_a_weight_shift_and_steps(walk, walk_plan: Plan) -> None:
    """The planner's short walk (weight shifts and steps) runs in MuJoCo: every step done,
    the last stance's feet on the floor, torques within limits at every tick."""
    robot, scene = walk
    result = execute_plan(MujocoSim(robot, scene), walk_plan)
    assert result.success, result.reason
    assert result.steps == len(walk_plan)
    assert all(result.log["qp_ok"])
    limits = robot.model.effortLimit[6:]
    assert all(np.all(np.abs(tau) <= limits + 1e-6) for tau in result.log["tau"])
    # forces in MuJoCo: the last stance bears the weight
    final = result.log["forces"][-1]
    assert sum(final.values()) == pytest.approx(robot.mass * 9.81, rel=0.1)


def _swing_times(log: dict) -> list[float]:
    """Durations [s] of the swings (the ticks in go_to_waypoint or go_to_contact)."""
    times, start, t_prev = [], None, 0.0
    for t, state in zip(log["t"], log["state"], strict=True):
        swinging = state in ("go_to_waypoint", "go_to_contact")
        if swinging and start is None:
            start = t
        elif not swinging and start is not None:
            times.append(t_prev - start)
            start = None
        t_prev = t
    return times


def test_a_swing_is_timed_by_its_path(walk, walk_plan: Plan) -> None:
    """A swing lasts its path's length over ``swing_speed``, or ``swing_duration`` when
    that is longer: at 0.05 m/s the walk's swings take several times their default time
    (their 1.4 s floor), and the plan still executes."""
    robot, scene = walk
    default = execute_plan(MujocoSim(robot, scene), walk_plan)
    slow = execute_plan(MujocoSim(robot, scene), walk_plan, fsm_config=FSMConfig(swing_speed=0.05))
    assert default.success and slow.success, (default.reason, slow.reason)
    fast, slowed = _swing_times(default.log), _swing_times(slow.log)
    assert len(fast) == len(slowed) > 0
    assert all(1.4 <= t < 1.8 for t in fast), fast
    assert all(t > 2.5 * f for t, f in zip(slowed, fast, strict=True)), (fast, slowed)


def test_a_qp_that_cannot_hold_is_relaxed_and_reported(walk, walk_plan: Plan) -> None:
    """Constraints that cannot hold together (every contact must push ten times the
    weight) are relaxed tick by tick, named in the log, and the execution goes on
    under the simulator's judgement instead of stopping at the controller."""
    robot, scene = walk
    config = ControllerConfig(min_normal_force=10 * robot.mass * 9.81)
    result = execute_plan(MujocoSim(robot, scene), walk_plan, controller_config=config)
    relaxed = [families for families in result.log["relaxed"] if families]
    assert len(relaxed) > 0.9 * len(result.log["t"])
    assert all("normal-force bounds" in families for families in relaxed)
    assert all(result.log["qp_ok"])
    assert not result.reason.startswith("controller")


def test_relaxation_leaves_a_feasible_qp_alone(walk, walk_plan: Plan) -> None:
    """The default execution of the walk needs no relaxation: the relaxed QP is a
    fallback, not the controller."""
    robot, scene = walk
    result = execute_plan(MujocoSim(robot, scene), walk_plan)
    assert result.success, result.reason
    assert sum(bool(families) for families in result.log["relaxed"]) == 0


def test_bad_plans_are_refused_before_anything_moves(walk, walk_plan: Plan) -> None:
    robot, scene = walk
    sim = MujocoSim(robot, scene)
    other_robot = dataclasses.replace(walk_plan, robot="talos")
    with pytest.raises(InvalidStanceError, match="the plan is for robot 'talos'"):
        execute_plan(sim, other_robot)
    other_scene = dataclasses.replace(walk_plan, scene="stairs")
    with pytest.raises(InvalidStanceError, match="the plan is for scene 'stairs'"):
        execute_plan(sim, other_scene)
    with pytest.raises(
        InvalidStanceError, match=r"stances\[1\]: differs from stances\[0\] by 2 contacts"
    ):
        dataclasses.replace(
            walk_plan,
            stances=[walk_plan.stances[0], walk_plan.stances[2], *walk_plan.stances[2:]],
        )
    sim.data.qvel[0] = np.nan
    with pytest.raises(InvalidConfigurationError, match="NaN"):
        execute_plan(sim, walk_plan)
    mujoco.mj_resetData(sim.model, sim.data)


def test_a_gripper_closes_with_the_hand_on_its_surface() -> None:
    """The stairs plan's first grasp (a hand on the handrail), executed: the weld closes
    with the hand on the rail's face, within the grasp tolerance of the surface and
    flat on it, not where the swing's reference was when the descent began."""
    scene = load_scene("stairs")
    robot = load_robot(scene.robot)
    plan = StanceSearch(robot, scene).plan(time_limit=60.0)
    assert plan is not None
    step = next(
        i
        for i, stance in enumerate(plan.stances)
        if any(scene.surfaces[c.env_surface].graspable for c in stance)
    )
    short = dataclasses.replace(
        plan,
        stances=plan.stances[: step + 1],
        configurations=plan.configurations[: step + 1],
        moves=plan.moves[:step],
    )
    sim = MujocoSim(robot, scene)
    result = execute_plan(sim, short)
    assert result.success, result.reason
    (grasp,) = [c for c in short.stances[step] if scene.surfaces[c.env_surface].graspable]
    assert grasp.robot_surface in sim.grasped
    data = robot.model.createData()
    pin.framesForwardKinematics(robot.model, data, sim.configuration())
    surface = robot.surfaces[grasp.robot_surface]
    pose = data.oMf[robot.model.getFrameId(surface.frame)] * surface.placement
    _, off_plane, tilt = scene.surfaces[grasp.env_surface].from_world(
        pose.translation, pose.rotation
    )
    tolerance = FSMConfig().grasp_tolerance
    assert abs(off_plane) < tolerance
    assert tilt < 10 * tolerance


def test_held_links_keep_no_distance_to_the_scene() -> None:
    """A held contact's link moves with its contact only: it has no damper pair with the
    scene (a sole by the next slab), while its self pairs and every other body's stay."""
    scene = load_scene("stairs")
    robot = load_robot(scene.robot)
    contacts = list(scene.start)
    free = CollisionConstraints(robot, scene, contacts)
    held = CollisionConstraints(robot, scene, contacts, held=["left_foot"])
    frame = robot.model.frames[robot.model.getFrameId(robot.surfaces["left_foot"].frame)]
    bodies = free.robot_bodies
    dropped = set(free.env_pairs) - set(held.env_pairs)
    assert dropped
    assert all(bodies[i].joint == frame.parentJoint for i, _ in dropped)
    assert set(held.env_pairs) == {
        p for p in free.env_pairs if bodies[p[0]].joint != frame.parentJoint
    }
    assert held.self_pairs == free.self_pairs


def test_a_failure_names_its_step_its_move_and_what_went_wrong(walk, walk_plan: Plan) -> None:
    """On ice (MuJoCo friction 0.02 against the plan's 0.8) the execution stops with a
    reason that a user can act on: the step, its move, and the body or constraint."""
    robot, scene = walk
    sim = MujocoSim(robot, scene)
    sim.model.geom_friction[:, 0] = 0.02
    result = execute_plan(sim, walk_plan)
    assert not result.success
    assert re.match(
        r"step \d+ \((add \w+ on \w+|remove \w+)\): .*(slipped|fell|hit|no touchdown|stayed)",
        result.reason,
    ), result.reason


def test_a_touchdown_counts_only_on_the_target_surface(walk, walk_plan: Plan) -> None:
    """A sole pressing on its way (a nosing, a riser) has not landed: the FSM takes a
    touchdown only with the body's polygon on its target surface's plane, its centre
    over the polygon. At the start both soles lie on the floor; raised 5 cm, or checked
    against another surface of the stairs, they do not."""
    robot, scene = walk
    controller = WholeBodyController(robot, scene)
    fsm = ContactFSM(controller, scene, walk_plan)
    v = np.zeros(robot.model.nv)
    on_floor = Contact("right_foot", "floor", None, "free")
    assert fsm._landed_on(controller.state(scene.q_start, v), on_floor)
    raised = scene.q_start.copy()
    raised[2] += 0.05
    assert not fsm._landed_on(controller.state(raised, v), on_floor)
    stairs = load_scene("stairs")
    on_stairs = ContactFSM(controller, stairs, walk_plan)
    state = controller.state(stairs.q_start, v)
    assert on_stairs._landed_on(state, on_floor)
    assert not on_stairs._landed_on(state, Contact("right_foot", "step_1", None, "free"))


def test_a_relaxed_qp_the_first_solvers_fail_is_solved() -> None:
    """A relaxed QP recorded mid-execution (stairs seed 219, step 21, a hand on the
    handrail) that DAQP and ProxQP fail: the fallback solves it, on its hard rows (the
    equations of motion, the fixed contacts, friction), instead of ending the execution."""
    scene = load_scene("walk")
    controller = WholeBodyController(load_robot(scene.robot), scene)
    with np.load(Path(__file__).parent / "data" / "relaxed_qp.npz") as data:
        problem = DenseQP(*(data[k] for k in DenseQP._fields))
        names = [str(name) for name in data["families"]]
        families = {k: Constraint(data[f"G{i}"], data[f"h{i}"]) for i, k in enumerate(names)}
        nv = int(data["nv"])
    assert solve_dense_qp(problem, "daqp") is None
    x, relaxed = controller._least_violation(problem, families, nv)
    assert x is not None and relaxed
    np.testing.assert_allclose(problem.A @ x, problem.b, atol=1e-6)
    assert np.all(families["friction"].G @ x <= families["friction"].h + 1e-6)


def test_a_crawls_four_pads_hold_though_their_rows_are_dependent() -> None:
    """On all fours, the fixed-contact rows (eq. 28) of G1's knees and forearms are
    dependent (loops through both legs and arms): with the drift of a moving body their
    right-hand sides disagree and the rows alone have no solution. The controller keeps
    their least-squares consistent part: the QP solves, and its q̈ meets the contact rows
    with the least residual any q̈ can (checked by an independent least squares)."""
    scene = load_scene("crawl", seed=0)
    robot = load_robot(scene.robot)
    controller = _standing(robot, scene)
    controller.tasks[0].target = robot.com(scene.q_start) + np.array([0.02, 0.01, 0.0])
    v = np.random.default_rng(3).normal(0.0, 0.05, robot.model.nv)
    state = controller.state(scene.q_start, v)
    cfg = controller.config
    rows = [c.rows(state, cfg.contact_damping, cfg.contact_press) for c in controller.contacts]
    A = np.vstack([r.A for r in rows])
    b = np.concatenate([r.b for r in rows])
    assert np.linalg.matrix_rank(A) < len(A)
    best = np.linalg.lstsq(A, b, rcond=None)[0]
    assert np.linalg.norm(A @ best - b) > 1e-6  # the rows as they are: no solution
    output = controller.solve(scene.q_start, v, state)
    assert output.success, output.status
    residual = A @ output.qdd - b
    assert np.linalg.norm(residual) <= np.linalg.norm(A @ best - b) + 1e-6
    assert np.linalg.norm(A.T @ residual) <= 1e-6 * np.linalg.norm(A) * np.linalg.norm(b)
    _check_output(robot, scene, output)


def test_a_rolling_pad_is_held_by_its_centre_with_one_force_there() -> None:
    """A knee's pad (``rolling``) is a point contact: three rows, the linear acceleration
    of its centre, and one force acting at the centre: its generalized force is
    :math:`J_c^\\top f` with :math:`J_c` the centre's translation Jacobian, here by
    central differences of the centre's world position."""
    scene = load_scene("crawl", seed=0)
    robot = load_robot(scene.robot)
    assert robot.surfaces["left_knee"].rolling and not robot.surfaces["left_foot"].rolling
    contact = ControlContact("left_knee", scene.surfaces["floor"], rolling=True).bind(
        robot, "H", 4, support_scale=0.6
    )
    assert contact.vertex_count == 1
    q = scene.q_start
    controller = WholeBodyController(robot, scene)
    state = controller.state(q, np.zeros(robot.model.nv))
    rows = contact.rows(state, damping=0.0)
    assert rows.A.shape == (3, robot.model.nv)
    model, data, eps = robot.model, robot.model.createData(), 1e-6

    def centre(x: np.ndarray) -> np.ndarray:
        pin.framesForwardKinematics(model, data, x)
        return robot.surface_placement(data, "left_knee").translation.copy()

    J_c = np.column_stack(
        [
            (centre(pin.integrate(model, q, eps * e)) - centre(pin.integrate(model, q, -eps * e)))
            / (2 * eps)
            for e in np.eye(model.nv)
        ]
    )
    z = np.array([1.0, -2.0, 50.0])  # H-form: the world force's components
    force = contact.force_map @ z
    np.testing.assert_allclose(rows.generalized_forces @ z, J_c.T @ force, atol=1e-5)
    # the rows are the centre's motion, in the pad's frame
    centre(q)
    R = robot.surface_placement(data, "left_knee").rotation
    np.testing.assert_allclose(R @ rows.A, J_c, atol=1e-5)


def test_a_released_body_rests_until_its_swing(walk, walk_plan: Plan) -> None:
    """A body released at one step and added at the next (a sole lifted, then stepped)
    holds where it rests through the next step's weight shift, until its swing starts
    (left to the configuration task, a crawl's free knee swung its foot 10 cm aside)."""
    robot, scene = walk
    sim = MujocoSim(robot, scene)
    poses: list[dict[str, np.ndarray]] = []
    starts: dict[int, int] = {}
    result = execute_plan(
        sim,
        walk_plan,
        on_tick=lambda s, t: poses.append(
            {n: s.surface_pose(n)[0].copy() for n in ("left_foot", "right_foot")}
        ),
        on_step=lambda step, _: starts.setdefault(step, len(poses)),
    )
    assert result.success, result.reason
    checked = 0
    for step in range(2, len(walk_plan.stances)):
        added, removed = walk_plan.moves[step - 1], walk_plan.moves[step - 2]
        if not (
            isinstance(added, AddContact)
            and isinstance(removed, RemoveContact)
            and added.robot_surface == removed.robot_surface
        ):
            continue
        ticks = range(starts[step], starts.get(step + 1, len(poses)))
        shifting = [k for k in ticks if result.log["state"][k] == "move_com"]
        where = np.array([poses[k][added.robot_surface] for k in shifting])
        assert np.linalg.norm(where - where[0], axis=1).max() < 2e-3, step
        checked += 1
    assert checked >= 2


def test_a_released_body_that_cannot_rest_leaves_its_rest(
    walk, walk_plan: Plan, monkeypatch: pytest.MonkeyPatch
) -> None:
    """Where no balanced posture keeps a released body where it rests (the pre-swing
    solve fails with it there: a trailing sole below a step up, its ankle at its limit,
    pivoted on its toe and propped the robot), the FSM lets it go as the COM starts to
    move: neither held nor resting (the collision dampers see it), and the plan still
    executes. Here every solve with a resting body is made to fail."""
    robot, scene = walk
    balanced = ContactFSM._balanced

    def without_rests(self, contacts, guide):
        if any(c.kind is ContactKind.ZERO_FORCE for c in contacts):
            return None
        return balanced(self, contacts, guide)

    monkeypatch.setattr(ContactFSM, "_balanced", without_rests)
    machines: list[ContactFSM] = []
    start = ContactFSM.__init__

    def recorded(self, *args, **kwargs) -> None:
        start(self, *args, **kwargs)
        machines.append(self)

    monkeypatch.setattr(ContactFSM, "__init__", recorded)
    shifting: list[tuple[str, bool]] = []

    def look(sim: MujocoSim, t: float) -> None:
        fsm = machines[0]
        added, _ = fsm._change() if not fsm.done else (None, None)
        if fsm.state == "move_com" and added is not None:
            name = added.robot_surface
            shifting.append((name, name in fsm._holds or name in fsm.touching))

    result = execute_plan(MujocoSim(robot, scene), walk_plan, on_tick=look)
    assert result.success, result.reason
    assert len({name for name, _ in shifting}) == 2  # both soles stepped
    assert not any(kept for _, kept in shifting)


def test_a_stance_on_rolling_pads_loads_each_contact_as_the_planner_does() -> None:
    """On a stance borne on a rolling pad, every unilateral contact takes at least the
    planner's ``pad_least_force`` m g along its normal, as the plan's transition
    configurations do: the COM pushed over the other pads, the bound binds (left to
    the QP, a crawl's knee took nothing, lifted off its pad and slid). On the same
    bodies held as patches (no rolling pad) the QP may unload a contact entirely."""
    scene = load_scene("crawl", seed=0)
    robot = load_robot(scene.robot)
    contacts = [
        c.with_kind("zero_force") if c.robot_surface == "left_forearm" else c for c in scene.start
    ]
    q = solve_ik_statics(robot, scene, contacts, scene.q_start).q
    v = np.zeros(robot.model.nv)
    least = CAPABILITIES.pad_least_force * robot.mass * 9.81
    normal = scene.surfaces["floor"].normal

    def normal_forces(shift: list[float], rolling: bool) -> list[float]:
        controller = WholeBodyController(robot, scene)
        held = [c for c in contacts if c.kind is ContactKind.FIXED]
        controller.set_contacts(
            [ControlContact(c.robot_surface, scene.surfaces[c.env_surface], rolling=rolling)
             for c in held]
        )  # fmt: skip
        target = robot.com(q) + np.array(shift)
        controller.tasks = [ComTask(target), PostureTask(q), AngularMomentumTask()]
        output = controller.solve(q, v, controller.state(q, v))
        assert output.success, output.status
        return [float(f.sum(axis=0) @ normal) for f in output.forces.values()]

    for shift in ([-0.1, 0.0, 0.0], [0.0, 0.1, 0.0], [0.1, -0.1, 0.0]):
        on_pads = normal_forces(shift, rolling=True)
        assert len(on_pads) == 3 and min(on_pads) >= least * (1 - 1e-6)
        assert min(on_pads) <= least * (1 + 1e-3)  # it binds
    assert min(normal_forces([-0.1, 0.0, 0.0], rolling=False)) < 1.0
