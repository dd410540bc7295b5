"""A picture of a plan: rendered transition configurations and a top view of the stances."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pinocchio as pin

from mc_gym.planning import Plan
from mc_gym.robots import Robot
from mc_gym.scenes import Scene
from mc_gym.sim.mujoco_sim import MujocoSim

__all__ = ["plan_figure"]


def plan_figure(
    robot: Robot, scene: Scene, plan: Plan, path: str | Path, snapshots: int = 6
) -> Path:
    """Write a PNG: ``snapshots`` configurations along the plan (framed on the robot), and
    every stance from above.

    Args:
        robot: the robot.
        scene: the scene the plan was made in.
        plan: the plan.
        path: output PNG file.
        snapshots: how many transition configurations to render.

    Returns:
        The path written.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.patches import Polygon

    sim = MujocoSim(robot, scene)
    picks = np.unique(np.linspace(0, len(plan.configurations) - 1, snapshots).round().astype(int))
    pictures = []
    for index in picks:
        sim.set_configuration(plan.configurations[index])
        pictures.append((index, sim.render(320, 240, camera=sim.robot_camera())))
    sim.close()

    fig = plt.figure(figsize=(3.2 * len(pictures), 6.4))
    for column, (index, picture) in enumerate(pictures):
        ax = fig.add_subplot(2, len(pictures), column + 1)
        ax.imshow(picture)
        ax.set_title(f"q{index}: {', '.join(plan.stances[index].robot_surfaces)}", fontsize=7)
        ax.axis("off")
    ax = fig.add_subplot(2, 1, 2)
    for surface in scene.surfaces.values():
        ax.add_patch(Polygon(surface.vertices[:, :2], closed=True, fill=False, edgecolor="0.6"))
    data = robot.model.createData()
    colors = plt.cm.viridis(np.linspace(0, 1, len(plan.stances)))
    for stance, q, color in zip(plan.stances, plan.configurations, colors, strict=True):
        pin.framesForwardKinematics(robot.model, data, q)
        for contact in stance:
            vertices = robot.surface_vertices(data, contact.robot_surface)
            ax.add_patch(Polygon(vertices[:, :2], closed=True, alpha=0.35, color=color))
        com = robot.com(q)
        ax.plot(com[0], com[1], ".", color=color)
    ax.set_aspect("equal")
    ax.autoscale_view()
    ax.set_title(
        f"{scene.name}: {len(plan)} transitions, contacts from above (dark: first)", fontsize=9
    )
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    output = Path(path)
    output.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(output, dpi=100, bbox_inches="tight")
    plt.close(fig)
    return output
