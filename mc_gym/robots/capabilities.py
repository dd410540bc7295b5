"""What the robot and its controller can do: one set of margins and reaches, shared by
the stance search, the tasks and the whole-body controller.

A plan executes only where each transition configuration leaves the controller the
room its constraints need:

* the joint-limit dampers (eq. 32) stop the joints ``joint_security`` short of their
  limits, so a planned configuration keeps ``joint_margin = joint_security +
  joint_slack`` from them (a stance ankle planned at its limit sits at its damper: the
  sole rolls on its edge and slips);
* the collision dampers (eq. 33-34) slow two bodies within ``collision_security`` of
  each other to a creep, and stop them there: a planned configuration keeps its links
  ``collision_margin = collision_security + collision_slack`` from the scene, or,
  closer already at the transition's start (a kneeling shin by the floor), no closer
  (a swing sole planned 3 mm from the next tread hung over its own; planned at the
  security distance itself, it came to it from another side and stopped there); the
  body a step places keeps it from the other links too (a sole set down touching the
  stance ankle hung by it), but other links keep no margin from each other: with one,
  the IK-and-statics solver lost the way round a leg for an arm reaching from a seated
  start (so the controller's dampers let two robot bodies come as close as the planned
  configuration has them, :mod:`~mc_gym.controllers.collision_damper`);
* over a single support the controller balances by the joints of the stance limb (the
  ankle moves the centre of pressure): those keep ``balance_margin`` from their limits
  (a stance ankle roll planned at the joint margin left the COM no way back on that
  side, and the robot tipped off its foot as the other swung);
* the static torques leave ``torque_margin`` of each effort limit to the motion;
* a knee's or a forearm's pad (``RobotSurface.rolling``) is a point contact that may
  pivot about its centre, up to ``pad_tilt`` off flat: four rigid pads (a crawl's
  knees and forearms) close loops through both legs and both arms that leave the COM
  all but immobile (G1 on all fours: 24 contact rows of rank 23, the COM moving at
  most 7 mm per radian of joint motion), so that no COM shift takes a pad off the
  ground — and the plans' stances, balanced on the pads' few centimetres, had the COM
  outside the triangle of the three other pads' centres, which MuJoCo did not hold;
  each force-bearing contact of a stance on such a pad takes at least
  ``pad_least_force`` (as points, the plans' COM lay on the diagonal of two pads, the
  third pad or a palm unloaded: the swing tipped);
* the feet never cross, and keep room between them: the left sole's centre stays
  ``foot_separation`` on the left of the right one's along the pelvis's lateral axis,
  in every stance with both feet (a swing from a crossed stance runs its sole into the
  stance leg, where the collision dampers stop it short of its target: no touchdown;
  with soles in line, the swing passes the stance ankle along that line and stops
  against it). 0.12 m: G1's soles are 7.6 cm wide, so 4.4 cm lie between their edges
  (stepping stones, seeds 200-219: 19 of 20 plans executed, against 10 with 0 m).

The defaults of the configurations read these values:

* :class:`~mc_gym.planning.StanceSearch` and the tasks' ``ContactEnvConfig``:
  ``step_length``, ``reach``; the search: ``longest_step``, ``longest_swing``;
* :class:`~mc_gym.planning.IKStaticsConfig`: ``joint_margin``, ``balance_margin``,
  ``collision_margin``, ``torque_margin``, ``foot_separation``; the solver and the plan
  files' check read ``pad_tilt``;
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
            surface is, towards the goal (the search's step).
        longest_step: how far [m] ahead (towards the goal) of its place about the COM in
            the start posture an added contact may land: a target that its surface
            moves farther on (the nearest placement on the stone beyond the next, the
            tread beyond the next) is not tried (a sole set 0.6 m ahead lunges: the
            weight shift onto it meets the joint limits).
        longest_swing: how far [m] an added contact's body may travel, from where it is
            to its target: a farther target is not tried until nothing else gets on (a
            sole swung 0.9 m and 0.37 m up two treads of the spiral at once, the COM
            rising 0.27 m over the one stance sole, tipped the robot over).
        reach: ρ [m]: adds onto surfaces farther than this are not tried, and an
            action's ``where`` spans this much of a surface either side of the body.
        joint_security: [rad] the joint-limit dampers' security distance.
        joint_slack: [rad] what a planned configuration keeps beyond it.
        balance_margin: [rad] how far from their limits the joints of a single
            support's limb stay.
        collision_security: [m] the collision dampers' security distance.
        collision_slack: [m] what a planned configuration keeps beyond it.
        step_height: [m] a swing's lift over the highest of its start, its target and
            the surfaces under its path.
        torque_margin: fraction of each effort limit that static torques leave free.
        foot_separation: [m] how far the left sole's centre stays on the left of the
            right one's, along the pelvis's lateral axis.
        pad_tilt: [rad] how far a rolling pad's normal may turn off its surface's.
        pad_least_force: [m g] the least force each force-bearing contact takes along
            its normal in a planned stance borne on a rolling pad among others: a point
            contact has no polygon to keep the centre of pressure off the support's
            edges, so the margin is the COM's from the edge of the other contacts (on
            three pads, a tenth of the way to the third).
    """

    step_length: float = 0.25
    longest_step: float = 0.4
    longest_swing: float = 0.6
    reach: float = 0.8
    joint_security: float = 0.01
    joint_slack: float = 0.005
    balance_margin: float = 0.05
    collision_security: float = 0.005
    collision_slack: float = 0.005
    step_height: float = 0.06
    torque_margin: float = 0.25
    foot_separation: float = 0.12
    pad_tilt: float = 0.3
    pad_least_force: float = 0.1

    @property
    def joint_margin(self) -> float:
        """[rad] how far inside its limits a planned joint stays."""
        return self.joint_security + self.joint_slack

    @property
    def collision_margin(self) -> float:
        """[m] how far apart the bodies of a planned configuration stay."""
        return self.collision_security + self.collision_slack


CAPABILITIES = Capabilities()
