"""IK-and-statics benchmarks (issue: IK-and-statics solver): a fixed bank of transitions."""

from __future__ import annotations

import numpy as np

from benchmarks.timing import Row
from mc_gym.planning import Contact, solve_ik_statics
from mc_gym.robots import load_robot
from mc_gym.scenes import load_scene

# (scene, robot surface, environment surface) added as free contacts from the start.
ADDITIONS = [
    ("walk", "right_foot", "floor"),
    ("stairs", "left_foot", "step_1"),
    ("stairs", "left_hand", "handrail"),
    ("stepping_stones", "left_foot", "stone_1"),
    ("tilted_spiral", "left_foot", "step_1"),
    ("ladder", "right_hand", "rung_4"),
    ("ladder", "left_hand", "rung_4"),
    ("wall_standup", "right_hand", "wall"),
    ("wall_standup", "left_hand", "floor"),
    ("car_ingress", "left_hand", "door_frame"),
    ("cargo_bay", "left_hand", "frame_1_left"),
]


def transition_bank() -> list[tuple[str, list[Contact], str]]:
    """Instances: each start stance, each start contact turned ĉ, each addition above."""
    bank = []
    for name in (
        "walk",
        "stairs",
        "stepping_stones",
        "tilted_spiral",
        "ladder",
        "wall_standup",
        "crawl",
        "car_ingress",
        "cargo_bay",
    ):
        start = list(load_scene(name).start)
        bank.append((name, start, "start"))
        for contact in start:
            shifted = [c.with_kind("zero_force") if c == contact else c for c in start]
            bank.append((name, shifted, f"{contact.robot_surface} ĉ"))
    for name, robot_surface, env_surface in ADDITIONS:
        start = [c for c in load_scene(name).start if c.robot_surface != robot_surface]
        bank.append(
            (name, [*start, Contact(robot_surface, env_surface, None, "free")], f"+{robot_surface}")
        )
    return bank


def ik_rows() -> list[Row]:
    """Median and 90th percentile solve time, and the success rate, over the bank (G1).

    Each instance is timed as the best of three solves (the solver is deterministic).
    """
    instances = [(load_scene(name), contacts) for name, contacts, _ in transition_bank()]
    for scene, contacts in instances:  # warm-up: caches of robot collision pairs
        solve_ik_statics(load_robot(scene.robot), scene, contacts, scene.q_start)
    times, successes = [], []
    for scene, contacts in instances:  # best of three per instance: this machine is shared
        results = [
            solve_ik_statics(load_robot(scene.robot), scene, contacts, scene.q_start)
            for _ in range(3)
        ]
        times.append(min(result.solve_time for result in results))
        successes.append(results[0].success)
    times_ms = np.array(times) * 1e3
    note = (
        f"{len(times)} instances, success {100 * np.mean(successes):.0f} % "
        f"(bank includes weight shifts that may be infeasible), p90 {np.percentile(times_ms, 90):.1f} ms"
    )
    return [
        Row(
            "solve_ik_statics, median per transition (G1)",
            float(np.median(times)),
            0.015,
            "goal 15 ms",
            "≤ 1×",
            note,
        )
    ]


def pure_ik_rows() -> list[Row]:
    """Pure-IK iterations (no forces) against pink's ``solve_ik`` on the same G1 tasks.

    Both hold the two feet at their poses while pulled towards a guide posture,
    from the same perturbed start; ours is timed per SQP iteration.
    """
    import pink
    import pinocchio as pin
    from pink.tasks import FrameTask, PostureTask

    from benchmarks.timing import interleaved
    from mc_gym.planning import IKStaticsConfig

    scene = load_scene("walk")
    robot = load_robot("g1")
    rng = np.random.default_rng(0)
    q0 = pin.integrate(robot.model, scene.q_start, 0.05 * rng.normal(size=robot.model.nv))
    config = IKStaticsConfig(statics=False, collisions=False)  # pink's tasks avoid nothing
    contacts = list(scene.start)

    result = solve_ik_statics(robot, scene, contacts, q0, q_guide=scene.q_start, config=config)
    iterations = max(result.iterations, 2)

    def solve(count: int) -> None:
        capped = IKStaticsConfig(statics=False, collisions=False, max_iterations=count)
        solve_ik_statics(robot, scene, contacts, q0, q_guide=scene.q_start, config=capped)

    data = robot.model.createData()
    pin.framesForwardKinematics(robot.model, data, scene.q_start)
    tasks: list = []
    for contact in contacts:
        frame = robot.surfaces[contact.robot_surface].frame
        task = FrameTask(frame, position_cost=1.0, orientation_cost=1.0)
        task.set_target(data.oMf[robot.model.getFrameId(frame)])
        tasks.append(task)
    posture = PostureTask(cost=1e-2)
    posture.set_target(scene.q_start)
    tasks.append(posture)
    configuration = pink.Configuration(robot.model, robot.model.createData(), q0)
    # Marginal cost of our iteration (a solve's set-up counted once), pink's call alongside.
    full, single, theirs = interleaved(
        lambda: solve(iterations),
        lambda: solve(1),
        lambda: pink.solve_ik(configuration, tasks, 1e-2, solver="daqp"),
        rounds=20,
        number=20,
    )
    per_iteration = (full - single) / (iterations - 1)
    note = (
        f"{result.iterations} SQP iterations to converge "
        f"({'success' if result.success else result.reason}); set-up of a solve {(single - per_iteration) * 1e6:.0f} µs"
    )
    return [
        Row(
            "pure IK (statics=False), per iteration, G1 two feet",
            per_iteration,
            theirs,
            "pink solve_ik",
            "≤ 1×",
            note,
        )
    ]
