r"""The contact finite-state machine (§4.1, §4.2.2, §4.2.3) that drives the whole-body QP.

Step :math:`i` goes from stance :math:`\sigma_{i-1}` to :math:`\sigma_i` through the
transition configuration :math:`q_i`. Its meta-state follows the step's nature:

* **move the COM** (a contact is removed): the COM task tracks :math:`c(q_i)` along a
  minimum-jerk profile while the removed contact's normal-force bound ramps down to
  zero; the contact is released once the COM is there and the force is gone;
* **move the contact body** (a contact is added): first the COM moves over the held
  contacts to a configuration balanced with the limb still back (:meth:`_pre_swing`);
  then "go to waypoint" — a 6D task takes the body, turned to its landing orientation,
  to a waypoint lifted ``step_height`` over the highest of its start, its target and
  the surfaces under its path, midway (over the target for a body longer than its
  target surface, a sole onto a rung), collision dampers on — then "go to contact",
  the damper between the body and its target surface off, until the simulator's
  contact force reports the touchdown (a body coming down onto a support past its time
  takes the COM down with it a little); the contact is then held where it landed. The
  COM moves on to :math:`c(q_i)` through the swing.

The configuration task's reference moves by minimum jerk from where the body is to
each state's target configuration.

A gripper on a graspable surface adds "close gripper" after its touchdown and
"open gripper" before its release (the rubber hands of G1 have no fingers: these are
dwell states). Every step ends with a short settle; every state has a time-out.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pinocchio as pin

from mc_gym.contact import ContactPatch
from mc_gym.controllers.control_contact import ControlContact
from mc_gym.controllers.control_state import ControlState
from mc_gym.controllers.fsm_config import FSMConfig
from mc_gym.controllers.min_jerk import min_jerk
from mc_gym.controllers.mpc_com_reference import MpcComReference
from mc_gym.controllers.swing_clearance import overhangs, swing_clearance
from mc_gym.controllers.tasks import AngularMomentumTask, BodyTask, ComTask, PostureTask, Task
from mc_gym.controllers.whole_body_controller import WholeBodyController
from mc_gym.exceptions import McGymError
from mc_gym.planning.ik_statics import solve_ik_statics
from mc_gym.planning.ik_statics_config import IKStaticsConfig
from mc_gym.planning.plan import Plan
from mc_gym.planning.transition import apply_move
from mc_gym.robots import CAPABILITIES
from mc_gym.scenes import Scene
from mc_gym.scenes.scene import contact_patches
from mc_gym.stance import AddContact, Contact, ContactKind, Move, RemoveContact, Stance

__all__ = ["ContactFSM"]

_GRAVITY = 9.81
_UP = np.array([0.0, 0.0, 1.0])
# Landed contacts may overhang their surface by a few millimetres: the force points,
# shrunk by the support scale, stay on it.
_RETARGET = IKStaticsConfig(area_tol=0.02)


class ContactFSM:
    """Steps through a plan, setting the controller's tasks and contacts.

    Args:
        controller: the whole-body controller it drives.
        scene: the scene (target surfaces, their normals).
        plan: the plan (stances and transition configurations).
        config: timings and thresholds.
        com_reference: a centroidal MPC that plans the COM through each step's contact
            phases (None: minimum-jerk COM motions).

    Attributes:
        step: the current step i (1 … N); N + 1 once done.
        state: the current state's name.
        done: every step executed.
        failure: why the execution stopped, or "".
        grasped: robot surfaces whose gripper is closed (the simulator realises them).
    """

    def __init__(
        self,
        controller: WholeBodyController,
        scene: Scene,
        plan: Plan,
        config: FSMConfig | None = None,
        com_reference: MpcComReference | None = None,
    ) -> None:
        self.com_reference = com_reference
        self.controller, self.scene, self.plan = controller, scene, plan
        self.config = config or FSMConfig()
        robot = controller.robot
        self.robot, self.weight = robot, robot.mass * _GRAVITY
        self.com_task = ComTask(robot.com(plan.configurations[0]))
        # Targets the controller can reach: joints inside its dampers' security distance.
        self._retarget_config = replace(
            _RETARGET, joint_margin=controller.config.joint_security + CAPABILITIES.joint_slack
        )
        self.posture_task = PostureTask(plan.configurations[0])
        self.momentum_task = AngularMomentumTask()
        self.body_task: BodyTask | None = None
        self._holds: dict[str, BodyTask] = {}  # released bodies, holding their pose
        self._resting: dict[str, str] = {}  # released bodies not moved since: their surface
        self.step, self.state, self.done, self.failure = 0, "start", False, ""
        self._q_previous = plan.configurations[0]
        # The trunk: the links on no robot surface's limb (G1's pelvis, waist, torso).
        limbs = {j for name in robot.surfaces for j in self._limb(name)}
        self._trunk = [j for j in range(1, robot.model.njoints) if j not in limbs]
        self._entered = 0.0
        self._changed_step = -1
        self._changed: tuple[Contact | None, Contact | None] = (None, None)
        self._held = [self._control_contact(c) for c in plan.stances[0]]
        self.grasped = {c.robot_surface for c in self._held if c.bilateral}
        controller.set_contacts(self._held)
        self._tasks()

    # --- helpers --------------------------------------------------------------------

    def _bilateral(self, contact: Contact) -> bool:
        """A gripper on a graspable surface."""
        surface = self.scene.surfaces[contact.env_surface]
        return self.robot.surfaces[contact.robot_surface].bilateral and surface.graspable

    def _control_contact(self, contact: Contact) -> ControlContact:
        surface = self.scene.surfaces[contact.env_surface]
        rolling = self.robot.surfaces[contact.robot_surface].rolling
        return ControlContact(contact.robot_surface, surface, self._bilateral(contact), rolling)

    def _tasks(self) -> None:
        tasks: list[Task] = [self.com_task, self.posture_task, self.momentum_task]
        tasks += [hold for name, hold in self._holds.items() if name != self._moving]
        self.controller.tasks = tasks + ([self.body_task] if self.body_task else [])

    @property
    def touching(self) -> set[str]:
        """Robot surfaces that may touch the scene now: held contacts, released bodies
        still resting by their surface, and the body landing."""
        names = {c.robot_surface for c in self._held} | set(self._resting)
        return names | ({self.body_task.surface} if self.body_task is not None else set())

    @property
    def _moving(self) -> str | None:
        return None if self.body_task is None else self.body_task.surface

    def _change(self) -> tuple[Contact | None, Contact | None]:
        """(added, removed) contact of the current step (found once a step)."""
        if self._changed_step != self.step:
            before = set(self.plan.stances[self.step - 1].contacts)
            after = set(self.plan.stances[self.step].contacts)
            self._changed = (next(iter(after - before), None), next(iter(before - after), None))
            self._changed_step = self.step
        return self._changed

    def _enter(self, state: str, t: float) -> None:
        self.state, self._entered = state, t
        if state not in ("move_com", "go_to_waypoint", "go_to_contact"):
            # the posture holds where its motion got to
            self.posture_task.target_velocity = self.posture_task.target_acceleration = None

    def _timed_out(self, t: float, duration: float) -> bool:
        return t - self._entered > self.config.timeout_factor * duration + 1.0

    def describe(self) -> str:
        """The current step in words."""
        if not 0 < self.step < len(self.plan.stances):
            return f"step {self.step}"
        added, removed = self._change()
        if added is not None:
            return f"step {self.step} (add {added.robot_surface} on {added.env_surface})"
        assert removed is not None
        return f"step {self.step} (remove {removed.robot_surface})"

    # --- the machine ----------------------------------------------------------------

    def update(self, t: float, state: ControlState, surface_forces: dict[str, np.ndarray]) -> None:
        """Advance the machine at time t [s] with the measured state and contact forces
        (world force [N] the scene exerts on each robot surface's link)."""
        if self.done or self.failure:
            return
        cfg = self.config
        if self.state in ("start", "settle"):
            if self.state == "settle" and t - self._entered < cfg.settle_duration:
                return
            self._next_step(t, state)
            return
        added, removed = self._change()
        elapsed = t - self._entered
        if self.state == "move_com":
            s, _, _ = self._track_com(elapsed, self._com_time, state)
            self._track_posture(elapsed)
            if removed is not None:
                # Unload as far as the COM has actually come (never faster than the
                # reference): a COM short of its goal, or off to a side of its path,
                # still needs the contact.
                span = float(np.linalg.norm(self._com_goal - self._com_start))
                left = float(np.linalg.norm(self._com_goal - state.data.com[0]))
                s = min(s, max(1.0 - left / span, 0.0)) if span > 1e-4 else s
                contact = self.controller.contact(removed.robot_surface)
                floor = cfg.release_force * self.weight
                contact.max_normal_force = floor + (1.0 - s) * (2.0 * self.weight - floor)
            com_error = np.linalg.norm(state.data.com[0] - self.com_task.target)
            if elapsed >= self._com_time and com_error < cfg.com_tolerance:
                if added is not None:
                    self._start_swing(added, t, state)
                else:
                    assert removed is not None
                    opening = self.controller.contact(removed.robot_surface).bilateral
                    self.grasped.discard(removed.robot_surface)
                    self._release(removed, state)  # the body holds while a gripper opens
                    self._enter("open_gripper" if opening else "settle", t)
            elif self._timed_out(t, self._com_time):
                self.failure = (
                    f"{self.describe()}: the COM stayed {com_error:.3f} m from its target"
                )
        elif self.state == "open_gripper":
            if elapsed >= cfg.grip_duration:
                self._enter("settle", t)
        elif self.state in ("go_to_waypoint", "go_to_contact"):
            assert added is not None and self.body_task is not None
            half = 0.5 * self._swing_time
            self._track_body(elapsed, half)
            swung = t - self._swing_started  # the COM and the posture move through both legs
            self._track_com(swung, self._swing_time, state)
            landing_down = self._landing_normal[2] > 0.5 and not self._bilateral(added)
            if self.state == "go_to_contact" and elapsed > half and landing_down:
                self._sink_com(elapsed - half)  # a body coming down onto a support
            self._track_posture(swung)
            if self.state == "go_to_waypoint":
                if elapsed >= half:
                    self._set_leg(self.body_task.target, self._landing)
                    self.controller.set_contacts(
                        self._held,
                        [Contact(added.robot_surface, added.env_surface, None, ContactKind.FREE)],
                    )
                    self._enter("go_to_contact", t)
                return
            surface = self.scene.surfaces[added.env_surface]
            pressed = float(surface_forces[added.robot_surface] @ surface.normal)
            grasp = self._bilateral(added)
            landed = (
                self._at_grasp_pose(state)
                if grasp
                else pressed > cfg.touchdown_force * self.weight and self._landed_on(state, added)
            )
            if landed:
                self._held.append(self._control_contact(added))
                self.controller.set_contacts(self._held)
                self._holds.pop(added.robot_surface, None)
                self.body_task = None
                self._tasks()
                if grasp:
                    self.grasped.add(added.robot_surface)
                self._enter("close_gripper" if grasp else "settle", t)
            elif self._timed_out(t, half):
                height = self._surface_pose(state, added.robot_surface).translation
                off = float((height - surface.center) @ surface.normal)
                self.failure = (
                    f"{self.describe()}: no touchdown (normal force {pressed:.1f} N, the "
                    f"body {off:+.3f} m off {added.env_surface}'s plane)"
                )
        elif self.state == "close_gripper" and elapsed >= cfg.grip_duration:
            self._enter("settle", t)

    def _landed_on(self, state: ControlState, added: Contact) -> bool:
        """The landing body's polygon on its target surface: its vertices within
        ``touchdown_height`` of the plane, its centre over the polygon. A sole pressed on another
        surface on its way (a tread's nosing, the riser below its target) has not
        landed: taken for a touchdown, it was held there, off its plan, and slid."""
        surface = self.scene.surfaces[added.env_surface]
        pose = self._surface_pose(state, added.robot_surface)
        polygon = self.robot.surfaces[added.robot_surface].local_polygon()
        points = np.column_stack([polygon, np.zeros(len(polygon))]) @ pose.rotation.T
        points += pose.translation
        heights = (points - surface.center) @ surface.normal
        near = bool(np.all(np.abs(heights) <= self.config.touchdown_height))
        return near and surface.contains(points.mean(axis=0))

    def _at_grasp_pose(self, state: ControlState) -> bool:
        """The swinging gripper within ``grasp_tolerance`` of its grasp pose (the landing,
        not where the swing's moving reference is: that starts at the waypoint)."""
        assert self.body_task is not None
        position, angle = self.body_task.distance(state, self._landing)
        tolerance = self.config.grasp_tolerance
        return position < tolerance and angle < 10 * tolerance

    def _next_step(self, t: float, state: ControlState) -> None:
        self.step += 1
        if self.step >= len(self.plan.stances):
            self.done = True
            self._enter("done", t)
            return
        # Released bodies held their place through the settle; now the configuration
        # task moves them, the collision dampers keep them off every surface. The one
        # this step adds holds on where it rests until its swing starts (the pre-swing
        # posture balances with it there), by its surface without a damper: left to the
        # configuration task, a crawl's free knee swung its foot 10 cm sideways to help
        # the COM task.
        added, _ = self._change()
        kept = added.robot_surface if added is not None else None
        self._holds = {name: hold for name, hold in self._holds.items() if name == kept}
        q_i = self._retarget(state)
        self._q_i = q_i
        # The limb a step moves may come as close to the trunk as q_i has it.
        limb = [] if added is None else self._limb(added.robot_surface)
        self.controller.set_goal(q_i, limb, self._trunk)
        reference = q_i if added is None else self._pre_swing(state, added, q_i)
        resting = [
            Contact(name, self._resting[name], None, ContactKind.FREE)
            for name in self._holds
            if name in self._resting
        ]
        self.controller.set_contacts(self._held, resting)
        self._tasks()
        self._start_posture(state.q, reference)
        self._q_previous = q_i
        self._com_start = state.data.com[0].copy()
        self._com_goal = self.robot.com(reference)
        # Quasi-static: the min-jerk peak acceleration 5.77 D / T² stays below the bound.
        distance = float(np.linalg.norm(self._com_goal - self._com_start))
        self._com_time = max(
            self.config.com_duration, float(np.sqrt(5.77 * distance / self.config.com_acceleration))
        )
        if self.com_reference is not None:
            before, after = self.plan.stances[self.step - 1], self.plan.stances[self.step]
            # Removing a contact: the FSM unloads it as the COM comes; the plan's last
            # quarter balances without it.
            phases = (
                [(self._patches(before, state), self._com_time)]
                if added is not None
                else [
                    (self._patches(before, state), 0.75 * self._com_time),
                    (self._patches(after, state), 0.25 * self._com_time),
                ]
            )
            self.com_reference.start(phases, self._com_goal, *self._com_state(state))
        self._posture_time = self._com_time
        self._enter("move_com", t)

    def _start_swing(self, added: Contact, t: float, state: ControlState) -> None:
        """From where the body is, through a waypoint over its target, to the target."""
        start = self._surface_pose(state, added.robot_surface)
        surface = self.scene.surfaces[added.env_surface]
        assert self._target_pose is not None
        position, rotation = surface.to_world(self._target_pose)
        target = pin.SE3(rotation, position)
        rise = float((target.translation - start.translation) @ surface.normal)
        # Over the higher of start and target and of the surfaces on the way.
        width = float(
            np.max(np.linalg.norm(self.robot.surfaces[added.robot_surface].vertices, axis=1))
        )
        under = swing_clearance(
            self.scene, start.translation, target.translation, surface.normal, width
        )
        height = max(0.0, rise, under) + self.config.step_height  # above the start
        # Turned to the landing's orientation by the waypoint: a sole still turning as
        # it comes down touches down on its edge (a free foot may hang 50° off flat).
        # A body longer than its target surface comes down over it (swing_clearance).
        over = (
            1.0
            if overhangs(self.robot, added.robot_surface, surface, target, start.translation)
            else 0.5
        )
        waypoint = pin.SE3(
            target.rotation,
            (1.0 - over) * start.translation
            + over * target.translation
            + (height - over * rise) * surface.normal,
        )
        depth = 0.0 if self._bilateral(added) else self.config.approach_depth
        self._landing = pin.SE3(target.rotation, target.translation - depth * surface.normal)
        self._landing_normal = surface.normal
        self._set_leg(start, waypoint)
        path = np.linalg.norm(waypoint.translation - start.translation) + np.linalg.norm(
            self._landing.translation - waypoint.translation
        )
        self._swing_time = max(self.config.swing_duration, float(path) / self.config.swing_speed)
        self.body_task = BodyTask(self.robot, added.robot_surface, start)
        # The COM goes on to c(q_i) with the limb, balanced on the held contacts.
        self._com_start, self._com_goal = self.com_task.target.copy(), self.robot.com(self._q_i)
        if self.com_reference is not None:
            held = Stance(c for c in self.plan.stances[self.step - 1])
            phases = [(self._patches(held, state), self._swing_time)]
            self.com_reference.start(phases, self._com_goal, *self._com_state(state))
        self._resting.pop(added.robot_surface, None)
        self._start_posture(self.posture_task.target, self._q_i)
        self._posture_time = self._swing_time
        self._tasks()
        self._swing_started = t
        self._enter("go_to_waypoint", t)

    def _start_posture(self, start: np.ndarray, goal: np.ndarray) -> None:
        r"""The configuration task's reference from ``start`` to ``goal``, a minimum-jerk
        motion in the tangent space, :math:`q^*(s) = q_0 \oplus s\,(q_g \ominus q_0)`,
        timed like the COM's (a step's posture can differ by most of a radian at the
        waist: a reference that jumps there drags the body off its COM path)."""
        self._posture = (start.copy(), pin.difference(self.robot.model, start, goal))

    def _track_posture(self, elapsed: float) -> None:
        start, delta = self._posture
        s, ds, dds = min_jerk(elapsed, self._posture_time)
        task = self.posture_task
        task.target = pin.integrate(self.robot.model, start, s * delta)
        task.target_velocity, task.target_acceleration = ds * delta, dds * delta

    def _limb(self, robot_surface: str) -> list[int]:
        """The joints of a robot surface's limb: from its link up
        to, not including, the first joint that also carries a surface of another branch
        (G1's and Talos' waists carry both arms: a hand's limb is its arm, and the torso
        takes q_i's posture with the rest of the body, consistent with the COM target)."""
        model, joints = self.robot.model, self.robot.surface_joints
        own = joints[robot_surface]
        branch = set(model.supports[own])
        others = [j for j in joints.values() if j not in branch]
        off = [j for j in others if own not in set(model.supports[j])]  # not below it either
        limb: list[int] = []
        joint = own
        while joint > 1 and not set(model.subtrees[joint]).intersection(off):  # 1: free flyer
            limb.append(joint)
            joint = model.parents[joint]
        return limb

    def _pre_swing(self, state: ControlState, added: Contact, q_i: np.ndarray) -> np.ndarray:
        """Where the body goes before a swing: the moving limb keeps its joints of
        :math:`q_{i-1}`, the rest takes :math:`q_i`'s, re-balanced on the held contacts.

        :math:`c(q_i)` has the limb at its target: a leg or an arm elsewhere moves the COM
        by centimetres (a G1 leg 0.25 m forward: ~3 cm), which the rest of the body,
        asked to keep both the posture and :math:`c(q_i)`, may have no joint range left
        to absorb (a straight knee, an ankle at its limit). The COM target is therefore
        that of a configuration in static equilibrium on the held contacts — the
        IK-and-statics solve (§3.2) guided by the mixed posture — and the COM moves on
        to :math:`c(q_i)` with the limb, through the swing. When that solve fails, the
        mixed posture (the dampers and the COM task share the difference). A limb
        released at the step before stays where it rests (a zero-force contact of the
        solve): balance is not bought by swinging a free leg about. Where no balanced
        posture keeps it there (a trailing sole on the floor below a step up, its ankle
        at its limit: held, it pivoted on its toe and propped the robot 2 cm over its
        COM target), it leaves its rest for the configuration task and the collision
        dampers."""
        mixed = q_i.copy()
        for joint in self._limb(added.robot_surface):
            coordinates = self.robot.model.joints[joint]
            span = slice(coordinates.idx_q, coordinates.idx_q + coordinates.nq)
            mixed[span] = self._q_previous[span]
        held = list(self._measured(state))
        name = added.robot_surface
        if name in self._resting:  # it stays where it was released, if it can
            rest = self._on_surface(state, name, self._resting[name], ContactKind.ZERO_FORCE)
            balanced = self._balanced([*held, rest], mixed)
            if balanced is not None:
                return balanced
            self._holds.pop(name, None)
            self._resting.pop(name)
        balanced = self._balanced(held, mixed)
        return mixed if balanced is None else balanced

    def _balanced(self, contacts: list[Contact], guide: np.ndarray) -> np.ndarray | None:
        """A configuration in static equilibrium on the contacts near ``guide``, or None."""
        try:
            result = solve_ik_statics(
                self.robot, self.scene, contacts, guide, q_guide=guide,
                config=self._retarget_config,
            )  # fmt: skip
        except McGymError:
            return None
        return result.q if result.success else None

    def _measured(self, state: ControlState) -> Stance:
        """The held contacts, at their measured poses."""
        return Stance(self._on_surface(state, c.robot_surface, c.surface.name) for c in self._held)

    def _on_surface(
        self,
        state: ControlState,
        robot_surface: str,
        env_surface: str,
        kind: ContactKind = ContactKind.FIXED,
    ) -> Contact:
        """A contact of a robot surface where it is now, projected on an environment
        surface."""
        pose = self._surface_pose(state, robot_surface)
        (x, y, yaw), _, _ = self.scene.surfaces[env_surface].from_world(
            pose.translation, pose.rotation
        )
        return Contact(robot_surface, env_surface, (x, y, yaw), kind)

    def _retarget(self, state: ControlState) -> np.ndarray:
        """The step's transition configuration re-solved from where the contacts are
        (Algorithm 1's transition, with the held contacts at their measured poses and
        the plan's q_i as guide), so that small landing errors do not accumulate; the
        plan's q_i when that solve fails."""
        planned = self.plan.configurations[self.step]
        added, removed = self._change()
        self._target_pose = added.pose if added is not None else None
        move: Move = (
            AddContact(added.robot_surface, added.env_surface, added.pose)
            if added is not None
            else RemoveContact(removed.robot_surface)  # type: ignore[union-attr]
        )
        try:
            transition = apply_move(
                self.robot,
                self.scene,
                self._measured(state),
                state.q,
                move,
                planned,
                self._retarget_config,
            )
        except McGymError:
            return planned
        if not transition.success:
            return planned
        if added is not None:
            landed = next(c for c in transition.stance if c.robot_surface == added.robot_surface)
            self._target_pose = landed.pose
        return transition.q

    def _release(self, removed: Contact, state: ControlState) -> None:
        """Let go of a contact; its body then holds its pose, lifted ``release_lift``
        off the surface, until the next step."""
        self._held = [c for c in self._held if c.robot_surface != removed.robot_surface]
        self.controller.set_contacts(self._held, [removed])  # it rests there: no damper
        pose = self._surface_pose(state, removed.robot_surface)
        normal = self.scene.surfaces[removed.env_surface].normal
        lifted = pin.SE3(pose.rotation, pose.translation + self.config.release_lift * normal)
        self._holds[removed.robot_surface] = BodyTask(self.robot, removed.robot_surface, lifted)
        self._resting[removed.robot_surface] = removed.env_surface
        self._tasks()

    def _surface_pose(self, state: ControlState, name: str) -> pin.SE3:
        return BodyTask(self.robot, name, pin.SE3.Identity()).pose(state)

    def _track_com(
        self, elapsed: float, duration: float, state: ControlState
    ) -> tuple[float, float, float]:
        """The COM reference: the MPC's when it plans this step, else minimum jerk;
        returns the minimum-jerk phase (it paces the unloading of a removed contact)."""
        s, ds, dds = min_jerk(elapsed, duration)
        if self._follow_mpc(elapsed, state):
            return s, ds, dds
        delta = self._com_goal - self._com_start
        self.com_task.target = self._com_start + s * delta
        self.com_task.target_velocity = ds * delta
        self.com_task.target_acceleration = dds * delta
        return s, ds, dds

    def _sink_com(self, late: float) -> None:
        """A landing ``late`` [s] past its nominal time: the COM reference goes down with
        the body's, at ``descent_speed`` and by at most ``landing_sink``."""
        cfg = self.config
        sink = cfg.descent_speed * late
        task = self.com_task
        task.target = task.target - min(sink, cfg.landing_sink) * _UP
        if sink < cfg.landing_sink:
            task.target_velocity = task.target_velocity - cfg.descent_speed * _UP

    def _follow_mpc(self, elapsed: float, state: ControlState) -> bool:
        """Set the COM task from the MPC's plan; False when no MPC plans this step."""
        if self.com_reference is None:
            return False
        reference = self.com_reference.sample(elapsed, *self._com_state(state))
        if reference is None:
            return False
        task = self.com_task
        task.target, task.target_velocity, task.target_acceleration = reference
        return True

    @staticmethod
    def _com_state(state: ControlState) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Measured COM position and velocity, and angular momentum about the COM."""
        data = state.data
        return data.com[0].copy(), data.vcom[0].copy(), data.hg.angular.copy()

    def _patches(self, stance: Stance, state: ControlState) -> list[ContactPatch]:
        """World patches of a stance's contacts, the bodies where they are now."""
        data = self.robot.scratch_data
        pin.framesForwardKinematics(self.robot.model, data, state.q)
        return contact_patches(self.robot, self.scene.surfaces, stance, data)

    def _set_leg(self, start: pin.SE3, goal: pin.SE3) -> None:
        """A leg of the swing, from start to goal: its translation and rotation vector
        (in the start frame and in the world)."""
        turn = pin.log3(start.rotation.T @ goal.rotation)
        delta = goal.translation - start.translation
        self._leg = (start, delta, turn, start.rotation @ turn)

    def _track_body(self, elapsed: float, duration: float) -> None:
        """The swing's reference on its current leg: the rotation by minimum jerk over
        the leg; the translation split along the landing normal :math:`n`, which leads
        on the way up (over the leg's first 60 %, the rest from 20 %) and trails on the
        way down (the rest over the first 80 %, along :math:`n` from 40 %): the body
        rises before it moves across, and moves across before it comes down."""
        assert self.body_task is not None
        s, ds, dds = min_jerk(elapsed, duration)
        start, delta, turn, spin = self._leg
        normal = self._landing_normal
        along = float(delta @ normal) * normal
        across = delta - along
        if self.state == "go_to_waypoint":
            up, side = (
                min_jerk(elapsed, 0.6 * duration),
                min_jerk(elapsed - 0.2 * duration, 0.8 * duration),
            )
        else:
            side, up = (
                min_jerk(elapsed, 0.8 * duration),
                min_jerk(elapsed - 0.4 * duration, 0.6 * duration),
            )
        position, speed, acceleration = (up[k] * along + side[k] * across for k in range(3))
        target = pin.SE3(start.rotation @ pin.exp3(s * turn), start.translation + position)
        velocity = np.concatenate([speed, ds * spin])
        if self.state == "go_to_contact" and elapsed > duration:
            # Not down yet: keep descending towards the surface until the touchdown.
            target.translation = (
                target.translation - self.config.descent_speed * (elapsed - duration) * normal
            )
            velocity[:3] = -self.config.descent_speed * normal
        self.body_task.set_reference(target, velocity, np.concatenate([acceleration, dds * spin]))
