"""IK-and-statics: solutions checked by an independent verifier, Jacobians by finite differences."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pinocchio as pin
import pytest

from mc_gym.contact import in_friction_cone
from mc_gym.exceptions import InvalidConfigurationError, InvalidStanceError
from mc_gym.planning import Contact, ContactKind, IKStaticsConfig, StaticsResult, solve_ik_statics
from mc_gym.planning.ik_statics_problem import Evaluation, IKStaticsProblem
from mc_gym.robots import CAPABILITIES, Robot, load_robot
from mc_gym.scenes import Scene, load_scene
from mc_gym.sim import MujocoSim
from tests.conftest import on_surface_points

_SIMS: dict[tuple[str, int | None, str], MujocoSim] = {}


def mujoco_penetration(robot, scene, contacts, q: np.ndarray) -> float:
    """Deepest robot-scene penetration MuJoCo finds at q [m], contact links excepted.

    A contact link (and the link before it) may touch the surface of its contact.
    """
    key = (scene.source, scene.seed, robot.name)
    if key not in _SIMS:
        _SIMS[key] = MujocoSim(robot, scene)
    sim = _SIMS[key]
    sim.set_configuration(q)
    model = robot.model
    allowed = set()
    for contact in contacts:
        joint = model.frames[
            model.getFrameId(robot.surfaces[contact.robot_surface].frame)
        ].parentJoint
        allowed |= {(j, f"surface_{contact.env_surface}") for j in (joint, model.parents[joint])}
    deepest = 0.0
    for k in range(sim.data.ncon):
        c = sim.data.contact[k]
        names = [sim.model.geom(g).name for g in (c.geom1, c.geom2)]
        bodies = [sim.model.body(sim.model.geom_bodyid[g]).name for g in (c.geom1, c.geom2)]
        scene_side = [n.startswith(("surface_", "obstacle_")) for n in names]
        if scene_side.count(True) != 1:
            continue
        robot_body = bodies[scene_side.index(False)]
        joint = model.frames[model.getFrameId(robot_body)].parentJoint
        if (joint, names[scene_side.index(True)]) in allowed:
            continue
        deepest = max(deepest, -float(c.dist))
    return deepest


def verify(robot, scene, contacts, result: StaticsResult, tol: float = 1e-3) -> None:
    """Recompute every constraint from (q, world forces) with pinocchio and MuJoCo, independently."""
    model, data, q = robot.model, robot.model.createData(), result.q
    assert np.all(q[7:] >= model.lowerPositionLimit[7:] - 1e-7)
    assert np.all(q[7:] <= model.upperPositionLimit[7:] + 1e-7)
    pin.forwardKinematics(model, data, q)
    pin.updateFramePlacements(model, data)
    pin.computeJointJacobians(model, data, q)
    tau = pin.computeGeneralizedGravity(model, data, q).copy()
    weight = robot.mass * 9.81
    for contact in contacts:
        surface = scene.surfaces[contact.env_surface]
        vertices = robot.surface_vertices(data, contact.robot_surface)
        placement = robot.surface_placement(data, contact.robot_surface)
        bilateral = robot.surfaces[contact.robot_surface].bilateral and surface.graspable
        rolling = robot.surfaces[contact.robot_surface].rolling and not bilateral
        # geometry: a rolling pad on its centre, tilted at most pad_tilt
        points = on_surface_points(robot, data, contact.robot_surface)
        assert np.abs((points - surface.center) @ surface.normal).max() < tol
        tilt = np.cos(CAPABILITIES.pad_tilt) if rolling else 1.0
        assert placement.rotation[:, 2] @ surface.normal < -tilt + tol
        if contact.kind is ContactKind.FREE:
            inside = placement.translation if bilateral or rolling else vertices
            assert surface.contains(inside, margin=-tol)
        else:
            position, rotation = surface.to_world(contact.pose)
            assert np.allclose(placement.translation, position, atol=tol)
            if not rolling:  # a rolling pad turns and tilts about its centre
                assert np.allclose(placement.rotation, rotation, atol=tol)
        forces = result.forces[contact.robot_surface]
        if contact.kind is ContactKind.ZERO_FORCE:
            assert np.allclose(forces, 0.0)
        frame = robot.surfaces[contact.robot_surface].frame
        joint = model.frames[model.getFrameId(frame)].parentJoint
        J = pin.getJointJacobian(model, data, joint, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)
        origin = data.oMi[joint].translation
        for vertex, force in zip(vertices, forces, strict=True):
            if not bilateral and np.linalg.norm(force) > 1e-3:  # [N]: round-off below
                # the solver's friction tolerance is 1e-6 m g on its pyramid
                assert in_friction_cone(force, surface.normal, surface.mu, tol=1e-5 * weight)
            r = vertex - origin
            J_point = (
                J[:3] - np.array([[0, -r[2], r[1]], [r[2], 0, -r[0]], [-r[1], r[0], 0]]) @ J[3:]
            )
            tau -= J_point.T @ force
    assert np.abs(tau[:6]).max() < 1e-3 * weight, "Newton-Euler balance"
    assert np.all(np.abs(tau[6:]) <= model.effortLimit[6:] + 1e-2), "torque limits"
    assert mujoco_penetration(robot, scene, contacts, q) < 2e-3, "penetration in MuJoCo"


@pytest.fixture(scope="module")
def walk():
    return load_robot("g1"), load_scene("walk")


def _feet(scene):
    return {c.robot_surface: c for c in scene.start}


@pytest.mark.parametrize("solver", ["daqp", "proxqp"])
def test_double_support_and_weight_shift(walk, solver: str) -> None:
    """Both feet fixed, then the right foot turned ĉ: all weight on the left foot."""
    robot, scene = walk
    feet = _feet(scene)
    config = IKStaticsConfig(solver=solver)
    for contacts in (
        [feet["left_foot"], feet["right_foot"]],
        [feet["left_foot"], feet["right_foot"].with_kind("zero_force")],
    ):
        result = solve_ik_statics(robot, scene, contacts, scene.q_start, config=config)
        assert result.success, result.reason
        verify(robot, scene, contacts, result)
    assert result.forces["left_foot"].sum(axis=0)[2] == pytest.approx(robot.mass * 9.81, rel=1e-3)


def _right_step(walk, target, config: IKStaticsConfig | None = None) -> np.ndarray:
    """Solve a free right foot (c̄) towards ``target`` on the floor, left foot fixed;
    check the solution (independent verifier) and return where the foot landed."""
    robot, scene = walk
    contacts = [_feet(scene)["left_foot"], Contact("right_foot", "floor", None, "free")]
    result = solve_ik_statics(robot, scene, contacts, scene.q_start, target, config=config)
    assert result.success, result.reason
    verify(robot, scene, contacts, result)
    data = robot.model.createData()
    pin.framesForwardKinematics(robot.model, data, result.q)
    placement = robot.surface_placement(data, "right_foot")
    pose, _, _ = scene.surfaces["floor"].from_world(placement.translation, placement.rotation)
    return np.asarray(pose)


def test_step_reaches_its_target(walk) -> None:
    """A free right foot (c̄) lands on the floor near its target pose (obj₁'s β term)."""
    x, y, yaw = _feet(walk[1])["right_foot"].pose
    pose = _right_step(walk, (x + 0.15, y, yaw))
    assert np.hypot(pose[0] - (x + 0.15), pose[1] - y) < 0.05


def _joint(robot: Robot, name: str) -> int:
    return robot.model.joints[robot.model.getJointId(name)].idx_q


def test_the_default_guide_rests_the_free_arms_and_waist(walk) -> None:
    """With ``free_limbs_at_rest`` and no ``q_guide``, the joints that carry no contact
    and lie on no leg are guided to the standing posture: both arms and the waist while
    only the feet hold; with a hand on a surface its arm and the waist keep
    ``q_init``'s, the other arm rests; the legs keep ``q_init``'s. Solved from a start
    with a shoulder raised, the free arm comes down (and stays up by default)."""
    from mc_gym.planning.rest_guide import rest_guide

    robot, scene = walk
    q = scene.q_start.copy()
    names = [robot.model.names[j] for j in range(2, robot.model.njoints)]
    for name in names:
        q[_joint(robot, name)] += 0.3
    home, feet = robot.q_home, list(scene.start)
    hand = Contact("right_hand", "floor", (0.3, -0.3, 0.0))
    for contacts, held in ((feet, ()), ([*feet, hand], ("waist", "right_"))):
        guide = rest_guide(robot, contacts, q)
        np.testing.assert_array_equal(guide[:7], q[:7])
        for name in names:
            i = _joint(robot, name)
            leg = any(part in name for part in ("hip", "knee", "ankle"))
            rests = not leg and not any(name.startswith(h) for h in held)
            assert guide[i] == (home[i] if rests else q[i]), name
    raised = scene.q_start.copy()
    shoulder = _joint(robot, "left_shoulder_pitch_joint")
    raised[shoulder] = home[shoulder] - 1.0
    for rest, expected in ((True, home[shoulder]), (False, raised[shoulder])):
        config = IKStaticsConfig(free_limbs_at_rest=rest)
        result = solve_ik_statics(robot, scene, feet, raised, config=config)
        assert result.success, result.reason
        assert result.q[shoulder] == pytest.approx(expected, abs=0.05)


def test_the_pelvis_yaw_has_its_own_weight(walk) -> None:
    """The α term weighs the free flyer's turn about its own z axis by
    ``base_yaw_weight`` (``base_weight`` when None) and the rest of it by
    ``base_weight``: from a start whose pelvis is turned 0.4 rad over the fixed feet
    (the hips' yaw taking the turn), the solution turns the pelvis back less with the
    yaw's weight high than with it at the base's."""
    robot, scene = walk
    feet = list(scene.start)
    q = scene.q_start.copy()
    turn = pin.SE3(pin.utils.rpyToMatrix(0.0, 0.0, 0.4), np.zeros(3))
    q[:7] = pin.SE3ToXYZQUAT(pin.XYZQUATToSE3(q[:7]) * turn)
    for side in ("left", "right"):
        q[_joint(robot, f"{side}_hip_yaw_joint")] -= 0.4
    yaws = []
    for weight in (None, 10.0):
        config = IKStaticsConfig(base_yaw_weight=weight, free_limbs_at_rest=False)
        result = solve_ik_statics(robot, scene, feet, q, q_guide=q, config=config)
        assert result.success, result.reason
        rotation = pin.XYZQUATToSE3(result.q[:7]).rotation
        yaws.append(float(np.arctan2(rotation[1, 0], rotation[0, 0])))
    start = float(np.arctan2(*pin.XYZQUATToSE3(q[:7]).rotation[[1, 0], 0]))
    assert abs(yaws[1] - start) < abs(yaws[0] - start)


def test_joint_margin_keeps_every_joint_inside_its_limits(walk) -> None:
    """With ``joint_margin`` the solution keeps every joint that far inside its limits,
    even from a start with an elbow on its limit (the controller's joint-limit dampers
    keep a security distance: the whole-body FSM re-solves its targets with one)."""
    robot, scene = walk
    model = robot.model
    feet = _feet(scene)
    contacts = [feet["left_foot"], feet["right_foot"]]
    q = scene.q_start.copy()
    elbow = model.joints[model.getJointId("left_elbow_joint")].idx_q
    q[elbow] = model.upperPositionLimit[elbow]
    margin = 0.05
    result = solve_ik_statics(
        robot, scene, contacts, q, config=IKStaticsConfig(joint_margin=margin)
    )
    assert result.success, result.reason
    verify(robot, scene, contacts, result)
    inside = np.minimum(
        result.q[7:] - model.lowerPositionLimit[7:], model.upperPositionLimit[7:] - result.q[7:]
    )
    assert inside.min() >= margin - 1e-8
    assert result.q[elbow] == pytest.approx(model.upperPositionLimit[elbow] - margin, abs=1e-3)


def test_a_single_support_keeps_its_leg_off_the_joint_limits(walk) -> None:
    """On one force-bearing foot the joints of its leg keep ``balance_margin`` from their
    limits (the controller balances by them); the other joints keep ``joint_margin``.
    The case: the other sole set 0.5 m ahead without force (a long step's transition),
    where the stance ankle's roll otherwise ends on its joint margin."""
    robot, scene = walk
    model = robot.model
    feet = _feet(scene)
    x, y, yaw = feet["right_foot"].pose
    ahead = replace(feet["right_foot"], pose=(x + 0.5, y, yaw), kind=ContactKind.ZERO_FORCE)
    contacts = [feet["left_foot"], ahead]
    config = IKStaticsConfig(balance_margin=0.08)
    result = solve_ik_statics(robot, scene, contacts, scene.q_start, config=config)
    assert result.success, result.reason
    verify(robot, scene, contacts, result)
    lower, upper = model.lowerPositionLimit, model.upperPositionLimit
    for name in model.names[2:]:
        index = model.joints[model.getJointId(name)].idx_q
        inside = min(result.q[index] - lower[index], upper[index] - result.q[index])
        leg = name.startswith(("left_hip", "left_knee", "left_ankle"))
        assert inside >= (config.balance_margin if leg else config.joint_margin) - 1e-8, name


def _inside_scaled_sole(robot, q: np.ndarray, sole: str, point: np.ndarray, scale: float) -> bool:
    """Whether a horizontal point lies in the sole's polygon (at q, seen from above)
    shrunk about its vertex mean by ``scale``."""
    data = robot.model.createData()
    pin.framesForwardKinematics(robot.model, data, q)
    rs = robot.surfaces[sole]
    frame = data.oMf[robot.model.getFrameId(rs.frame)]
    corners = np.array([frame.act(v) for v in rs.vertices])[:, :2]
    corners = scale * corners + (1.0 - scale) * corners.mean(axis=0)
    centre = corners.mean(axis=0)
    order = np.argsort(np.arctan2(*(corners - centre).T[::-1]))
    ring = corners[order]
    edges = np.roll(ring, -1, axis=0) - ring
    cross = edges[:, 0] * (point[1] - ring[:, 1]) - edges[:, 1] * (point[0] - ring[:, 0])
    return bool(np.all(cross >= -1e-6))


def test_a_single_support_keeps_its_com_nearer_the_sole_centre(walk) -> None:
    """Shifting the weight onto the right foot (the left one unloaded), the COM comes
    over the right sole shrunk to ``single_support_scale`` (0.4), the swing's balancing
    room; with the two-contact ``support_scale`` (0.6) alone it stops just inside that
    one, outside the 0.4 sole (the minimal shift from the start posture)."""
    robot, scene = walk
    feet = _feet(scene)
    unloaded = replace(feet["left_foot"], kind=ContactKind.ZERO_FORCE)
    contacts = [unloaded, feet["right_foot"]]
    for scale, inside, outside in ((0.4, 0.4, None), (None, 0.6, 0.4)):
        config = IKStaticsConfig(single_support_scale=scale)
        result = solve_ik_statics(robot, scene, contacts, scene.q_start, config=config)
        assert result.success, result.reason
        verify(robot, scene, contacts, result)
        com = robot.com(result.q)[:2]
        assert _inside_scaled_sole(robot, result.q, "right_foot", com, inside + 1e-3)
        if outside is not None:
            assert not _inside_scaled_sole(robot, result.q, "right_foot", com, outside)


@pytest.mark.parametrize(("beta", "ahead"), [(1e4, 0.6), (1e4, 1.0), (1e5, 1.0)])
def test_a_strong_target_pull_keeps_the_foot_on_the_floor(walk, beta: float, ahead: float) -> None:
    """A target far ahead pulled hard (β = 1e4-1e5 /m²): the ℓ1 merit's penalty rises
    above the QP's multipliers, so the foot lands, as far forward as its leg allows, on
    the floor; a fixed penalty of 100 let the foot leave the floor towards the target
    and the solve stalled infeasible (contact geometry 6 cm off, or the balance)."""
    x, y, yaw = _feet(walk[1])["right_foot"].pose
    pose = _right_step(walk, (x + ahead, y, yaw), IKStaticsConfig(beta=beta))
    assert pose[0] > x + 0.2  # the step goes towards the target


@pytest.mark.parametrize(
    ("name", "free"),
    [
        ("stairs", ("left_foot", "step_1")),
        ("stairs", ("left_hand", "handrail")),
        ("wall_standup", ("right_hand", "wall")),
        ("wall_standup", ("left_hand", "floor")),
        ("ladder", ("right_hand", "rung_4")),
    ],
)
def test_scenario_transitions(name: str, free: tuple[str, str]) -> None:
    """Adding a contact from a scenario's start: a step up, a hand on a rail or a wall."""
    scene = load_scene(name)
    robot = load_robot(scene.robot)
    contacts = [c for c in scene.start if c.robot_surface != free[0]]
    contacts.append(Contact(free[0], free[1], None, "free"))
    result = solve_ik_statics(robot, scene, contacts, scene.q_start)
    assert result.success, result.reason
    verify(robot, scene, contacts, result)


@pytest.mark.parametrize("name", ["crawl", "wall_standup"])
def test_start_stances_are_solved_in_place(name: str) -> None:
    """Knees and forearms, a seat and feet: the start stance itself is feasible."""
    scene = load_scene(name)
    robot = load_robot(scene.robot)
    result = solve_ik_statics(robot, scene, list(scene.start), scene.q_start)
    assert result.success, result.reason
    verify(robot, scene, list(scene.start), result)


def test_unreachable_contact_fails_with_a_reason(walk) -> None:
    """A foot fixed 2 m away cannot be reached: success False and the violated constraint
    (the SQP's, once the reach check that refuses it at once is off)."""
    robot, scene = walk
    feet = _feet(scene)
    x, y, yaw = feet["right_foot"].pose
    far = Contact("right_foot", "floor", (x + 2.0, y, yaw))
    config = IKStaticsConfig(reach_check=False)
    result = solve_ik_statics(robot, scene, [feet["left_foot"], far], scene.q_start, config=config)
    assert not result.success
    assert "contact geometry" in result.reason


def test_foot_placed_off_its_surface_fails(walk) -> None:
    """A fixed contact whose polygon leaves its surface is no contact: 'contact area'."""
    robot, scene = walk
    feet = _feet(scene)
    x, _, yaw = feet["right_foot"].pose
    edge = scene.surfaces["floor"].patch.local_vertices()[:, 1].min()  # floor's -y border
    off = Contact("right_foot", "floor", (x, edge, yaw))  # half the sole over the edge
    result = solve_ik_statics(robot, scene, [feet["left_foot"], off], scene.q_start)
    assert not result.success
    assert "contact area" in result.reason


def test_weight_off_a_forearm_while_crawling() -> None:
    """Crawling on knees and forearms, one forearm turned ĉ: the other three carry the
    robot. They are point contacts (rolling pads): each bearing pad takes at least
    ``pad_least_force`` of the weight along its normal, its forces are equal at its
    vertices (one force at the centre), and the verifier's geometry holds (centres on
    the floor, tilts within ``pad_tilt``)."""
    scene = load_scene("crawl")
    robot = load_robot(scene.robot)
    contacts = [
        c.with_kind("zero_force") if c.robot_surface == "left_forearm" else c for c in scene.start
    ]
    result = solve_ik_statics(robot, scene, contacts, scene.q_start)
    assert result.success, result.reason
    verify(robot, scene, contacts, result)
    weight = robot.mass * 9.81
    data = robot.model.createData()
    pin.framesForwardKinematics(robot.model, data, result.q)
    for contact in contacts:
        forces = result.forces[contact.robot_surface]
        np.testing.assert_allclose(forces, forces[:1].repeat(len(forces), 0), atol=1e-9)
        if contact.kind is ContactKind.FIXED:  # pressing along the pad's inward normal
            inward = -robot.surface_placement(data, contact.robot_surface).rotation[:, 2]
            least = CAPABILITIES.pad_least_force * weight
            assert float(forces.sum(axis=0) @ inward) >= least * (1 - 1e-4)


def test_two_rolling_pads_alone_are_refused() -> None:
    """One knee and one forearm down hold the COM only on the segment between them:
    the request is refused before any iteration, naming the pads."""
    scene = load_scene("crawl")
    robot = load_robot(scene.robot)
    contacts = [
        c.with_kind("zero_force") if c.robot_surface in ("left_forearm", "right_knee") else c
        for c in scene.start
    ]
    result = solve_ik_statics(robot, scene, contacts, scene.q_start)
    assert not result.success and result.iterations == 0
    assert result.reason == "point support: left_knee and right_forearm alone, a body needs three"


def test_standing_on_one_zero_force_foot_fails(walk) -> None:
    """Every contact ĉ: nothing can carry the weight, static equilibrium is the reason."""
    robot, scene = walk
    contacts = [c.with_kind("zero_force") for c in scene.start]
    result = solve_ik_statics(robot, scene, contacts, scene.q_start)
    assert not result.success
    assert "static equilibrium" in result.reason


def test_bad_requests(walk) -> None:
    """Unknown surfaces, forbidden pairs, malformed q_init: specific McGymErrors."""
    robot, scene = walk
    foot = next(iter(scene.start))
    with pytest.raises(InvalidStanceError, match=r"^unknown environment surface 'lava'$"):
        solve_ik_statics(robot, scene, [Contact("left_foot", "lava", (0, 0, 0))], scene.q_start)
    with pytest.raises(
        InvalidStanceError,
        match=r"^contact pair \('seat', 'floor'\) is not in scene.allowed_pairs$",
    ):
        solve_ik_statics(robot, scene, [Contact("seat", "floor", (0, 0, 0))], scene.q_start)
    with pytest.raises(InvalidConfigurationError, match=r"^q_init must have shape \(36,\)"):
        solve_ik_statics(robot, scene, [foot], scene.q_start[:-1])
    with pytest.raises(InvalidStanceError, match=r"^unknown robot surface 'tail'$"):
        solve_ik_statics(robot, scene, [Contact("tail", "floor", (0, 0, 0))], scene.q_start)
    # Non-finite values never reach the compiled core.
    broken = scene.q_start.copy()
    broken[9] = np.nan
    with pytest.raises(
        InvalidConfigurationError, match=r"^q_init must be finite, got nan at index 9$"
    ):
        solve_ik_statics(robot, scene, [foot], broken)
    with pytest.raises(
        InvalidConfigurationError, match=r"^q_guide must be finite, got nan at index 9$"
    ):
        solve_ik_statics(robot, scene, [foot], scene.q_start, q_guide=broken)
    with pytest.raises(
        InvalidStanceError, match=r"^Contact\.pose is required for a fixed contact$"
    ):
        solve_ik_statics(robot, scene, [Contact("left_foot", "floor")], scene.q_start)


@pytest.mark.parametrize("kind", ["fixed", "free"])
def test_constraint_jacobians_match_finite_differences(walk, kind: str) -> None:
    """Every equality and inequality Jacobian against central differences on the manifold."""
    robot, scene = walk
    feet = _feet(scene)
    right = feet["right_foot"] if kind == "fixed" else Contact("right_foot", "floor", None, "free")
    _check_jacobians(robot, scene, [feet["left_foot"], right])


def test_rolling_pad_jacobians_match_finite_differences() -> None:
    """The same for rolling pads (a crawl's knees placed, a forearm free): the centre's
    rows and the tilt bound."""
    scene = load_scene("crawl")
    robot = load_robot(scene.robot)
    contacts = [
        Contact(c.robot_surface, c.env_surface, None, "free")
        if c.robot_surface == "left_forearm"
        else c
        for c in scene.start
    ]
    assert all(robot.surfaces[c.robot_surface].rolling for c in contacts)
    _check_jacobians(robot, scene, contacts)


def _check_jacobians(robot, scene, contacts: list[Contact]) -> None:
    config = IKStaticsConfig(collisions=False)  # their rows come and go: tested below
    problem = IKStaticsProblem(robot, scene, contacts, scene.q_start, (0.0, 0.0, 0.0), config)
    rng = np.random.default_rng(0)
    q = pin.integrate(robot.model, scene.q_start, 0.05 * rng.normal(size=robot.model.nv))
    phi = problem.initial_forces() + 0.01 * rng.normal(size=problem.nf)
    base = problem.evaluate(q, phi)
    eps = 1e-6
    nv = robot.model.nv
    for index in range(nv + problem.nf):
        step = np.zeros(nv + problem.nf)
        step[index] = eps
        plus = problem.evaluate(pin.integrate(robot.model, q, step[:nv]), phi + step[nv:], False)
        minus = problem.evaluate(pin.integrate(robot.model, q, -step[:nv]), phi - step[nv:], False)
        fd_eq = (plus.eq - minus.eq) / (2 * eps)
        fd_ineq = (plus.ineq - minus.ineq) / (2 * eps)
        assert np.allclose(base.eq_jac[:, index], fd_eq, atol=1e-4, rtol=1e-3), index
        assert np.allclose(base.ineq_jac[:, index], fd_ineq, atol=1e-3, rtol=1e-3), index


def _central_differences(model, data, q: np.ndarray, value, eps: float) -> np.ndarray:
    """Central differences of ``value()`` (read after forward kinematics at q ± eps along
    each velocity coordinate, on the manifold), one column per coordinate."""
    columns = []
    for index in range(model.nv):
        step = np.zeros(model.nv)
        step[index] = eps
        ends = []
        for sign in (1.0, -1.0):
            pin.forwardKinematics(model, data, pin.integrate(model, q, sign * step))
            ends.append(np.array(value(), dtype=float))
        columns.append((ends[0] - ends[1]) / (2 * eps))
    return np.column_stack(columns)


def test_free_contact_pose_on_its_surface(walk) -> None:
    """The β term's (x, y, yaw) of a free foot is EnvSurface.from_world's; its Jacobian
    matches central differences — the position rows anywhere, the yaw row where the foot
    is flat on the floor (the base moved in the plane and turned about the vertical)."""
    robot, scene = walk
    feet = _feet(scene)
    free = Contact("right_foot", "floor", None, "free")
    problem = IKStaticsProblem(
        robot, scene, [feet["left_foot"], free], scene.q_start, (0.0, 0.0, 0.0), IKStaticsConfig()
    )
    term = problem.target_term
    model, data = robot.model, problem.data
    rng = np.random.default_rng(1)
    tilted = pin.integrate(model, scene.q_start, 0.2 * rng.normal(size=model.nv))
    flat = scene.q_start.copy()  # the whole robot turned about a vertical axis and moved
    shift = pin.SE3(pin.utils.rpyToMatrix(0.0, 0.0, 0.7), np.array([0.3, -0.2, 0.0]))
    flat[:7] = pin.SE3ToXYZQUAT(shift * pin.XYZQUATToSE3(flat[:7]))
    for q, yaw_tol in ((tilted, None), (flat, 1e-3)):  # the start's soles: flat to 1e-4 rad
        pin.computeJointJacobians(model, data, q)
        pose, jacobian = problem.pose_on_surface()
        placement = term.pose(data)
        expected, _, _ = scene.surfaces["floor"].from_world(
            placement.translation, placement.rotation
        )
        assert np.allclose(pose, expected, atol=1e-12)
        differences = _central_differences(
            model, data, q, lambda: problem.pose_on_surface(False)[0], 1e-6
        )
        assert np.allclose(jacobian[:2], differences[:2], atol=1e-6)
        if yaw_tol is not None:
            assert np.allclose(jacobian[2], differences[2], atol=yaw_tol)


def test_collision_jacobians_match_finite_differences(walk) -> None:
    """Distance gradients from witness points against central differences, fixed pairs."""
    from mc_gym.planning.collision_constraints import CollisionConstraints

    robot, scene = walk
    constraints = CollisionConstraints(robot, scene, list(scene.start), activation=0.1)
    model, data = robot.model, robot.model.createData()
    rng = np.random.default_rng(1)
    q = pin.integrate(model, scene.q_start, 0.05 * rng.normal(size=model.nv))
    pin.forwardKinematics(model, data, q)
    pin.computeJointJacobians(model, data, q)
    pairs = constraints.active_pairs(data)
    assert len(pairs) > 5
    assert {is_self for _, _, is_self in pairs} == {False, True}  # both kinds of rows
    _, G = constraints.evaluate_pairs(data, pairs, True)
    differences = _central_differences(  # GJK's tolerance (~1e-8 m) would swamp eps < 1e-4
        model, data, q, lambda: constraints.evaluate_pairs(data, pairs, False)[0], 1e-4
    )
    assert np.allclose(G, differences, atol=2e-3)


def test_broad_phase_keeps_every_pair_within_activation(walk) -> None:
    """Every self pair that coal finds within ``activation`` is kept by the box and
    oriented-box bounds, over random (colliding and free) postures; the bounds leave
    most of the far pairs out."""
    from mc_gym.planning.collision_constraints import CollisionConstraints

    robot, scene = walk
    constraints = CollisionConstraints(robot, scene, list(scene.start), activation=0.03)
    every = [(a, b, True) for a, b in constraints.self_pairs]
    _, kept_total = _broad_phase_counts(constraints, every, scene.q_start, 0.6, seed=2)
    assert kept_total < 0.2 * 20 * len(every)


@pytest.mark.parametrize("name", ["walk", "cargo_bay", "car_ingress"])
def test_broad_phase_keeps_every_scene_pair_within_activation(name: str) -> None:
    """Every robot-scene pair that coal finds within ``activation`` is kept by the box
    and oriented-box bounds (tilted and rotated bodies included), over random postures
    about the start."""
    from mc_gym.planning.collision_constraints import CollisionConstraints

    scene = load_scene(name)
    robot = load_robot(scene.robot)
    constraints = CollisionConstraints(robot, scene, list(scene.start), activation=0.03)
    every = [(i, j, False) for i, j in constraints.env_pairs]
    near_total, _ = _broad_phase_counts(constraints, every, scene.q_start, 0.4, seed=4)
    assert near_total > 0


def _broad_phase_counts(constraints, every, q_start, spread: float, seed: int) -> tuple[int, int]:
    """Over 20 random postures about ``q_start``: every pair of ``every`` that coal finds
    within 0.03 m is kept by the broad phase (asserted); the counts of such pairs and of
    kept self pairs."""
    model = constraints.model
    data = model.createData()
    rng = np.random.default_rng(seed)
    near_total = kept_self = 0
    for _ in range(20):
        q = pin.integrate(model, q_start, spread * rng.normal(size=model.nv))
        pin.forwardKinematics(model, data, q)
        kept = set(constraints.active_pairs(data))
        g, _ = constraints.evaluate_pairs(data, every, False)
        near = {every[k] for k in np.flatnonzero(constraints.margin - g <= 0.03)}
        assert near <= kept
        near_total += len(near)
        kept_self += sum(p[2] for p in kept)
    return near_total, kept_self


def test_penetration_check_sees_a_sunk_robot(walk) -> None:
    """The verifier's MuJoCo check is not vacuous: 5 cm into the floor is seen (feet excepted)."""
    robot, scene = walk
    q = scene.q_start.copy()
    assert mujoco_penetration(robot, scene, list(scene.start), q) < 2e-3
    q[2] -= 0.05
    assert mujoco_penetration(robot, scene, list(scene.start), q) > 0.01


def _elastic_reference(evaluation, lower, upper) -> np.ndarray:
    """The elastic QP written out: one slack per row (free for equalities, non-negative
    for inequalities), penalty ½ w ‖s‖², solved by DAQP."""
    import qpsolvers

    from mc_gym.planning.qp_steps import ELASTIC_WEIGHT as w

    H, g = evaluation.cost_hess, evaluation.cost_grad
    A, b = evaluation.eq_jac, -evaluation.eq
    G, h = evaluation.ineq_jac, -evaluation.ineq
    n, m_eq, m_in = len(g), len(b), len(h)
    size = n + m_eq + m_in
    H_e = np.zeros((size, size))
    H_e[:n, :n] = H
    H_e[n:, n:] = w * np.eye(m_eq + m_in)
    g_e = np.concatenate([g, np.zeros(m_eq + m_in)])
    A_e = np.hstack([A, -np.eye(m_eq), np.zeros((m_eq, m_in))])
    G_e = np.hstack([G, np.zeros((m_in, m_eq)), -np.eye(m_in)])
    lower_e = np.concatenate([lower, np.full(m_eq, -1e9), np.zeros(m_in)])
    upper_e = np.concatenate([upper, np.full(m_eq + m_in, 1e9)])
    x = qpsolvers.solve_qp(H_e, g_e, G_e, h, A_e, b, lower_e, upper_e, solver="daqp")
    return np.asarray(x)[:n]


def _far_rung() -> tuple[Robot, Scene, IKStaticsProblem, Evaluation]:
    """The ladder's start with the right hand free for a far rung (rung_6): the robot,
    the scene, the problem and its evaluation at the start, whose linearised
    constraints cannot all hold in any trust region."""
    scene = load_scene("ladder")
    robot = load_robot(scene.robot)
    contacts = [c for c in scene.start if c.robot_surface != "right_hand"]
    contacts.append(Contact("right_hand", "rung_6", None, "free"))
    problem = IKStaticsProblem(robot, scene, contacts, scene.q_start, None, IKStaticsConfig())
    return robot, scene, problem, problem.evaluate(scene.q_start, problem.initial_forces())


def _daqp_step(steps, evaluation, bounds, mirrored=None):
    """The compiled DAQP step (``DaqpSteps``, its warm start carried by ``steps``) of an
    evaluation within ``bounds``, its mirrored rows those of the evaluation unless given:
    (step or None, multipliers or None)."""
    return steps.solve(
        evaluation.eq,
        evaluation.eq_jac,
        evaluation.ineq,
        evaluation.ineq_jac,
        evaluation.cost_grad,
        evaluation.cost_hess,
        *bounds,
        evaluation.mirrored if mirrored is None else mirrored,
    )


@pytest.mark.parametrize("form", ["soft", "slacks"])
def test_elastic_step_matches_the_written_out_elastic_qp(form: str) -> None:
    """A step whose linearised constraints cannot all hold (a far rung for the hand,
    inside a small trust region): the plain QP is infeasible, and the step (DAQP's soft
    constraints in the compiled core, or the explicit form with one slack per two-sided
    torque limit through qpsolvers) is the elastic QP's solution written out with one
    slack per row."""
    from mc_gym._ik_core import DaqpSteps
    from mc_gym.planning.qp_steps import elastic_step

    robot, scene, problem, evaluation = _far_rung()
    assert len(evaluation.mirrored) == robot.model.nv - 6  # one pair per joint torque
    lower, upper = problem.sqp().step_bounds(scene.q_start, 0.01)
    import qpsolvers

    plain = qpsolvers.solve_qp(
        evaluation.cost_hess,
        evaluation.cost_grad,
        evaluation.ineq_jac,
        -evaluation.ineq,
        evaluation.eq_jac,
        -evaluation.eq,
        lower,
        upper,
        solver="daqp",
    )
    assert plain is None
    if form == "soft":
        step, multipliers = _daqp_step(DaqpSteps(), evaluation, (lower, upper))
        assert multipliers is None  # an elastic step has none
    else:
        step = elastic_step(evaluation, lower, upper, "daqp")
    assert step is not None
    np.testing.assert_allclose(step, _elastic_reference(evaluation, lower, upper), atol=1e-6)


def test_recorded_requests_solve_as_recorded() -> None:
    """Every 45th of the tasks' recorded requests (benchmarks/data/ik_requests.npz, from
    the Python implementation before the compiled core; 40 across the nine tasks) solves
    as it did then, and every success passes the independent verifier. Requests with a
    rolling pad (a crawl's knees and forearms) are planned on another model since
    (point contacts that pivot): only their successes are checked."""
    from benchmarks import ik_requests

    requests = ik_requests.load()[::45]
    assert len({r.task for r in requests}) == 9
    compared = 0
    for request in requests:
        result = ik_requests.solve(request)
        robot, scene = ik_requests.task_scene(request.task, request.scene_seed)
        if not any(robot.surfaces[c.robot_surface].rolling for c in request.contacts):
            assert result.success == request.success, (request.task, result.reason)
            compared += 1
        if result.success:
            verify(robot, scene, request.contacts, result)
    assert compared >= 30


def test_the_compiled_core_refuses_objects_that_are_not_pinocchio_s() -> None:
    """The core takes pinocchio's own Model and Data; anything else is a TypeError
    naming what it expected."""
    from mc_gym._ik_core import StaticsProblem

    model = load_robot("g1").model
    with pytest.raises(TypeError, match=r"^expected pinocchio\.Data, got <class 'dict'>$"):
        StaticsProblem(
            model,
            {},
            [],
            0,
            True,
            1.0,
            np.zeros(model.nv - 6),
            np.zeros(model.nv - 6),
            np.zeros(model.nv - 6),
            0.0,
            np.zeros(model.nq),
            np.ones(model.nv),
            0.0,
            0.0,
            -1,
            np.zeros(3),
            np.eye(model.nv),
        )


def test_a_warm_started_elastic_step_is_the_cold_one() -> None:
    """The elastic QP started from the active set of another QP of the same rows (here
    the same request in a larger trust region) has the cold start's solution: the warm
    start saves iterations, not accuracy."""
    from mc_gym._ik_core import DaqpSteps

    _, scene, problem, evaluation = _far_rung()
    sqp = problem.sqp()
    small = sqp.step_bounds(scene.q_start, 0.01)
    cold, _ = _daqp_step(DaqpSteps(), evaluation, small)
    warm = DaqpSteps()
    assert len(warm.dual) == 0
    _daqp_step(warm, evaluation, sqp.step_bounds(scene.q_start, 0.05))
    assert np.count_nonzero(warm.dual) > 0  # a working set to start from
    warmed, multipliers = _daqp_step(warm, evaluation, small)
    assert multipliers is None and cold is not None and warmed is not None
    np.testing.assert_allclose(warmed, cold, atol=1e-6)


def test_after_an_infeasible_plain_qp_the_next_step_is_elastic() -> None:
    """A plain QP found infeasible is not tried again at the next iteration (consecutive
    linearisations are alike): that step is the elastic one, which on a feasible QP is
    the plain step up to the slacks' λ / w; the iteration after tries the plain QP
    again, multipliers and all."""
    from mc_gym._ik_core import DaqpSteps

    robot, ladder, far, infeasible = _far_rung()
    walk = load_scene("walk")
    near = IKStaticsProblem(robot, walk, list(walk.start), walk.q_start, None, IKStaticsConfig())
    feasible = near.evaluate(walk.q_start, near.initial_forces())
    bounds = near.sqp().step_bounds(walk.q_start, 0.1)
    plain, multipliers = _daqp_step(DaqpSteps(), feasible, bounds)
    assert plain is not None and multipliers is not None

    warm = DaqpSteps()
    far_bounds = far.sqp().step_bounds(ladder.q_start, 0.1)
    assert _daqp_step(warm, infeasible, far_bounds)[1] is None
    elastic, none = _daqp_step(warm, feasible, bounds)
    assert none is None and elastic is not None
    np.testing.assert_allclose(elastic, plain, atol=1e-6)  # a step of 0.035 here
    again, multipliers_again = _daqp_step(warm, feasible, bounds)
    assert multipliers_again is not None
    np.testing.assert_allclose(again, plain, atol=1e-9)


@pytest.mark.parametrize("radius", [0.1, 0.01])
def test_a_mirrored_pair_as_one_two_sided_row_is_the_same_qp(radius: float) -> None:
    """The compiled step puts each joint's torque limits |τ + J d| <= b (two rows of the
    evaluation) in one two-sided DAQP row: the plain step (the walk's start) and the
    elastic one (the far rung in a small trust region) are those of the rows apart, and
    a row's multiplier lands on the side it holds."""
    from mc_gym._ik_core import DaqpSteps

    walk = load_scene("walk")
    robot = load_robot(walk.robot)
    feet = _feet(walk)
    contacts = [feet["left_foot"], feet["right_foot"].with_kind("zero_force")]
    near = IKStaticsProblem(robot, walk, contacts, walk.q_start, None, IKStaticsConfig())
    cases = [(near, near.evaluate(walk.q_start, near.initial_forces()), walk.q_start)]
    _, ladder, far, infeasible = _far_rung()
    cases.append((far, infeasible, ladder.q_start))
    apart = np.zeros((0, 2), dtype=np.int32)
    for problem, evaluation, q in cases:
        bounds = problem.sqp().step_bounds(q, radius)
        merged, merged_multipliers = _daqp_step(DaqpSteps(), evaluation, bounds)
        split, split_multipliers = _daqp_step(DaqpSteps(), evaluation, bounds, apart)
        assert merged is not None and split is not None
        np.testing.assert_allclose(merged, split, atol=1e-7)
        assert (merged_multipliers is None) == (split_multipliers is None)
        if merged_multipliers is not None:
            np.testing.assert_allclose(merged_multipliers, split_multipliers, atol=1e-6)
