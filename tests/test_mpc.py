"""Centroidal MPC (chapter §5): linearized (§5.3), linearized centroidal (§5.5), nonlinear (§5.2).

Feasibility is checked by linear programs written here from the patches' vertices
and the inner friction pyramid (rays n ± μ/√2 t ± μ/√2 b), independent of the
constraints each formulation builds.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.optimize import linprog
from scipy.spatial import ConvexHull
from scipy.spatial.transform import Rotation

from mc_gym.contact import ContactPatch, contact_wrench_cone
from mc_gym.controllers import (
    LinearizedCentroidalMPC,
    LinearizedMPC,
    MpcConfig,
    MpcSolution,
    NonlinearCentroidalMPC,
)
from mc_gym.controllers.mpc import MpcHorizon
from mc_gym.controllers.mpc.centroidal_dynamics import centroidal_flow
from mc_gym.controllers.mpc.com_references import project_on_polygon
from mc_gym.controllers.mpc.phase_wrench_cone import phase_wrench_cone
from mc_gym.exceptions import InvalidConfigurationError, InvalidHorizonError
from tests.conftest import random_stance

MASS = 33.0
G = np.array([0.0, 0.0, -9.81])
FORMULATIONS = [LinearizedMPC, LinearizedCentroidalMPC, NonlinearCentroidalMPC]
WALL = np.column_stack([[0.0, 1.0, 0.0], [0.0, 0.0, -1.0], [-1.0, 0.0, 0.0]])  # normal -x


def foot(x: float, y: float, z: float = 0.0) -> ContactPatch:
    """A G1-like sole, 0.2 m x 0.1 m, flat."""
    return ContactPatch.rectangle([x, y, z], np.eye(3), 0.1, 0.05, 0.7)


LEFT, RIGHT = foot(0.0, 0.1), foot(0.0, -0.1)
LEFT_2, RIGHT_2 = foot(0.15, 0.1), foot(0.3, -0.1)
STEP = foot(0.25, -0.1, 0.1)  # a 10 cm step ahead of the right foot
HAND = ContactPatch.rectangle([0.45, -0.25, 1.0], WALL, 0.05, 0.05, 0.7)  # on a wall ahead
GRASP = ContactPatch.rectangle([0.35, 0.0, 1.0], np.eye(3), 0.02, 0.02, 0.7, bilateral=True)
COM = np.array([0.0, 0.0, 0.65])

SCENARIOS = {
    "weight_shift": ([([LEFT, RIGHT], 1.0), ([LEFT], 1.0)], [0.0, 0.1, 0.65]),
    "walk": (
        [
            ([LEFT, RIGHT], 1.0),
            ([RIGHT], 0.6),
            ([LEFT_2, RIGHT], 1.0),
            ([LEFT_2], 0.6),
            ([LEFT_2, RIGHT_2], 1.0),
        ],
        [0.225, 0.0, 0.65],
    ),
    "lean_on_grasp": (  # a gripper holds a bar ahead: the COM leaves the feet's support
        [([LEFT, RIGHT, GRASP], 1.0), ([LEFT, GRASP], 1.0)],
        [0.15, 0.05, 0.65],
    ),
    "step_up_hand_on_wall": (
        [([LEFT, RIGHT, HAND], 0.8), ([LEFT, HAND], 0.6), ([LEFT, STEP, HAND], 0.8)],
        [0.125, 0.0, 0.7],
    ),
}

_SOLUTIONS: dict[tuple[str, str], MpcSolution] = {}


def solved(cls: type, scenario: str) -> MpcSolution:
    """Solve a scenario once per formulation (module cache: the file stays fast)."""
    key = (cls.__name__, scenario)
    if key not in _SOLUTIONS:
        phases, target = SCENARIOS[scenario]
        _SOLUTIONS[key] = cls(MASS).solve(COM, np.zeros(3), phases, target)
    return _SOLUTIONS[key]


def vertex_rays(patch: ContactPatch) -> tuple[np.ndarray, np.ndarray]:
    """Points and unit rays (R*V, 3) of the inner friction pyramid at every vertex."""
    t, b, n = patch.rotation.T
    k = patch.mu / np.sqrt(2.0)
    if patch.bilateral:  # a grasp pulls and pushes: any force
        rays = np.vstack([np.eye(3), -np.eye(3)])
    else:
        rays = np.array([n + k * (sx * t + sy * b) for sx in (-1, 1) for sy in (-1, 1)])
        rays /= np.linalg.norm(rays, axis=1, keepdims=True)
    points = np.repeat(patch.vertices, len(rays), axis=0)
    return points, np.tile(rays, (len(patch.vertices), 1))


def feasible(A_eq: np.ndarray, b_eq: np.ndarray, tol: float = 1e-6) -> bool:
    """Whether some lambda >= 0 gives A_eq lambda = b_eq to ``tol`` relative to |b_eq| (HiGHS)."""
    scale = max(1.0, float(np.abs(b_eq).max()))
    A = np.vstack([A_eq, -A_eq]) / scale
    b = np.concatenate([b_eq, -b_eq]) / scale + tol
    result = linprog(np.zeros(A_eq.shape[1]), A_ub=A, b_ub=b, bounds=(0, None), method="highs")
    return result.status == 0


def resultant_generators(patches: list[ContactPatch], point: np.ndarray) -> np.ndarray:
    """(6, R) force and torque about ``point`` of each vertex ray."""
    columns = []
    for patch in patches:
        points, rays = vertex_rays(patch)
        columns.append(np.vstack([rays.T, np.cross(points - point, rays).T]))
    return np.hstack(columns)


def com_at(solution: MpcSolution, k: int, tau: float) -> np.ndarray:
    return solution.com[k] + tau * solution.com_vel[k] + 0.5 * tau**2 * solution.com_acc[k]


@pytest.mark.parametrize("scenario", list(SCENARIOS))
@pytest.mark.parametrize("cls", FORMULATIONS)
def test_reaches_target_at_rest(cls: type, scenario: str) -> None:
    """The plan starts at the current state, ends at the target at rest, and its knots
    integrate its piecewise-constant accelerations exactly."""
    solution = solved(cls, scenario)
    phases, target = SCENARIOS[scenario]
    assert solution.success, solution.reason
    assert solution.reason == ""
    assert solution.t[0] == 0.0
    assert solution.t[-1] == pytest.approx(sum(d for _, d in phases))
    np.testing.assert_allclose(solution.com[0], COM, atol=1e-9)
    np.testing.assert_allclose(solution.com[-1], target, atol=1e-6)
    np.testing.assert_allclose(solution.com_vel[-1], 0.0, atol=1e-6)
    h = np.diff(solution.t)[:, None]
    a, v, p = solution.com_acc, solution.com_vel, solution.com
    np.testing.assert_allclose(v[1:], v[:-1] + h * a, atol=1e-5)
    np.testing.assert_allclose(p[1:], p[:-1] + h * v[:-1] + 0.5 * h**2 * a, atol=1e-5)


@pytest.mark.parametrize("scenario", list(SCENARIOS))
def test_centroidal_accelerations_realisable_by_vertex_forces(scenario: str) -> None:
    """Linearized centroidal: along every interval (start, quarter, middle, end), some
    vertex forces in friction cones give m (a - g) with no torque at the COM (L_dot = 0)."""
    solution = solved(LinearizedCentroidalMPC, scenario)
    phases, _ = SCENARIOS[scenario]
    for k, h in enumerate(np.diff(solution.t)):
        patches = phases[solution.phase[k]][0]
        for tau in (0.0, 0.25 * h, 0.5 * h, h):
            point = com_at(solution, k, tau)
            wrench = np.concatenate([MASS * (solution.com_acc[k] - G), np.zeros(3)])
            assert feasible(resultant_generators(patches, point), wrench), (k, tau)


@pytest.mark.parametrize("scenario", list(SCENARIOS))
@pytest.mark.parametrize("cls", [LinearizedMPC, NonlinearCentroidalMPC])
def test_wrench_plans_realisable_by_vertex_forces(cls: type, scenario: str) -> None:
    """Force-based formulations: each contact wrench comes from vertex forces in friction
    cones (up to a free yaw moment for the linearized MPC, whose eq. 46-48 omit eq. 12);
    the wrenches sum to m (a - g) (Newton) and to the planned change of angular momentum
    (Euler, integrated here over the exact parabola of the COM)."""
    solution = solved(cls, scenario)
    phases, _ = SCENARIOS[scenario]
    yaw_free = cls is LinearizedMPC
    for k, h in enumerate(np.diff(solution.t)):
        patches = phases[solution.phase[k]][0]
        wrenches = solution.wrenches[k]
        np.testing.assert_allclose(
            wrenches[:, :3].sum(axis=0), MASS * (solution.com_acc[k] - G), atol=1e-4
        )
        for patch, wrench in zip(patches, wrenches, strict=True):
            generators = resultant_generators([patch], patch.center)
            if yaw_free:
                generators = np.hstack([generators, np.r_[0, 0, 0, patch.normal][:, None]])
                generators = np.hstack([generators, -generators[:, -1:]])
            assert feasible(generators, wrench), (k, patch.center)
        p, v, a = solution.com[k], solution.com_vel[k], solution.com_acc[k]
        integral_p = h * p + 0.5 * h**2 * v + h**3 / 6.0 * a
        impulse = sum(
            np.cross(h * patch.center - integral_p, w[:3]) + h * w[3:]
            for patch, w in zip(patches, wrenches, strict=True)
        )
        change = solution.angular_momentum[k + 1] - solution.angular_momentum[k]
        axes = slice(0, 2) if yaw_free else slice(0, 3)  # L_z is not modelled by §5.3
        np.testing.assert_allclose(impulse[axes], change[axes], atol=1e-3)


@pytest.mark.parametrize("scenario", list(SCENARIOS))
def test_linearized_centroidal_feasible_for_nonlinear_model(scenario: str) -> None:
    """Linearized centroidal plans are feasible points of the nonlinear OCP (eq. 41-43):
    per interval, constant vertex forces in friction cones give the planned acceleration
    with zero angular impulse, and the nonlinear RK4 flow from each knot with them lands
    on the next knot with L_G back to zero."""
    solution = solved(LinearizedCentroidalMPC, scenario)
    phases, _ = SCENARIOS[scenario]
    for k, h in enumerate(np.diff(solution.t)):
        patches = phases[solution.phase[k]][0]
        p, v, a = solution.com[k], solution.com_vel[k], solution.com_acc[k]
        integral_p = h * p + 0.5 * h**2 * v + h**3 / 6.0 * a
        columns, points_all, rays_all = [], [], []
        for patch in patches:
            points, rays = vertex_rays(patch)
            columns.append(np.vstack([rays.T, np.cross(h * points - integral_p, rays).T]))
            points_all.append(points)
            rays_all.append(rays)
        A_eq = np.hstack(columns)
        b_eq = np.concatenate([MASS * (a - G), np.zeros(3)])
        result = linprog(np.zeros(A_eq.shape[1]), A_eq=A_eq, b_eq=b_eq, bounds=(0, None))
        assert result.status == 0, k
        forces = result.x[:, None] * np.vstack(rays_all)
        F = forces.sum(axis=0)
        T = np.cross(np.vstack(points_all), forces).sum(axis=0)
        x = np.concatenate([p, v, np.zeros(3)])[None]
        end, _, _ = centroidal_flow(x, np.concatenate([F, T])[None], np.array([h]), MASS, 4)
        expected = np.concatenate([solution.com[k + 1], solution.com_vel[k + 1], np.zeros(3)])
        np.testing.assert_allclose(end[0], expected, atol=1e-6)


def test_formulations_agree_on_easy_case() -> None:
    """Away from every constraint (a small COM shift in double support), the three
    formulations with the same cost plan the same trajectory."""
    phases = [([LEFT, RIGHT], 1.0), ([LEFT, RIGHT], 1.0)]
    target = [0.03, 0.02, 0.65]
    plans = [cls(MASS).solve(COM, np.zeros(3), phases, target) for cls in FORMULATIONS]
    assert all(plan.success for plan in plans)
    for plan in plans[1:]:
        np.testing.assert_allclose(plan.com, plans[0].com, atol=2e-3)
        np.testing.assert_allclose(plan.com_vel, plans[0].com_vel, atol=5e-3)


@pytest.mark.parametrize("cls", FORMULATIONS)
def test_weight_shift_ends_over_the_stance_foot(cls: type) -> None:
    """Weight shift: the COM moves from between the feet to over the left foot, and in
    single support no force comes from the lifted right foot (it has no variable)."""
    solution = solved(cls, "weight_shift")
    single = solution.phase == 1
    assert np.all(solution.com[1:][single][:, 1] > 0.05)
    if cls is not LinearizedCentroidalMPC:
        assert all(len(solution.wrenches[k]) == 1 for k in np.flatnonzero(single))


@pytest.mark.parametrize("cls", FORMULATIONS)
def test_walking_sequence_moves_forward(cls: type) -> None:
    """Walking two steps (double/single support alternating): the COM advances without
    stepping back and sways towards the stance foot in single support."""
    solution = solved(cls, "walk")
    assert solution.success, solution.reason
    assert np.all(np.diff(solution.com[:, 0]) > -1e-3)
    sway = [solution.com[1:][solution.phase == p][:, 1].mean() for p in (1, 3)]
    assert sway[0] < sway[1]  # right stance, then left stance


@pytest.mark.parametrize("cls", FORMULATIONS)
def test_step_up_with_hand_on_wall(cls: type) -> None:
    """Step-up with a hand on a wall: the COM rises 5 cm onto the step; the wall only
    pushes (its normal force is non-negative)."""
    solution = solved(cls, "step_up_hand_on_wall")
    assert solution.success, solution.reason
    assert solution.com[-1, 2] == pytest.approx(0.7, abs=1e-6)
    for k, wrenches in enumerate(solution.wrenches):
        hand = len(SCENARIOS["step_up_hand_on_wall"][0][solution.phase[k]][0]) - 1
        assert wrenches[hand, :3] @ HAND.normal >= -1e-6


def _shifted(phases: list, elapsed: float) -> list:
    (patches, duration), *rest = phases
    return [(patches, duration - elapsed), *rest]


@pytest.mark.parametrize("cls", FORMULATIONS)
def test_warm_start_on_shifted_horizon(cls: type) -> None:
    """Re-solving 0.2 s later from the planned state: the warm-started solve gives the
    same plan as a cold one, in fewer solver iterations (or SQP iterations), and, by
    Bellman's principle, the tail of the first plan (formulations whose constraints do
    not depend on the current COM)."""
    phases, target = SCENARIOS["walk"]
    mpc = cls(MASS)
    first = mpc.solve(COM, np.zeros(3), phases, target)
    later = _shifted(phases, 0.2)
    kwargs = {}
    if cls is not LinearizedCentroidalMPC:  # L_G is state there (NaN: the unmodelled L_z)
        kwargs["angular_momentum"] = np.nan_to_num(first.angular_momentum[2])
    warm = mpc.solve(first.com[2], first.com_vel[2], later, target, **kwargs)
    cold = cls(MASS).solve(first.com[2], first.com_vel[2], later, target, **kwargs)
    assert warm.success and cold.success
    assert warm.warm_started and not cold.warm_started
    np.testing.assert_allclose(warm.com, cold.com, atol=1e-4)
    assert (warm.qp_count, warm.iterations) < (cold.qp_count, cold.iterations)
    assert warm.iterations < cold.iterations
    if cls is not LinearizedCentroidalMPC:  # §5.5 re-centres the first COM polytope
        np.testing.assert_allclose(warm.com, first.com[2:], atol=1e-4)


@pytest.mark.parametrize("cls", FORMULATIONS)
def test_infeasible_request_reports_a_reason(cls: type) -> None:
    """A well-formed request that cannot be met (0.3 m in 0.4 s, at rest at both ends)
    is success=False with a reason and NaN trajectories, not an exception."""
    phases = [([LEFT, RIGHT_2], 0.2), ([LEFT, RIGHT_2], 0.2)]
    solution = cls(MASS).solve([0.0, 0.1, 0.65], np.zeros(3), phases, [0.3, -0.1, 0.65])
    assert not solution.success
    assert "com_target" in solution.reason or "phase" in solution.reason
    assert np.all(np.isnan(solution.com))


def test_centroidal_reports_an_empty_acceleration_cone() -> None:
    """Single support with the COM far from the stance foot: no acceleration is feasible
    over the phase's COM polytope, and the reason names the phase."""
    phases = [([LEFT], 1.0)]
    solution = LinearizedCentroidalMPC(MASS).solve(
        [0.0, -0.1, 0.65], np.zeros(3), phases, [0, 0.1, 0.65]
    )
    assert not solution.success
    assert solution.reason == (
        "phase 0: no COM acceleration is feasible with the COM anywhere in its polytope "
        "(the COM must travel farther than the contacts allow in one phase)"
    )


BAD_REQUESTS = [
    ({"phases": []}, "phases must hold at least one (patches, duration) pair, got none"),
    ({"phases": [([], 1.0)]}, "phases[0] must hold at least one ContactPatch, got none"),
    (
        {"phases": [([LEFT, RIGHT], 1.0), ([LEFT], -0.5)]},
        "phases[1] duration must be positive and finite, got -0.5",
    ),
    ({"phases": [([LEFT, RIGHT], 0.0)]}, "phases[0] duration must be positive and finite, got 0.0"),
    (
        {"phases": [([LEFT, RIGHT], float("nan"))]},
        "phases[0] duration must be positive and finite, got nan",
    ),
    ({"phases": [(["left_foot"], 1.0)]}, "phases[0] patch 0 must be a ContactPatch, got str"),
    (
        {"phases": [([LEFT, RIGHT],)]},
        "phases[0] must be a (patches, duration) pair, got ([ContactPatch",
    ),
    ({"com": [np.nan, 0.0, 0.65]}, "com must be a finite (3,) vector, got [ nan 0.   0.65]"),
    ({"com_vel": [0.0, 0.0]}, "com_vel must be a finite (3,) vector, got [0. 0.]"),
    (
        {"com_target": [0.0, np.inf, 0.65]},
        "com_target must be a finite (3,) vector, got [0.    inf 0.65]",
    ),
    (
        {"com_target": [0.5, 0.0, 0.65]},
        "com_target [0.5  0.   0.65] is not in static equilibrium on the contacts of the last "
        "phase (phases[0]): the horizon cannot end there at rest",
    ),
]


@pytest.mark.parametrize(("change", "message"), BAD_REQUESTS)
@pytest.mark.parametrize("cls", FORMULATIONS)
def test_bad_input_raises(cls: type, change: dict, message: str) -> None:
    """Malformed phases, states and a target the last phase cannot hold at rest raise
    InvalidHorizonError with a message naming the field and value."""
    request = {
        "com": COM,
        "com_vel": np.zeros(3),
        "phases": [([LEFT, RIGHT], 1.0)],
        "com_target": [0.0, 0.0, 0.65],
    }
    request.update(change)
    with pytest.raises(InvalidHorizonError) as error:
        cls(MASS).solve(**request)
    assert str(error.value).startswith(message)


@pytest.mark.parametrize("cls", FORMULATIONS)
def test_bad_settings_raise(cls: type) -> None:
    """A non-positive mass or time step is rejected where it is given."""
    with pytest.raises(
        InvalidConfigurationError, match=r"^mass must be positive and finite, got -1\.0$"
    ):
        cls(-1.0)
    with pytest.raises(
        InvalidConfigurationError, match=r"^MpcConfig\.timestep must be positive and finite, got 0$"
    ):
        cls(MASS, MpcConfig(timestep=0))


def _coplanar_soles(rng: np.random.Generator, rectangle_hull: bool) -> list[ContactPatch]:
    """Two or three soles in one random tilted plane, quarter turns apart, one friction:
    side by side with a common length (their hull a rectangle) or scattered."""
    R = Rotation.from_rotvec(rng.uniform(-0.3, 0.3, 3)).as_matrix()
    origin, mu = rng.uniform(-0.5, 0.5, 3), rng.uniform(0.3, 1.0)
    count, X = int(rng.integers(2, 4)), rng.uniform(0.05, 0.15)
    gaps = np.cumsum(rng.uniform(0.0, 0.2, count))
    patches = []
    for index in range(count):
        Y = rng.uniform(0.03, 0.08)
        x = 0.0 if rectangle_hull else rng.uniform(-0.1, 0.1)
        center = origin + R[:, :2] @ [x, 2 * 0.08 * index + gaps[index]]
        turn = Rotation.from_rotvec([0, 0, 0.5 * np.pi * rng.integers(4)]).as_matrix()
        half = (X, Y) if abs(turn[0, 0]) > 0.5 else (Y, X)  # a quarter turn swaps the sides
        patches.append(ContactPatch.rectangle(center, R @ turn, half[0], half[1], mu))
    return patches


@pytest.mark.parametrize("seed", range(12))
def test_phase_wrench_cone_matches_enumeration(seed: int) -> None:
    """The phase cone (Prop. 3 in closed form for coplanar soles whose hull is a
    rectangle, facet enumeration otherwise) has the facets of the enumeration of all
    the stance's vertex rays: single rectangles, coplanar soles with and without a
    rectangular hull, random stances."""
    rng = np.random.default_rng(seed)
    rectangles = [[LEFT], [STEP], [HAND], [LEFT, RIGHT], _coplanar_soles(rng, True)]
    others = [_coplanar_soles(rng, False), random_stance(rng, 2)]
    point = rng.uniform(-0.5, 0.5, 3)
    for patches in rectangles + others:
        closed = phase_wrench_cone(patches, point)
        enumerated = contact_wrench_cone(patches, point)
        assert closed.shape == enumerated.shape
        assert len(closed) == 16 or not any(patches is stance for stance in rectangles)
        distance = np.abs(closed[:, None, :] - enumerated[None, :, :]).max(axis=2)
        assert distance.min(axis=0).max() < 1e-8 and distance.min(axis=1).max() < 1e-8


def test_rectangle_hull_closed_form_is_taken() -> None:
    """Soles side by side give Prop. 3's sixteen rows; a foot ahead of the other (a
    hexagonal hull) needs the enumeration's extra facets."""
    assert phase_wrench_cone([LEFT, RIGHT], COM).shape == (16, 6)
    ahead = foot(0.15, 0.1)
    assert len(phase_wrench_cone([ahead, RIGHT], COM)) > 16


def test_linearized_mpc_needs_a_wrench_weight() -> None:
    """§5.3's controls outnumber the resultant components the dynamics see: without the
    wrench regularisation its QP is not strictly convex, so a zero weight is rejected."""
    with pytest.raises(InvalidConfigurationError) as error:
        LinearizedMPC(MASS, MpcConfig(wrench_weight=0.0))
    assert str(error.value) == (
        "LinearizedMPC needs MpcConfig.wrench_weight > 0: a phase's controls outnumber the "
        "resultant components its dynamics see, so only that weight makes the QP strictly "
        "convex, got 0.0"
    )


def test_rk4_flow_jacobians_match_finite_differences() -> None:
    """The RK4 flow's Jacobians equal central finite differences, and the flow is exact
    for these polynomial dynamics (one substep equals eight)."""
    rng = np.random.default_rng(0)
    x, r = rng.normal(size=(3, 9)), 300.0 * rng.normal(size=(3, 6))
    steps = np.array([0.1, 0.05, 0.2])
    end, Jx, Jr = centroidal_flow(x, r, steps, MASS, 2)
    np.testing.assert_allclose(end, centroidal_flow(x, r, steps, MASS, 8)[0], atol=1e-9)
    eps = 1e-6
    for i in range(9):
        d = np.zeros(9)
        d[i] = eps
        fd = (
            centroidal_flow(x + d, r, steps, MASS, 2)[0]
            - centroidal_flow(x - d, r, steps, MASS, 2)[0]
        ) / (2 * eps)
        np.testing.assert_allclose(Jx[:, :, i], fd, atol=1e-5)
    for i in range(6):
        d = np.zeros(6)
        d[i] = eps
        fd = (
            centroidal_flow(x, r + d, steps, MASS, 2)[0]
            - centroidal_flow(x, r - d, steps, MASS, 2)[0]
        ) / (2 * eps)
        np.testing.assert_allclose(Jr[:, :, i], fd, atol=1e-5)


def test_sample_interpolates_and_holds_the_target() -> None:
    """MpcSolution.sample is exact at knots and holds the target at rest after the horizon."""
    solution = solved(LinearizedCentroidalMPC, "weight_shift")
    com, vel, _ = solution.sample(float(solution.t[3]))
    np.testing.assert_allclose(com, solution.com[3], atol=1e-12)
    np.testing.assert_allclose(vel, solution.com_vel[3], atol=1e-12)
    com, vel, acc = solution.sample(solution.duration + 1.0)
    np.testing.assert_allclose(com, solution.com[-1])
    assert not vel.any() and not acc.any()


def test_horizon_switches_contacts_on_knots() -> None:
    """Each phase is cut into round(duration / timestep) equal intervals (at least one),
    so that contact switches fall on knots and the horizon spans the phases exactly."""
    horizon = MpcHorizon.build([([LEFT, RIGHT], 0.25), ([LEFT], 0.04), ([LEFT, RIGHT], 0.33)], 0.1)
    np.testing.assert_array_equal(horizon.phase, [0, 0, 1, 2, 2, 2])
    np.testing.assert_allclose(horizon.steps, [0.125, 0.125, 0.04, 0.11, 0.11, 0.11])
    assert horizon.t[-1] == pytest.approx(0.62)


@pytest.mark.parametrize("cls", FORMULATIONS)
def test_receding_horizon_with_a_new_phase_warm_starts(cls: type) -> None:
    """Replanning 0.3 s later with one more phase at the end (a receding horizon): the
    previous plan still seeds the solve, and the new plan reaches the new target."""
    phases = [([LEFT, RIGHT], 1.0), ([LEFT], 0.8)]
    mpc = cls(MASS)
    first = mpc.solve(COM, np.zeros(3), phases, [0.0, 0.1, 0.65])
    later = [([LEFT, RIGHT], 0.7), ([LEFT], 0.8), ([LEFT, RIGHT], 0.8)]
    target = [0.0, 0.0, 0.65]
    kwargs = {} if cls is LinearizedCentroidalMPC else {"angular_momentum": np.zeros(3)}
    again = mpc.solve(first.com[3], first.com_vel[3], later, target, **kwargs)
    assert again.success, again.reason
    assert again.warm_started
    np.testing.assert_allclose(again.com[-1], target, atol=1e-6)


def test_nonlinear_mpc_solves_with_proxqp_only() -> None:
    """The multiple-shooting SQP needs ProxQP's sparse backend: another solver name is
    rejected where the controller is made."""
    with pytest.raises(InvalidConfigurationError) as error:
        NonlinearCentroidalMPC(MASS, MpcConfig(solver="daqp"))
    assert str(error.value) == (
        "NonlinearCentroidalMPC solves its sparse QPs with ProxQP: "
        "MpcConfig.solver must be None or 'proxqp', got 'daqp'"
    )


@pytest.mark.parametrize("solver", ["daqp", "proxqp"])
@pytest.mark.parametrize("cls", [LinearizedMPC, LinearizedCentroidalMPC])
def test_condensed_qps_agree_across_backends(cls: type, solver: str) -> None:
    """The condensed QPs give the same plan with DAQP and ProxQP (the solver is a name)."""
    phases, target = SCENARIOS["weight_shift"]
    plan = cls(MASS, MpcConfig(solver=solver)).solve(COM, np.zeros(3), phases, target)
    assert plan.success, plan.reason
    np.testing.assert_allclose(plan.com, solved(cls, "weight_shift").com, atol=1e-4)


@pytest.mark.parametrize("cls", FORMULATIONS)
def test_warm_start_from_a_measured_state_off_the_plan(cls: type) -> None:
    """Replanning the rest of the horizon from a measured state 1 cm and 5 cm/s off the
    plan (tracking error): the shrunk horizon still aligns with the previous plan in
    time, warm-starts, and gives the cold solve's plan in fewer iterations."""
    phases, target = SCENARIOS["walk"]
    mpc = cls(MASS)
    first = mpc.solve(COM, np.zeros(3), phases, target)
    com = first.com[3] + [0.01, -0.005, 0.0]
    com_vel = first.com_vel[3] + [0.05, 0.0, 0.0]
    later = _shifted(phases, 0.3)
    warm = mpc.solve(com, com_vel, later, target)
    cold = cls(MASS).solve(com, com_vel, later, target)
    assert warm.success and cold.success, (warm.reason, cold.reason)
    assert warm.warm_started and not cold.warm_started
    np.testing.assert_allclose(warm.com, cold.com, atol=1e-4)
    assert (warm.qp_count, warm.iterations) <= (cold.qp_count, cold.iterations)


@pytest.mark.parametrize("seed", range(5))
def test_projection_on_a_polygon_is_its_nearest_point(seed: int) -> None:
    """Against the polygon's boundary sampled every millimetre and its half-planes."""
    rng = np.random.default_rng(seed)
    for _ in range(20):
        cloud = rng.normal(size=(8, 2)) * 0.1
        polygon = cloud[ConvexHull(cloud).vertices]  # counter-clockwise
        point = rng.normal(size=2) * 0.15
        nearest = project_on_polygon(point, polygon)
        edges = np.roll(polygon, -1, axis=0) - polygon
        side = edges[:, 0] * (nearest[1] - polygon[:, 1]) - edges[:, 1] * (
            nearest[0] - polygon[:, 0]
        )
        assert side.min() >= -1e-12  # in the polygon
        s = np.linspace(0.0, 1.0, 1000)
        boundary = (polygon[:, None] + s[None, :, None] * edges[:, None]).reshape(-1, 2)
        inside = np.all(
            edges[:, 0] * (point[1] - polygon[:, 1]) - edges[:, 1] * (point[0] - polygon[:, 0]) >= 0
        )
        sampled = 0.0 if inside else np.linalg.norm(boundary - point, axis=1).min()
        assert np.linalg.norm(nearest - point) <= sampled + 1e-12
        assert np.linalg.norm(nearest - point) >= sampled - 1e-3  # the samples' spacing
