"""What the robot and its controller can do: one set of margins and reaches, shared by
the stance search, the tasks and the whole-body controller.

A plan executes only where each transition configuration leaves the controller the
room its constraints need:

* the joint-limit dampers (eq. 32) stop the joints ``joint_security`` short of their
  limits, so a planned configuration keeps ``joint_margin = joint_security +
  joint_slack`` from them (a stance ankle planned at its limit sits at its damper: the
  sole rolls on its edge and slips);
* the collision dampers (eq. 33-34) slow two bodies within ``collision_security`` of
  each other to a creep; the planner lets bodies come to ``collision_margin`` (0: a
  kneeling or sitting stance puts links a few millimetres from the floor, and its
  hands by its hips; the dampers let them get there, slowly);
* the static torques leave ``torque_margin`` of each effort limit to the motion.

The defaults of the configurations read these values:

* :class:`~mc_gym.planning.StanceSearch` and the tasks' ``ContactEnvConfig``:
  ``step_length``, ``reach``;
* :class:`~mc_gym.planning.IKStaticsConfig`: ``joint_margin``, ``collision_margin``,
  ``torque_margin``;
* :class:`~mc_gym.controllers.ControllerConfig`: ``joint_security``,
  ``collision_security``;
* :class:`~mc_gym.controllers.FSMConfig`: ``step_height`` (the swing's clearance over
  the surfaces under its path).

G1 and Talos share them.
"""

from __future__ import annotations

from dataclasses import dataclass

__all__ = ["CAPABILITIES", "Capabilities"]


@dataclass(frozen=True)
class Capabilities:
    """Margins and reaches of a robot under the whole-body controller.

    Attributes:
        step_length: how far [m] an added contact's target lies from where its robot
            surface is, towards the goal (the search's longest step).
        reach: ρ [m]: adds onto surfaces farther than this are not tried, and an
            action's ``where`` spans this much of a surface either side of the body.
        joint_security: [rad] the joint-limit dampers' security distance.
        joint_slack: [rad] what a planned configuration keeps beyond it.
        collision_security: [m] the collision dampers' security distance.
        collision_margin: [m] the smallest distance between two bodies in a planned
            configuration.
        step_height: [m] a swing's lift over the highest of its start, its target and
            the surfaces under its path.
        torque_margin: fraction of each effort limit that static torques leave free.
    """

    step_length: float = 0.25
    reach: float = 0.8
    joint_security: float = 0.01
    joint_slack: float = 0.005
    collision_security: float = 0.005
    collision_margin: float = 0.0
    step_height: float = 0.06
    torque_margin: float = 0.25

    @property
    def joint_margin(self) -> float:
        """[rad] how far inside its limits a planned joint stays."""
        return self.joint_security + self.joint_slack


CAPABILITIES = Capabilities()
