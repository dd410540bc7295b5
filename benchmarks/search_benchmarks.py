"""Stance-search benchmarks (issue: guide path and best-first search): one plan per scenario."""

from __future__ import annotations

import time

from benchmarks.timing import Row
from mc_gym.exceptions import McGymError
from mc_gym.planning import GuidePathError, StanceSearch, plan_guide_path
from mc_gym.robots import load_robot
from mc_gym.scenes import load_scene

# Goals on one core [s]; the others are attempted with the same budget and reported.
TIME_LIMITS = {
    "walk": 20.0,
    "stairs": 60.0,
    "tilted_spiral": 120.0,
    "ladder": 300.0,
    "stepping_stones": 60.0,
    "wall_standup": 60.0,
    "crawl": 60.0,
    "car_ingress": 60.0,
    "cargo_bay": 60.0,
}
GOALS = {"walk", "stairs", "tilted_spiral", "ladder"}


def search_rows(scenes: list[str] | None = None) -> list[Row]:
    """Plan found or not, wall time, IK calls, expansions and plan length per scenario.

    The guide is the scene's milestones, else an RRT's (as ``mc-gym plan``); the RRT's
    time is reported in the note, not counted in the search time.
    """
    rows = []
    for name in scenes or list(TIME_LIMITS):
        limit = TIME_LIMITS[name]
        scene = load_scene(name)
        goal = f"≤ {limit:.0f} s" if name in GOALS else "attempted"
        robot = load_robot(scene.robot)
        milestones, guide = scene.milestones, "scene milestones"
        if not milestones:
            started = time.perf_counter()
            try:
                milestones = plan_guide_path(robot, scene)
                guide = f"RRT guide ({time.perf_counter() - started:.1f} s)"
            except GuidePathError:
                guide = f"no RRT guide ({time.perf_counter() - started:.1f} s)"
        try:
            search = StanceSearch(robot, scene, milestones=milestones)
            plan = search.plan(time_limit=limit)
        except McGymError as error:
            rows.append(Row(f"plan {name}", float("nan"), None, "", goal, f"not searched: {error}"))
            continue
        stats = search.stats
        found = f"plan of {len(plan)} transitions" if plan is not None else "no plan"
        note = (
            f"{found}; {stats['ik_calls']:.0f} IK calls, {stats['expanded']:.0f} expanded, "
            f"best distance {stats['best_distance']:.2f} m; {guide}"
        )
        rows.append(
            Row(
                f"plan {name}",
                stats["time"],
                limit if name in GOALS else None,
                "time limit",
                goal,
                note,
            )
        )
    return rows
