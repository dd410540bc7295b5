"""Whole-body controller benchmarks (issue: weighted whole-body QP and contact FSM).

The QP tick is timed beside its floor measured in the same loop: pinocchio's
dynamics and Jacobians (``computeAllTerms``) plus one bare ProxQP solve (proxsuite's
dense API, cold) of the very matrices the controller built.
"""

from __future__ import annotations

import time

import numpy as np
import proxsuite

from benchmarks.timing import Row
from mc_gym.controllers import ControlContact, WholeBodyController, execute_plan
from mc_gym.controllers.tasks import AngularMomentumTask, ComTask, PostureTask
from mc_gym.exceptions import McGymError
from mc_gym.planning import Contact, StanceSearch, solve_ik_statics
from mc_gym.robots import load_robot
from mc_gym.scenes import load_scene
from mc_gym.sim import MujocoSim


def _controller(three: bool) -> tuple[WholeBodyController, np.ndarray]:
    """G1 standing (2 contacts), or standing with a hand on the stairs' rail (3)."""
    scene = load_scene("stairs", seed=0)
    robot = load_robot(scene.robot)
    contacts, q = list(scene.start), scene.q_start
    if three:
        contacts.append(Contact("left_hand", "handrail", None, "free"))
        result = solve_ik_statics(robot, scene, contacts, q)
        q = result.q
    controller = WholeBodyController(robot, scene)
    controller.set_contacts(
        [
            ControlContact(c.robot_surface, scene.surfaces[c.env_surface], bilateral=i == 2)
            for i, c in enumerate(contacts)
        ]
    )
    controller.tasks = [ComTask(robot.com(q)), PostureTask(q), AngularMomentumTask()]
    return controller, q


def _bare_proxqp(controller: WholeBodyController, q: np.ndarray, v: np.ndarray) -> float:
    """Time [s] of dynamics + Jacobians + one cold dense ProxQP solve of the tick's QP."""
    import pinocchio as pin

    captured = {}
    qp = controller._qp

    def capture(problem):  # type: ignore[no-untyped-def]
        captured.update(problem._asdict())
        return qp(problem)

    controller._qp = capture  # type: ignore[method-assign]
    controller.solve(q, v)
    controller._qp = qp  # type: ignore[method-assign]
    c = captured
    model, data = controller.robot.model, controller.robot.model.createData()
    n, n_eq, n_in = len(c["c"]), len(c["b"]), len(c["h"])
    started = time.perf_counter()
    pin.computeAllTerms(model, data, q, v)
    solver = proxsuite.proxqp.dense.QP(n, n_eq, n_in, True)
    box = (np.maximum(c["lower"], -1e20), np.minimum(c["upper"], 1e20))
    solver.init(c["H"], c["c"], c["A"], c["b"], c["G"], np.full(n_in, -1e20), c["h"], *box)
    solver.solve()
    return time.perf_counter() - started


def tick_rows(ticks: int = 400) -> list[Row]:
    """Median and 99th percentile of a QP tick with 2 and 3 contacts, against the floor."""
    rows = []
    for three in (False, True):
        controller, q = _controller(three)
        rng = np.random.default_rng(0)
        times, floors = [], []
        for k in range(ticks):  # alternate: the machine is shared
            v = 0.05 * rng.normal(size=controller.robot.model.nv)
            started = time.perf_counter()
            output = controller.solve(q, v)
            times.append(time.perf_counter() - started)
            if not output.success:
                raise McGymError(f"benchmark QP failed: {output.status}")
            if k % 4 == 0:
                floors.append(_bare_proxqp(controller, q, v))
        median, floor = float(np.median(times)), float(np.median(floors))
        label = "3 contacts (feet, hand on rail)" if three else "2 contacts (feet)"
        note = f"p99 {1e3 * np.percentile(times, 99):.2f} ms; floor {1e3 * floor:.2f} ms"
        rows.append(Row(f"WBC QP tick, G1 {label}", median, floor, "floor", "≤ 3×, ≤ 0.5 ms", note))
    return rows


def realtime_rows() -> list[Row]:
    """Real-time factor of execute_plan (control at 500 Hz) on a 1 m walk."""
    scene = load_scene("walk", distance=1.0)
    robot = load_robot(scene.robot)
    plan = StanceSearch(robot, scene).plan(time_limit=30.0)
    assert plan is not None
    result = execute_plan(MujocoSim(robot, scene), plan)
    factor = result.sim_time / result.wall_time
    note = f"{'success' if result.success else result.reason}; {result.sim_time:.1f} s simulated"
    name = "execute_plan real-time factor (walk 1 m, 500 Hz)"
    return [Row(name, factor, 2.0, "goal", "≥ 2", note, unit="")]
