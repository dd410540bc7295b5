"""Simulation benchmarks (issue: robots, scenes and the MuJoCo model)."""

from __future__ import annotations

import mujoco
import numpy as np

from benchmarks.timing import Row, interleaved, median_time
from mc_gym.exceptions import McGymError
from mc_gym.robots import load_robot
from mc_gym.scenes import list_scenes, load_scene
from mc_gym.sim import MujocoSim


def step_overhead_rows() -> list[Row]:
    """``MujocoSim.step`` (checks, ordering) against a bare ``mj_step`` on the same model."""
    rows = []
    for robot_name in ("g1", "talos"):
        scene = load_scene("walk", robot=robot_name)
        sim = MujocoSim(load_robot(robot_name), scene)
        torques = np.zeros(len(sim.robot.joint_names))

        def ours(sim: MujocoSim = sim, torques: np.ndarray = torques) -> None:
            sim.step(torques)

        def bare(sim: MujocoSim = sim) -> None:
            mujoco.mj_step(sim.model, sim.data)

        sim.set_configuration(scene.q_start)
        ours_time, bare_time = interleaved(ours, bare)
        rows.append(
            Row(f"MujocoSim.step, {robot_name} standing", ours_time, bare_time, "mj_step", "≤ 1.2×")
        )
    return rows


def steps_per_second_rows() -> list[Row]:
    """Physics steps per second of each robot standing at the start of each scenario."""
    rows = []
    for robot_name in ("g1", "talos"):
        for name in list_scenes():
            try:
                scene = load_scene(name, robot=robot_name)
            except McGymError as error:  # e.g. a posture the robot lacks
                rows.append(
                    Row(
                        f"{robot_name} in {name}",
                        float("nan"),
                        None,
                        "",
                        "reported",
                        f"not loaded: {error}",
                    )
                )
                continue
            sim = MujocoSim(load_robot(robot_name), scene)

            def step(sim: MujocoSim = sim) -> None:
                mujoco.mj_step(sim.model, sim.data)

            seconds = median_time(step, 10, 100, warmup=0.1)
            rows.append(
                Row(
                    f"{robot_name} in {name}",
                    seconds,
                    None,
                    "",
                    "reported",
                    f"{1 / seconds:,.0f} steps/s, {sim.model.ngeom} geoms",
                )
            )
    return rows
