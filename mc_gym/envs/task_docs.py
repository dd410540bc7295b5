"""The class docstring of a contact task, in Gymnasium's sections: the scenario's own
text around the sections every task shares."""

from __future__ import annotations

import textwrap

from gymnasium.envs.registration import registry

__all__ = ["task_docstring"]

_SHARED = {
    "Action Space": (
        "``Dict(move=Discrete(M), where=Box(-1, 1, (3,), float32))``, M = R (K + 1) for the "
        "robot's R surfaces and K surface slots (G1: 11 × 9 = 99): add robot surface r on "
        "slot k, or remove r; ``where`` places an add (:mod:`mc_gym.envs.move_table`). "
        '``info["action_mask"]`` and ``action_masks()`` mark the moves that make sense.'
    ),
    "Observation Space": (
        "A ``Dict`` of float32 vectors: robot state, stance, the K nearest surfaces with a "
        "validity mask, goal (:mod:`mc_gym.envs.observation`)."
    ),
    "Rewards": (
        'Named terms in ``info["reward_terms"]``, scaled by ``rewards``: ``progress`` (per '
        "metre of goal potential gained), ``success``, ``failed_move``, ``fall``, "
        "``step_cost``."
    ),
}
_ARGUMENTS = (
    "``robot``, ``low_level`` (``wbc`` or ``statics``), ``mpc``, ``scene_seed``, "
    "``surface_slots``, ``reach``, ``yaw_range``, ``mask_distance``, ``rewards`` (a dict "
    "or :class:`~mc_gym.envs.RewardWeights`), ``ik``, ``controller``, ``fsm``, and the "
    "scenario parameters: "
)


def task_docstring(
    task: str, scene: str, summary: str, start: str, end: str, parameters: str
) -> str:
    """The docstring of a registered task over the ``scene`` scenario.

    Args:
        task: the task id (its registration gives the truncation).
        scene: the scenario's name.
        summary: one or two sentences on the task.
        start: the robot's start, completing "The robot ...".
        end: the goal, completing "Terminated when ...".
        parameters: the scenario parameters with their defaults.
    """
    max_steps = registry[task].max_episode_steps
    sections = {
        "Description": f"{summary} The ``{scene}`` scenario: each step adds or removes one "
        "contact, the IK-and-statics solver finds the transition and the low level "
        "realises it (the whole-body QP in MuJoCo by default).",
        **_SHARED,
        "Starting State": f"The robot {start} With ``scene_seed=None`` each reset draws the "
        "scene's seed from the env's generator: ``reset(seed=...)`` reproduces the episode.",
        "Episode End": f"Terminated when {end} Terminated on a fall (``low_level='wbc'``). "
        f"Truncated after {max_steps} decisions.",
        "Arguments": _ARGUMENTS + parameters,
        "Version History": "* v0: initial version.",
    }
    body = "\n\n".join(
        f"## {title}\n\n{textwrap.fill(text, 88)}" for title, text in sections.items()
    )
    return f"{summary}\n\n{body}\n"
