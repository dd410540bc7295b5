"""The recorded IK-and-statics requests of the tasks, and their replay.

A request is one call of :func:`~mc_gym.planning.solve_ik_statics` made by a task's
``step`` under random masked moves: nine tasks, two episode seeds, 100 decisions each
(:func:`record`). The file keeps each request (task, scene seed, contacts, warm start,
target, guide, config) with the outcome of the code that recorded it, so that a new
solver is judged on the same requests, not on a rollout that drifts with its results.

    python -m benchmarks.ik_requests record benchmarks/data/ik_requests.npz
    python -m benchmarks.ik_requests replay benchmarks/data/ik_requests.npz  # the table
    python -m benchmarks.ik_requests side-by-side  # against the Python implementation

``side-by-side`` replays the requests with the code installed and with the Python
implementation they were recorded with (:data:`PYTHON_IMPLEMENTATION`, checked out as a
git worktree), one process after the other, ``--rounds`` times, so that both meet the
same machine: the ratio of issue 20, measured in the same run.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import subprocess
import sys
import tempfile
import time
from functools import lru_cache
from pathlib import Path
from typing import Any, NamedTuple

import gymnasium as gym
import numpy as np

import mc_gym  # noqa: F401  (registers the tasks)
from benchmarks.timing import Row, print_table
from mc_gym.envs import TASK_IDS
from mc_gym.planning import IKStaticsConfig, StaticsResult, solve_ik_statics
from mc_gym.planning import transition as transition_module
from mc_gym.robots import Robot, load_robot
from mc_gym.scenes import Scene
from mc_gym.stance import Contact

DEFAULT_PATH = Path(__file__).parent / "data" / "ik_requests.npz"
REPOSITORY = Path(__file__).resolve().parents[1]
PYTHON_IMPLEMENTATION = "23cc269"  # the recording's code: the solver before the compiled core
EPISODE_SEEDS = (0, 1)


class Request(NamedTuple):
    task: str
    scene_seed: int
    contacts: list[Contact]
    q_init: np.ndarray
    target: np.ndarray | None
    q_guide: np.ndarray | None
    config: IKStaticsConfig
    success: bool  # the recording code's outcome
    q: np.ndarray  # ... its configuration
    solve_time: float  # ... and its solve time [s] on the recording machine


# Settings newer than a recording, at the value that keeps the recorded code's rules
# (the feet-crossing row and the single support's own polygon scale came after the
# recording of benchmarks/data/ik_requests.npz).
_UNRECORDED = {"foot_separation": None, "single_support_scale": None}
# The solver's own give-up rule, not the request's: a replay runs the installed one.
_SOLVER_SETTINGS = ("stall_iterations", "stall_ratio")


def _contact_json(contact: Contact) -> dict[str, Any]:
    pose = None if contact.pose is None else [float(v) for v in contact.pose]
    return {
        "robot": contact.robot_surface,
        "env": contact.env_surface,
        "pose": pose,
        "kind": str(contact.kind.value),
    }


def record(path: Path, decisions: int = 100) -> int:
    """Roll every task out under random masked moves and store its solver's requests."""
    rows: list[dict[str, Any]] = []
    arrays: dict[str, list[Any]] = {"q_init": [], "q_guide": [], "target": [], "q": [], "time": []}
    original = transition_module.solve_ik_statics
    current: dict[str, Any] = {}

    def recording(
        robot: Robot, scene: Scene, contacts: Any, q_init: np.ndarray, **kwargs: Any
    ) -> Any:
        result = original(robot, scene, contacts, q_init, **kwargs)
        target, guide = kwargs.get("target"), kwargs.get("q_guide")
        config = kwargs.get("config") or IKStaticsConfig()
        rows.append(
            {
                "task": current["task"],
                "scene_seed": current["scene_seed"],
                "contacts": [_contact_json(c) for c in contacts],
                "config": dataclasses.asdict(config),
                "success": bool(result.success),
                "has_target": target is not None,
                "has_guide": guide is not None,
            }
        )
        arrays["q_init"].append(np.array(q_init, dtype=float))
        arrays["q_guide"].append(np.array(q_init if guide is None else guide, dtype=float))
        arrays["target"].append(np.zeros(3) if target is None else np.array(target, dtype=float))
        arrays["q"].append(np.array(result.q, dtype=float))
        arrays["time"].append(float(result.solve_time))
        return result

    transition_module.solve_ik_statics = recording  # type: ignore[assignment]
    try:
        for task in TASK_IDS:
            for seed in EPISODE_SEEDS:
                env = gym.make(task, low_level="statics")
                base = env.unwrapped
                rng = np.random.default_rng(seed)
                _, info = env.reset(seed=seed)
                current["task"] = task
                for _ in range(decisions):
                    current["scene_seed"] = int(base.scene.seed or 0)  # type: ignore[attr-defined]
                    move = int(rng.choice(np.flatnonzero(info["action_mask"])))
                    where = rng.uniform(-1, 1, 3).astype(np.float32)
                    _, _, terminated, truncated, info = env.step(
                        {"move": np.int64(move), "where": where}
                    )
                    if terminated or truncated:
                        _, info = env.reset()
                env.close()
    finally:
        transition_module.solve_ik_statics = original  # type: ignore[assignment]
    path.parent.mkdir(parents=True, exist_ok=True)
    np.savez_compressed(
        path, requests=np.array(json.dumps(rows)), **{k: np.array(v) for k, v in arrays.items()}
    )
    return len(rows)


def load(path: Path = DEFAULT_PATH) -> list[Request]:
    """The recorded requests."""
    with np.load(path) as stored:
        rows = json.loads(str(stored["requests"]))
        q_init, q_guide, target, q, times = (
            stored[k] for k in ("q_init", "q_guide", "target", "q", "time")
        )
    fields = {f.name for f in dataclasses.fields(IKStaticsConfig)} - set(_SOLVER_SETTINGS)
    requests = []
    for i, row in enumerate(rows):
        config = {k: tuple(v) if isinstance(v, list) else v for k, v in row["config"].items()}
        config = {**_UNRECORDED, **config}
        contacts = [
            Contact(
                c["robot"], c["env"], None if c["pose"] is None else tuple(c["pose"]), c["kind"]
            )
            for c in row["contacts"]
        ]
        requests.append(
            Request(
                row["task"],
                row["scene_seed"],
                contacts,
                q_init[i],
                target[i] if row["has_target"] else None,
                q_guide[i] if row["has_guide"] else None,
                IKStaticsConfig(**{k: v for k, v in config.items() if k in fields}),
                row["success"],
                q[i],
                float(times[i]),
            )
        )
    return requests


@lru_cache(maxsize=32)
def task_scene(task: str, seed: int) -> tuple[Robot, Scene]:
    """The robot and the scene of a task's episode with this scene seed."""
    base = gym.make(task, low_level="statics").unwrapped
    scene = base._load_scene(seed)  # type: ignore[attr-defined]
    return load_robot(scene.robot), scene


def solve(request: Request) -> StaticsResult:
    """The request solved by the code now installed."""
    robot, scene = task_scene(request.task, request.scene_seed)
    return solve_ik_statics(
        robot,
        scene,
        request.contacts,
        request.q_init,
        target=None if request.target is None else tuple(request.target),
        q_guide=request.q_guide,
        config=request.config,
    )


def replay(requests: list[Request]) -> tuple[int, int, int, float, float]:
    """Solved now, solved when recorded, requests whose outcome changed, and the solve
    times [s] now and when recorded, all requests together but the first of each task
    and scene: that one builds the scene's collision bodies and the robot's self pairs,
    then and now (it is solved once untimed before)."""
    solved = changed = 0
    elapsed = then = 0.0
    seen = set()
    for request in requests:
        first = (request.task, request.scene_seed) not in seen
        if first:
            seen.add((request.task, request.scene_seed))
            solve(request)
        started = time.perf_counter()
        result = solve(request)
        if not first:
            elapsed += time.perf_counter() - started
            then += request.solve_time
        solved += result.success
        changed += result.success != request.success
    return solved, sum(r.success for r in requests), changed, elapsed, then


def replay_rows(path: Path = DEFAULT_PATH) -> list[Row]:
    """Per task, the recorded requests solved again: the time per solve against the
    recording's (the Python implementation before the compiled core, on the 2-core VM),
    and the solved count against the recorded one (the goal: within 1 %)."""
    requests = load(path)
    rows = []
    for task in TASK_IDS:
        subset = [r for r in requests if r.task == task]
        solved, recorded, changed, elapsed, then = replay(subset)
        note = f"solved {solved} of {len(subset)} (recorded {recorded}; {changed} changed)"
        rows.append(
            Row(
                f"{task} recorded requests, solve time",
                elapsed,
                then,
                "recorded, Python",
                "≤ 0.25×",
                note,
            )
        )
    return rows


def task_times(path: Path = DEFAULT_PATH) -> dict[str, tuple[float, int]]:
    """Per task, the solve time [s] of its recorded requests (as :func:`replay` times
    them) and how many are solved, by the code importable in this process."""
    requests = load(path)
    times = {}
    for task in TASK_IDS:
        solved, _, _, elapsed, _ = replay([r for r in requests if r.task == task])
        times[task] = (elapsed, solved)
    return times


# Run in a fresh interpreter: task_times of this file with the mc_gym of `tree` (a
# worktree's, imported in place of the installed package) or of this checkout.
_TIMES_IN = """
import importlib.util, json, sys
tree, here, path = sys.argv[1:4]
if tree != here:  # the installed (editable) mc_gym gives way to the worktree's
    sys.meta_path = [f for f in sys.meta_path if "skbc" not in type(f).__module__.lower()]
sys.path.insert(0, tree)
spec = importlib.util.spec_from_file_location("_ik_requests", here + "/benchmarks/ik_requests.py")
module = importlib.util.module_from_spec(spec)
sys.modules["_ik_requests"] = module
spec.loader.exec_module(module)
assert tree == here or module.mc_gym.__file__.startswith(tree), module.mc_gym.__file__
print(json.dumps(module.task_times(module.Path(path))))
"""


def _times_in(tree: Path, path: Path) -> dict[str, tuple[float, int]]:
    done = subprocess.run(
        [sys.executable, "-c", _TIMES_IN, str(tree), str(REPOSITORY), str(path)],
        capture_output=True,
        text=True,
    )
    if done.returncode != 0:
        raise RuntimeError(f"replay with {tree} failed:\n{done.stderr[-2000:]}")
    return {task: (t, n) for task, (t, n) in json.loads(done.stdout.splitlines()[-1]).items()}


def side_by_side_rows(
    path: Path = DEFAULT_PATH, commit: str = PYTHON_IMPLEMENTATION, rounds: int = 1
) -> list[Row]:
    """Per task, the recorded requests' solve time by the code installed against the
    Python implementation ``commit`` (a git worktree of this checkout), alternating
    processes ``rounds`` times, the times summed; one row without a git checkout."""
    with tempfile.TemporaryDirectory() as scratch:
        tree = Path(scratch) / "python"
        added = subprocess.run(
            ["git", "worktree", "add", "--detach", str(tree), commit],
            cwd=REPOSITORY,
            capture_output=True,
            text=True,
        )
        if added.returncode != 0:
            note = f"not measured: no worktree of {commit} ({added.stderr.strip()[-200:]})"
            return [Row("recorded requests, side by side", float("nan"), None, "", "≤ 0.25×", note)]
        try:
            now: dict[str, list[float]] = {task: [0.0, 0] for task in TASK_IDS}
            then: dict[str, list[float]] = {task: [0.0, 0] for task in TASK_IDS}
            for _ in range(rounds):
                for totals, source in ((now, REPOSITORY), (then, tree)):
                    for task, (elapsed, solved) in _times_in(source, path).items():
                        totals[task][0] += elapsed
                        totals[task][1] = solved
        finally:
            subprocess.run(
                ["git", "worktree", "remove", "--force", str(tree)],
                cwd=REPOSITORY,
                capture_output=True,
            )
    return [
        Row(
            f"{task} recorded requests, side by side",
            now[task][0],
            then[task][0],
            f"Python, {commit}",
            "≤ 0.25×",
            f"solved {now[task][1]:.0f} and {then[task][1]:.0f} of 200; {rounds} round(s)",
        )
        for task in TASK_IDS
    ]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("command", choices=["record", "replay", "side-by-side"])
    parser.add_argument("path", type=Path, nargs="?", default=DEFAULT_PATH)
    parser.add_argument("--rounds", type=int, default=2, help="side-by-side's alternations")
    args = parser.parse_args()
    if args.command == "record":
        print(f"{record(args.path)} requests recorded in {args.path}")
        return
    if args.command == "side-by-side":
        print_table(side_by_side_rows(args.path, rounds=args.rounds))
        return
    print_table(replay_rows(args.path))


if __name__ == "__main__":
    main()
