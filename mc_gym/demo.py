"""The main job on the default scenario: plan the stairs, execute the plan in MuJoCo.

:func:`run_demo` plans a contact sequence with the stance search (§3), executes it
with the contact FSM and the whole-body QP (§4) in MuJoCo, and writes the plan, its
picture, a video and a plot of the COM and the contact forces. :func:`run_contact_demo`
draws the contact-stability regions of a built-in multi-contact stance.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
from scipy.spatial.transform import Rotation

from mc_gym.contact import (
    ContactPatch,
    StaticEquilibriumRegion,
    contact_wrench_cone,
    zmp_support_area,
)

__all__ = ["demo_stance", "run_contact_demo", "run_demo"]

# The video: a time-lapse at VIDEO_SPEED x real time, drawn by a second process while the
# first simulates. Measured on the 2-core machine under load: a 640 x 480 frame of G1
# on the stairs costs Mesa's software renderer 90 CPU-ms without multisampling, the
# execution 124 CPU-s for the stairs' 103 s simulated; at 2x, 25 fps, the 1 300 frames
# (115 CPU-s) are drawn on the second core while the first simulates.
VIDEO_SPEED = 2.0
VIDEO_FPS = 25.0
VIDEO_SIZE = (640, 480)
COM_HEIGHT = 0.75  # [m] above the left foot, for the ZMP support areas


def demo_stance() -> list[ContactPatch]:
    """Left foot flat, right foot on a tilted block, left hand on a wall (x = 0.55 m)."""
    left_foot = ContactPatch.rectangle([0.0, 0.12, 0.0], np.eye(3), 0.11, 0.05, 0.7)
    block = Rotation.from_euler("zx", [0.35, -0.25]).as_matrix()
    right_foot = ContactPatch.rectangle([0.18, -0.14, 0.12], block, 0.11, 0.05, 0.7)
    # Palm on the wall: length axis up, width axis along the wall, normal towards -x.
    wall = np.column_stack([[0.0, 0.0, 1.0], [0.0, 1.0, 0.0], [-1.0, 0.0, 0.0]])
    left_hand = ContactPatch.rectangle([0.55, 0.35, 1.0], wall, 0.06, 0.04, 0.8)
    return [left_foot, right_foot, left_hand]


def run_contact_demo(out_dir: str | Path = "out") -> dict[str, object]:
    """Compute the stance's regions and write ``contact_regions.png`` in ``out_dir``.

    Returns:
        Summary figures: polygon vertices and area, MCWC facet count, ZMP areas.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from mc_gym.contact.plotting import plot_patches, plot_polygon
    from mc_gym.exceptions import UnboundedRegionError

    patches = demo_stance()
    feet = patches[:2]
    region = StaticEquilibriumRegion(patches)
    feet_region = StaticEquilibriumRegion(feet)
    com = np.array([*feet_region.vertices.mean(axis=0), COM_HEIGHT])
    cwc = contact_wrench_cone(patches, com)
    # With the wall to push on, the LIPM ZMP area of the whole stance is unbounded
    # (any horizontal push away from the wall is feasible): draw the feet's areas.
    zmp_heights = (0.0, 0.3)
    zmp_areas = {h: zmp_support_area(feet, com, h) for h in zmp_heights}

    try:
        zmp_support_area(patches, com, 0.0)
        whole_stance_zmp = "bounded"
    except UnboundedRegionError:
        whole_stance_zmp = "unbounded"

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    fig, ax = plt.subplots(figsize=(7, 7))
    plot_patches(patches, ax)
    plot_polygon(
        feet_region.vertices, ax, "static equilibrium, feet only", color="tab:gray", linestyle="--"
    )
    plot_polygon(region.vertices, ax, "static equilibrium, feet + hand", color="tab:blue")
    for (h, area), color in zip(zmp_areas.items(), ("tab:orange", "tab:green"), strict=True):
        plot_polygon(area, ax, f"ZMP support area of the feet, z = {h:.1f} m", color=color)
    ax.plot(*com[:2], "k+", markersize=12, label=f"COM (z = {COM_HEIGHT} m)")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_title("Contact-stability regions seen from above")
    ax.legend(loc="best", fontsize=8)
    ax.grid(alpha=0.3)
    path = out / "contact_regions.png"
    fig.savefig(path, dpi=120, bbox_inches="tight")
    plt.close(fig)
    return {
        "figure": str(path),
        "static_equilibrium_area": region.area,
        "feet_only_area": feet_region.area,
        "static_equilibrium_vertices": len(region.vertices),
        "cwc_facets": len(cwc),
        "zmp_area_vertices": {h: len(a) for h, a in zmp_areas.items()},
        "whole_stance_zmp_area": whole_stance_zmp,
    }


def run_demo(
    out_dir: str | Path = "out",
    scene_name: str = "stairs",
    seed: int | None = None,
    time_limit: float = 120.0,
) -> dict[str, Any]:
    """Plan ``scene_name`` and execute the plan in MuJoCo; write the artefacts.

    Writes ``plan.json``, ``plan.png`` (snapshots and stances), ``demo.mp4`` (a
    :data:`VIDEO_SPEED` x time-lapse), ``execution.npz`` (the recording
    ``mc-gym view`` replays), ``execution.png`` (COM and contact forces) and
    ``contact_regions.png`` in ``out_dir``, with progress bars on stderr.

    Returns:
        A summary: plan length and search statistics, execution success, reason,
        simulated and wall time, and the paths written.
    """
    from mc_gym.job_progress import SearchProgress
    from mc_gym.planning import GuidePathError, SearchError, StanceSearch, plan_guide_path
    from mc_gym.recorded_execution import execute_recorded
    from mc_gym.robots import load_robot
    from mc_gym.scenes import load_scene
    from mc_gym.sim import MujocoSim
    from mc_gym.sim.execution_plot import execution_plot
    from mc_gym.sim.plan_figure import plan_figure

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    summary: dict[str, Any] = {"contact_regions": run_contact_demo(out)["figure"]}
    scene = load_scene(scene_name, seed=seed)
    robot = load_robot(scene.robot)
    milestones = scene.milestones
    if not milestones:
        try:
            milestones = plan_guide_path(robot, scene, seed=seed or 0)
        except GuidePathError:
            milestones = ()
    search = StanceSearch(robot, scene, milestones=milestones)  # the defaults, as users get
    bar = SearchProgress(time_limit, f"plan {scene.name}")
    plan = search.plan(time_limit=time_limit, progress=bar)
    bar.close()
    if plan is None:
        raise SearchError(f"no plan for {scene.name} in {time_limit:g} s: {search.stats}")
    plan.save(out / "plan.json")
    summary["plan"] = out / "plan.json"
    summary.update(plan_length=len(plan), plan_stats=dict(plan.stats))
    summary["plan_figure"] = plan_figure(robot, scene, plan, out / "plan.png")
    sim = MujocoSim(robot, scene)
    result, recording = execute_recorded(
        sim, plan, out / "demo.mp4", VIDEO_SPEED, VIDEO_FPS, VIDEO_SIZE
    )
    sim.close()
    summary.update(
        success=result.success,
        reason=result.reason,
        steps=result.steps,
        sim_time=result.sim_time,
        wall_time=result.wall_time,
        video=out / "demo.mp4",
        video_speed=VIDEO_SPEED,
        recording=recording.save(out / "execution.npz"),
        execution_plot=execution_plot(
            result.log, out / "execution.png", f"{scene.name}: {len(plan)} transitions"
        ),
    )
    return summary
