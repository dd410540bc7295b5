"""Executing the planner's plans with and without a centroidal MPC under the WBC."""

from __future__ import annotations

import numpy as np

from benchmarks.timing import Row
from mc_gym.controllers import execute_plan
from mc_gym.planning import StanceSearch
from mc_gym.robots import load_robot
from mc_gym.scenes import load_scene
from mc_gym.sim import MujocoSim

MODES = ("none", "linear", "centroidal", "nonlinear")


def mpc_execution_rows(walk_seeds: int = 3, stairs_seeds: int = 2) -> list[Row]:
    """Per scenario and MPC: plans executed, mean COM tracking error (MuJoCo's COM
    against the COM task's reference), MPC steps left to the minimum-jerk reference."""
    rows = []
    for name, params, seeds in (
        ("walk", {"distance": 1.0}, walk_seeds),
        ("stairs", {}, stairs_seeds),
    ):
        plans = []
        for seed in range(seeds):
            scene = load_scene(name, seed=seed, **params)
            robot = load_robot(scene.robot)
            plan = StanceSearch(robot, scene).plan(time_limit=60.0)  # the defaults, as the demo
            if plan is not None:
                plans.append((robot, scene, plan))
        for mode in MODES:
            done, errors, fallbacks, solves, seconds = 0, [], 0, 0, 0.0
            for robot, scene, plan in plans:
                result = execute_plan(MujocoSim(robot, scene), plan, mpc=mode)
                done += result.success
                gap = np.array(result.log["com"]) - np.array(result.log["com_target"])
                errors.append(float(np.linalg.norm(gap, axis=1).mean()))
                fallbacks += int(result.mpc.get("failures", 0))
                solves += int(result.mpc.get("solves", 0))
                seconds += result.mpc.get("solve_time", 0.0)
            note = f"{done}/{len(plans)} plans executed, COM error {1e3 * np.mean(errors):.1f} mm"
            if mode != "none":
                note += f"; {solves} solves ({1e3 * seconds / max(solves, 1):.2f} ms each), {fallbacks} not planned"
            label = f"execute {name} plans, mpc={mode} ({len(plans)} seeds)"
            rows.append(Row(label, done / max(len(plans), 1), None, "", "reported", note, ""))
    return rows
