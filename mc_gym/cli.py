"""The ``mc-gym`` command line."""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence

from mc_gym.schema import NonNegativeInt, PositiveFloat, PositiveInt, argument_type

__all__ = ["main"]


def _demo(args: argparse.Namespace) -> int:
    import os

    os.environ.setdefault("MUJOCO_GL", "egl")
    from mc_gym.demo import run_demo

    summary = run_demo(args.out, args.scene, args.seed, args.time_limit)
    print(
        f"plan of {summary['plan_length']} transitions in {summary['plan_stats']['time']:.1f} s "
        f"({summary['plan_stats']['ik_calls']:.0f} IK calls)"
    )
    _report(summary["success"], summary["reason"], summary["steps"], summary)
    for key in ("plan_figure", "video", "recording", "execution_plot", "contact_regions"):
        note = f" ({summary['video_speed']:g}x time-lapse)" if key == "video" else ""
        print(f"wrote {summary[key]}{note}")
    print(
        f"look at it in the browser: mc-gym view {summary['plan']} --execution {summary['recording']}"
    )
    return 0  # the job ran and wrote its artefacts; the outcome is reported above


def _report(success: bool, reason: str, steps: int, summary: dict) -> None:
    outcome = "executed" if success else f"stopped after {steps} steps: {reason}"
    print(
        f"{outcome} ({summary['sim_time']:.1f} s simulated in {summary['wall_time']:.1f} s, "
        f"real-time factor {summary['sim_time'] / max(summary['wall_time'], 1e-9):.2f})"
    )


def _execute(args: argparse.Namespace) -> int:
    import os

    os.environ.setdefault("MUJOCO_GL", "egl")
    from pathlib import Path

    from mc_gym.planning import Plan
    from mc_gym.recorded_execution import execute_recorded
    from mc_gym.robots import load_robot
    from mc_gym.scenes import load_scene
    from mc_gym.sim import MujocoSim
    from mc_gym.sim.execution_plot import execution_plot

    plan = Plan.load(args.plan)
    scene = load_scene(plan.scene, seed=plan.seed, robot=plan.robot, **plan.parameters)
    sim = MujocoSim(load_robot(plan.robot), scene)
    result, recording = execute_recorded(sim, plan, args.video, args.speed)
    sim.close()
    summary = {"sim_time": result.sim_time, "wall_time": result.wall_time}
    _report(result.success, result.reason, result.steps, summary)
    # Beside the plan unless told: nothing lands in the working directory.
    stem = Path(args.plan).with_suffix("")
    plot = Path(args.plot or f"{stem}_execution.png")
    log = Path(args.log or f"{stem}_execution.npz")
    print(f"wrote {execution_plot(result.log, plot, scene.name)} and {recording.save(log)}")
    if args.video:
        print(
            f"wrote {args.video} ({args.speed:g}x time-lapse)"
            if args.speed != 1
            else f"wrote {args.video}"
        )
    return 0 if result.success else 1


def _view(args: argparse.Namespace) -> int:
    from mc_gym.planning import Plan
    from mc_gym.sim.execution_recording import ExecutionRecording
    from mc_gym.viewer import PlanViewer

    plan = Plan.load(args.plan)
    recording = ExecutionRecording.load(args.execution) if args.execution else None
    viewer = PlanViewer(plan, recording, args.host, args.port, args.stance)
    print(f"mc-gym view: {viewer.url} (Ctrl-C stops)", flush=True)
    viewer.serve_forever()
    return 0


def _scenes(args: argparse.Namespace) -> int:
    from mc_gym.scenes import list_scenes
    from mc_gym.scenes.loader import scene_description

    names = list_scenes()
    width = max(len(name) for name in names)
    for name in names:
        print(f"{name:<{width}}  {scene_description(name)}")
    return 0


def _show(args: argparse.Namespace) -> int:
    import os

    os.environ.setdefault("MUJOCO_GL", "egl")
    from pathlib import Path

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from mc_gym.robots import load_robot
    from mc_gym.scenes import load_scene
    from mc_gym.sim import MujocoSim

    scene = load_scene(args.scene, seed=args.seed, robot=args.robot)
    sim = MujocoSim(load_robot(scene.robot), scene)
    picture = sim.render(args.width, args.height, camera=sim.overview_camera())
    sim.close()
    output = Path(args.output or f"out/{scene.name}.png")
    output.parent.mkdir(parents=True, exist_ok=True)
    plt.imsave(output, picture)
    print(
        f"{scene.name} (seed {args.seed}, {scene.robot}): {len(scene.surfaces)} surfaces, "
        f"{len(scene.obstacles)} obstacles, start {', '.join(scene.start.robot_surfaces)}"
    )
    print(f"wrote {output}")
    return 0


def _plan(args: argparse.Namespace) -> int:
    import os

    os.environ.setdefault("MUJOCO_GL", "egl")
    from pathlib import Path

    from mc_gym.job_progress import SearchProgress
    from mc_gym.planning import GuidePathError, StanceSearch, plan_guide_path
    from mc_gym.robots import load_robot
    from mc_gym.scenes import load_scene
    from mc_gym.sim.plan_figure import plan_figure

    scene = load_scene(args.scene, seed=args.seed, robot=args.robot)
    robot = load_robot(scene.robot)
    milestones = scene.milestones if args.guide in ("auto", "scene") else ()
    if args.guide == "rrt" or (args.guide == "auto" and not milestones):
        try:
            milestones = plan_guide_path(robot, scene, seed=args.seed or 0)
            print(f"guide path: {len(milestones)} milestones (RRT)")
        except GuidePathError as error:
            if args.guide == "rrt":
                raise
            print(f"guide path: none ({error})")
    search = StanceSearch(
        robot, scene, milestones=milestones, partial_expansion=args.partial_expansion
    )
    if args.guide_model:  # the model's task: its scene, milestones and masks
        from mc_gym.agents.guide import guided_task
        from mc_gym.envs.task_search import task_search

        env, guide = guided_task(args.guide_model, args.seed, scene.name, args.robot)
        scene, robot = env.unwrapped.scene, env.unwrapped.robot  # type: ignore[attr-defined]
        search = task_search(env.unwrapped, **guide.search_options())  # type: ignore[arg-type]

    bar = SearchProgress(args.time_limit, f"plan {scene.name}")
    plan = search.plan(time_limit=args.time_limit, progress=bar)
    bar.close()
    if plan is None:
        print(f"no plan for {scene.name} in {args.time_limit:g} s", file=sys.stderr)
        return 1
    output = Path(args.output)
    plan.save(output)
    figure = plan_figure(robot, scene, plan, output.with_suffix(".png"))
    print(
        f"plan of {len(plan)} transitions in {plan.stats['time']:.1f} s "
        f"({plan.stats['ik_calls']:.0f} IK calls): wrote {output} and {figure}"
    )
    return 0


def _tasks(args: argparse.Namespace) -> int:
    import gymnasium as gym

    from mc_gym.envs import TASK_IDS

    for task in TASK_IDS:
        env = gym.make(task, low_level="statics")
        observation = env.observation_space
        size = gym.spaces.flatdim(observation)
        print(
            f"{task:26} action Dict(move=Discrete({env.action_space['move'].n}), "  # type: ignore[index]
            f"where=Box(-1, 1, (3,))), observation Dict of {len(observation)} Boxes "  # type: ignore[arg-type]
            f"({size} floats), max {env.spec.max_episode_steps} steps"  # type: ignore[union-attr]
        )
        env.close()
    return 0


def _rollout(args: argparse.Namespace) -> int:
    import os

    os.environ.setdefault("MUJOCO_GL", "egl")
    import gymnasium as gym

    from mc_gym.envs.policies import RandomPolicy, SearchPolicy
    from mc_gym.sim import VideoWriter

    render = "rgb_array" if args.video else None
    env = gym.make(args.task, low_level=args.low_level, render_mode=render)
    base = env.unwrapped
    policy = RandomPolicy(args.seed) if args.policy == "random" else SearchPolicy(args.time_limit)
    _, info = env.reset(seed=args.seed)
    policy.reset(base)  # type: ignore[arg-type]
    if isinstance(policy, SearchPolicy):
        found = "no plan" if policy.plan is None else f"a plan of {len(policy.plan) - 1} moves"
        print(f"search: {found} in {policy.stats['time']:.1f} s")
    writer = VideoWriter(args.video, fps=2) if args.video else None
    stances, configurations = [base.stance], [base.q.copy()]  # type: ignore[attr-defined]
    total, steps, terminated, truncated = 0.0, 0, False, False
    while not (terminated or truncated) and steps < args.steps:
        if writer is not None:
            writer.append(env.render())  # type: ignore[arg-type]
        action = policy(base, info)  # type: ignore[arg-type]
        if action is None:
            print("the policy has no move left")
            break
        _, reward, terminated, truncated, info = env.step(action)
        steps, total = steps + 1, total + float(reward)
        outcome = f"failed ({info['failure']}: {info['reason']})" if info["failure"] else "ok"
        print(f"{steps:3d} {info['move']:38} {outcome}, reward {reward:+.3f}", flush=True)
        if base.stance != stances[-1]:  # type: ignore[attr-defined]
            stances.append(base.stance)  # type: ignore[attr-defined]
            configurations.append(base.q.copy())  # type: ignore[attr-defined]
    if writer is not None:
        writer.append(env.render())  # type: ignore[arg-type]
        writer.close()
        print(f"wrote {args.video}")
    if args.plan_out:  # the episode's stances as a plan: mc-gym view, mc-gym execute
        from mc_gym.planning import Plan
        from mc_gym.scenes.loader import scene_reference

        scene = base.scene  # type: ignore[attr-defined]
        Plan(
            scene_reference(scene), scene.seed, base.robot.name, stances, configurations,  # type: ignore[attr-defined]
            {"decisions": steps}, dict(scene.parameters),
        ).save(args.plan_out)  # fmt: skip
        print(f"wrote {args.plan_out} ({len(stances) - 1} transitions)")
    success = bool(info["is_success"])
    print(f"{'success' if success else 'no success'} after {steps} steps, return {total:+.3f}")
    env.close()
    return 0 if success else 1


def _train(args: argparse.Namespace) -> int:
    from mc_gym.agents.training import train

    final = train(
        args.algo, args.task, args.out, args.init, args.n_envs, args.total_steps, args.resume,
        args.seed, args.config,
    )  # fmt: skip
    print(f"wrote {final}")
    return 0


def _clone(args: argparse.Namespace) -> int:
    from mc_gym.agents.algorithms import load_agent_config
    from mc_gym.agents.behaviour_cloning import behaviour_cloning, demonstrations_from
    from mc_gym.agents.demonstrations import load_demonstrations

    demos = demonstrations_from(load_demonstrations(args.task, args.data, args.robot))
    config = load_agent_config(args.algo, args.task, args.config)

    def log(row: dict) -> None:
        print(f"epoch {row['epoch']:3d}  loss {row['loss']:.4f}  accuracy {row['accuracy']:.3f}",
              flush=True)  # fmt: skip

    behaviour_cloning(demos, config, args.output, args.epochs, seed=args.seed, log=log)
    print(f"cloned {len(demos)} demonstrated steps: wrote {args.output}")
    return 0


def _eval(args: argparse.Namespace) -> int:
    from mc_gym.agents.evaluation import evaluate, write_csv
    from mc_gym.agents.progress import progress_bar

    with progress_bar(len(args.seeds), f"eval {args.model}") as bar:

        def report(result: object) -> None:
            bar.set_postfix_str(f"seed {result.seed}: {'success' if result.success else 'no'}")  # type: ignore[attr-defined]
            bar.update()

        results = evaluate(args.model, args.seeds, args.task, args.low_level, report)
    n = len(results)
    decisions = sum(r.decisions for r in results)
    wall = sum(r.wall_time for r in results)
    print(
        f"success {sum(r.success for r in results)}/{n}  moves/episode "
        f"{sum(r.moves for r in results) / n:.1f}  failed moves/episode "
        f"{sum(r.failed_moves for r in results) / n:.1f}  decisions/s {decisions / wall:.1f}  "
        f"inference {1e3 * sum(r.inference_time for r in results) / max(decisions, 1):.2f} ms/decision"
    )
    if args.csv:
        print(f"wrote {write_csv(results, args.csv)}")
    return 0


def _compare(args: argparse.Namespace) -> int:
    from mc_gym.agents.comparison import CompareConfig, compare, read_rows
    from mc_gym.agents.comparison_report import write_report
    from mc_gym.agents.progress import progress_bar

    planners = [p for p in args.planners.split(",") if p]
    wanted = {(p, t, s) for p in planners for t in args.tasks for s in args.seeds}
    done = sum((r["planner"], r["task"], int(r["seed"])) in wanted for r in read_rows(args.out))
    config = CompareConfig(args.model_dir, args.time_limit, args.execute)
    with progress_bar(len(wanted), "compare") as bar:
        bar.update(done)

        def report(row: dict) -> None:
            outcome = "error" if row["error"] else ("plan" if row["success"] else "none")
            bar.set_postfix_str(f"{row['planner']} {row['task']} {row['seed']}: {outcome}")
            bar.update()

        rows = compare(
            args.tasks, args.seeds, planners, args.out, config, args.workers, args.ray, report
        )
    asked = [r for r in rows if (r["planner"], r["task"], int(r["seed"])) in wanted]
    paths = write_report(asked, args.out)  # the instances asked for, not every row
    print(paths[0].read_text())
    print(f"wrote {args.out}/results.csv, {', '.join(str(p) for p in paths)}")
    return 0


# Command-line numbers, read with the schema's bounds (argparse names a bad one).
SEED = argument_type(NonNegativeInt)
COUNT = argument_type(PositiveInt)
PORT = argument_type(NonNegativeInt)
DURATION = argument_type(PositiveFloat)


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of ``mc-gym``."""
    parser = argparse.ArgumentParser(
        prog="mc-gym", description="Humanoid multi-contact planning and learning."
    )
    commands = parser.add_subparsers(dest="command", required=True)
    demo = commands.add_parser(
        "demo", help="plan the default scenario (stairs), execute it in MuJoCo, write a video"
    )
    demo.add_argument("--out", default="out", help="folder for the artefacts (default: out)")
    demo.add_argument("--scene", default="stairs", help="scenario (default: stairs)")
    demo.add_argument("--seed", type=SEED, default=None, help="seed of the procedural parameters")
    demo.add_argument("--time-limit", type=DURATION, default=120.0, help="search budget [s]")
    demo.set_defaults(func=_demo)
    execute = commands.add_parser("execute", help="execute a plan in MuJoCo (FSM + whole-body QP)")
    execute.add_argument("plan", help="plan file (mc-gym plan -o)")
    execute.add_argument("--video", default=None, help="MP4 file to record")
    execute.add_argument(
        "--speed", type=float, default=1.0, help="simulated seconds per video second"
    )
    execute.add_argument(
        "--log", default=None, help="recording for mc-gym view (default: PLAN_execution.npz)"
    )
    execute.add_argument(
        "--plot", default=None, help="COM and forces plot (default: PLAN_execution.png)"
    )
    execute.set_defaults(func=_execute)
    view = commands.add_parser("view", help="a plan and its execution in a 3-D browser viewer")
    view.add_argument("plan", help="plan file (mc-gym plan -o, mc-gym demo)")
    view.add_argument("--execution", default=None, help="recording (mc-gym execute --log)")
    view.add_argument("--host", default="127.0.0.1", help="address to serve on")
    view.add_argument("--port", type=PORT, default=8080, help="port (0: a free one)")
    view.add_argument("--stance", type=int, default=0, help="the stance shown first")
    view.set_defaults(func=_view)
    scenes = commands.add_parser("scenes", help="list the scenarios, one line each")
    scenes.set_defaults(func=_scenes)
    show = commands.add_parser("show", help="render a scene with the robot at its start")
    show.add_argument("scene", help="scenario name or scene file")
    show.add_argument("--seed", type=int, default=None, help="seed of the procedural parameters")
    show.add_argument("--robot", default=None, help="robot (default: the scene's)")
    show.add_argument("-o", "--output", default=None, help="PNG file (default: out/SCENE.png)")
    show.add_argument("--width", type=int, default=960)
    show.add_argument("--height", type=int, default=720)
    show.set_defaults(func=_show)
    plan = commands.add_parser("plan", help="plan a contact sequence with the stance search")
    plan.add_argument("scene", help="scenario name or scene file")
    plan.add_argument("--seed", type=int, default=None, help="seed of the procedural parameters")
    plan.add_argument("--robot", default=None, help="robot (default: the scene's)")
    plan.add_argument("--time-limit", type=float, default=60.0, help="search budget [s]")
    plan.add_argument(
        "--guide",
        choices=["auto", "scene", "rrt", "none"],
        default="auto",
        help="milestones: the scene's, an RRT's, none; auto: the scene's, else an RRT's",
    )
    plan.add_argument(
        "--partial-expansion",
        action="store_true",
        help="expand stances move by move (fewer IK calls on long plans, longer plans)",
    )
    plan.add_argument(
        "--guide-model",
        default=None,
        help="a task's policy (.zip, with its .feasibility.pt) or feasibility model (.pt) "
        "guiding the search",
    )
    plan.add_argument("-o", "--output", default="out/plan.json", help="plan file (and .png beside)")
    plan.set_defaults(func=_plan)
    tasks = commands.add_parser("tasks", help="list the Gymnasium task ids with their spaces")
    tasks.set_defaults(func=_tasks)
    rollout = commands.add_parser("rollout", help="run an episode of a task, move by move")
    rollout.add_argument("task", help="task id (mc-gym tasks)")
    rollout.add_argument("--policy", choices=["random", "search"], default="random")
    rollout.add_argument("--low-level", choices=["wbc", "statics"], default="statics")
    rollout.add_argument("--seed", type=int, default=0, help="episode seed")
    rollout.add_argument("--steps", type=int, default=100, help="most decisions")
    rollout.add_argument("--time-limit", type=float, default=60.0, help="search budget [s]")
    rollout.add_argument("--video", default=None, help="MP4 file, one frame per decision")
    rollout.add_argument(
        "--plan-out", default=None, help="plan file of the episode's stances (for mc-gym view)"
    )
    rollout.set_defaults(func=_rollout)
    from mc_gym.agents.progress import seed_range

    algos = ["ppo", "sac", "maskable_ppo", "rsl_rl_ppo"]
    train = commands.add_parser("train", help="train an agent (configs/agents/ALGO.yml)")
    train.add_argument("--algo", required=True, choices=algos)
    train.add_argument("--task", required=True, help="task id (mc-gym tasks)")
    train.add_argument("--init", default=None, help="model to start from (mc-gym clone)")
    train.add_argument("--n-envs", type=int, default=None, help="environments (subprocesses)")
    train.add_argument("--total-steps", type=int, default=None, help="decisions to train")
    train.add_argument("--resume", default=None, help="run folder to go on from")
    train.add_argument("--seed", type=int, default=0)
    train.add_argument("--config", default=None, help="hyperparameter file")
    train.add_argument("--out", default="runs", help="folder of the run folders")
    train.set_defaults(func=_train)
    clone = commands.add_parser("clone", help="behaviour cloning of a demonstration dataset")
    clone.add_argument("--task", required=True, help="task id")
    clone.add_argument("--data", default="datasets", help="collection folder (agents/collect.py)")
    clone.add_argument("--algo", default="ppo", choices=algos[:3])
    clone.add_argument("--robot", default="g1")
    clone.add_argument("--epochs", type=int, default=50)
    clone.add_argument("--seed", type=int, default=0)
    clone.add_argument("--config", default=None, help="hyperparameter file")
    clone.add_argument("-o", "--output", required=True, help="model file (.zip)")
    clone.set_defaults(func=_clone)
    evaluate = commands.add_parser("eval", help="evaluate a model on scene seeds")
    evaluate.add_argument("model", help="model file (mc-gym train or clone)")
    evaluate.add_argument("--task", default=None, help="task id (default: the model's)")
    evaluate.add_argument("--seeds", type=seed_range, required=True, help="scene seeds A:B")
    evaluate.add_argument("--low-level", choices=["wbc", "statics"], default="statics")
    evaluate.add_argument("--csv", default=None, help="CSV file, one row per episode")
    evaluate.set_defaults(func=_eval)
    comparison = commands.add_parser(
        "compare", help="planners on held-out scene seeds: CSV, plans, summary, plots"
    )
    comparison.add_argument("--tasks", nargs="+", required=True, help="task ids")
    comparison.add_argument("--seeds", type=seed_range, required=True, help="scene seeds A:B")
    comparison.add_argument(
        "--planners", default="search,guided,policy,random", help="comma-separated planners"
    )
    comparison.add_argument(
        "--model-dir",
        default="models",
        help="<Task>-v0.zip policies and <Task>-v0.feasibility.pt models (guided: either)",
    )
    comparison.add_argument("--time-limit", type=float, default=60.0, help="search budget [s]")
    comparison.add_argument("--execute", action="store_true", help="execute plans in MuJoCo")
    backend = comparison.add_mutually_exclusive_group()
    backend.add_argument("--workers", type=int, default=2, help="worker processes")
    backend.add_argument("--ray", default=None, help="Ray cluster address, or auto (a local one)")
    comparison.add_argument("--out", default="results/compare", help="output folder")
    comparison.set_defaults(func=_compare)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``mc-gym`` console script."""
    from mc_gym.exceptions import McGymError

    args = build_parser().parse_args(argv)
    try:
        return int(args.func(args))
    except McGymError as error:
        print(f"mc-gym {args.command}: {error}", file=sys.stderr)
        return 1


if __name__ == "__main__":
    raise SystemExit(main())
