"""Best-first contact-switching search over stances (§3.3, Algorithm 1).

A priority queue of stances, each with the configuration that reached it; expanding a
stance tries its moves — every allowed contact added as c̄ (free) with obj₁, every
contact removed through ĉ with obj₂ — and pushes each new stance that a successful
transition reaches. Stances are revisits when their contacts match to a grid of poses.
The priority (``heuristic``) and the order of moves (``move_prior``) are pluggable:
learned policies plug in there.
"""

from __future__ import annotations

import heapq
import itertools
import math
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np
import pinocchio as pin

from mc_gym.exceptions import McGymError
from mc_gym.planning.add_placement import AddPlacement, clamp_target, wrap_angle
from mc_gym.planning.ik_statics import solve_ik_statics
from mc_gym.planning.ik_statics_config import IKStaticsConfig
from mc_gym.planning.milestone_guide import MilestoneGuide
from mc_gym.planning.plan import Plan
from mc_gym.planning.transition import Transition, apply_move, moves, placement_margin
from mc_gym.robots import CAPABILITIES, Robot
from mc_gym.scenes import EnvSurface, Scene, scene_reference
from mc_gym.stance import AddContact, Move, Stance

__all__ = [
    "RankedMoves",
    "SearchError",
    "StanceSearch",
    "goal_distance",
    "goal_point",
    "stance_key",
]

Heuristic = Callable[[Stance, np.ndarray], float]
_SAME_TARGET = 1e-3  # [m] targets closer than this give one transition
_FAR = 0.1  # [m] a failed add whose body stays this far from the surface skips its other targets
_PROGRESS = 0.05  # [m] a child this much better than its stance ends a partial expansion
_PLATEAU = 1e-3  # [m] a child whose priority exceeds its parent's by less does not worsen it
_RARE = 0.05  # a pair that gives progress less often is tried once the queue runs dry
_TURN = math.pi / 8  # [rad] the most an added contact turns towards the guide's heading
_LEVEL = math.cos(math.pi / 4)  # a surface whose normal is this close to vertical is level


@dataclass
class RankedMoves:
    """What a ``move_prior`` may return instead of a plain sequence: the moves to try,
    in order, and moves kept as a last resort, tried only once the queue runs dry (as
    lunges are): ranked low, not pruned, so the search stays complete."""

    first: list[Move]
    last_resort: list[Move]


MovePrior = Callable[[Stance, np.ndarray, list[Move]], Sequence[Move] | RankedMoves]


class SearchError(McGymError, ValueError):
    """A search request that cannot be planned: bad start, unreachable goal, bad limit."""


@dataclass(order=True)
class _Node:
    priority: float
    order: int
    stance: Stance = field(compare=False)
    q: np.ndarray = field(compare=False)
    parent: _Node | None = field(compare=False, default=None)
    depth: int = field(compare=False, default=0)
    milestone: int = field(compare=False, default=0)  # κ: the milestone aimed at
    move: Move | None = field(compare=False, default=None)  # the move that made it
    untried: list[Move] | None = field(compare=False, default=None)  # None: not expanded yet
    # Tried once the queue runs dry: lunges (beyond the longest step), and the moves a
    # prior ranked as a last resort.
    last_resort: list[Move] = field(compare=False, default_factory=list)
    distance: float = field(compare=False, default=0.0)  # the heuristic's value


def goal_point(scene: Scene) -> np.ndarray:
    """Where [m] the COM heads for, (x, y): the goal's COM centre, else the mean of the
    goal surfaces' centres."""
    if scene.goal.com_center is not None:
        return np.asarray(scene.goal.com_center, dtype=float)
    return np.mean([scene.surfaces[s].center[:2] for s in scene.goal.surfaces], axis=0)


def goal_distance(robot: Robot, scene: Scene, stance: Stance, q: np.ndarray) -> float:
    """Default priority: how far [m] the stance at q is from the goal.

    The horizontal COM distance to the goal point, plus, for each goal robot surface
    not yet on a goal surface, its distance to the nearest goal surface centre — to its
    polygon where the stance already touches that surface (a knee lifted off the floor
    it crawls on, a foot off the floor it walks on, is a step away from the goal, not
    the floor's half-length) — plus the COM height still missing.
    """
    com = robot.com(q)
    data = robot.scratch_data
    pin.framesForwardKinematics(robot.model, data, q)
    goal = scene.goal
    distance = float(np.linalg.norm(com[:2] - goal_point(scene)))
    on_goal = {c.robot_surface for c in stance if c.env_surface in goal.surfaces}
    touched = {c.env_surface for c in stance} & set(goal.surfaces)
    for name in goal.robot_surfaces:
        if name not in on_goal:
            position = robot.surface_placement(data, name).translation
            distance += min(
                scene.surfaces[s].distance(position)
                if s in touched
                else float(np.linalg.norm(position - scene.surfaces[s].center))
                for s in goal.surfaces
            )
    if goal.exclusive:
        distance += 0.5 * len(set(stance.robot_surfaces) - set(goal.robot_surfaces))
    if goal.com_min_height is not None:
        distance += max(0.0, goal.com_min_height - float(com[2]))
    return distance


def stance_key(stance: Stance, pose_grid: tuple[float, float] = (0.05, 0.3)) -> tuple:
    """What makes two stances the same for the search: their contacts by surfaces, the
    poses on a grid of (position [m], yaw [rad]) cells."""
    step, turn = pose_grid
    return tuple(
        (
            c.robot_surface,
            c.env_surface,
            round(c.pose[0] / step),
            round(c.pose[1] / step),
            round(c.pose[2] / turn),
        )
        for c in stance
        if c.pose is not None
    )


def _heading(q: np.ndarray) -> float:
    """Yaw [rad] of the base's forward axis."""
    forward = pin.Quaternion(q[6], q[3], q[4], q[5]).matrix()[:, 0]
    return float(np.arctan2(forward[1], forward[0]))


def _upright(q: np.ndarray) -> bool:
    """Whether the base stands (its z axis within 45° of vertical): then its forward
    axis's yaw is the way the body faces. On all fours (G1's base pitched 104°) that
    axis points down, its horizontal part a quarter of it: the crawl's milestones face
    nothing (turning to them, the crawl's search ended 1.97 m from its goal in 60 s,
    against 0.43–0.90 m without)."""
    return bool(pin.Quaternion(q[6], q[3], q[4], q[5]).matrix()[2, 2] > _LEVEL)


def _yaw(rotation: np.ndarray) -> float:
    """World yaw [rad] of a frame's x axis."""
    return float(np.arctan2(rotation[1, 0], rotation[0, 0]))


def _pair(move: Move) -> tuple[str, str, str]:
    """A move's kind and surfaces, without its target."""
    if isinstance(move, AddContact):
        return ("add", move.robot_surface, move.env_surface)
    return ("remove", move.robot_surface, "")


def _rate(record: dict[tuple[str, str, str], list[int]], move: Move) -> float:
    """Laplace estimate, from ``record`` (pair -> [children no worse than their parent,
    attempts]), of the chance that a move of this pair gives a child no worse than its
    parent."""
    no_worse, attempts = record.get(_pair(move), (0, 0))
    return (no_worse + 1) / (attempts + 2)


class StanceSearch:
    """Algorithm 1 on the IK-and-statics solver.

    Args:
        robot: the robot.
        scene: the scene (start, goal, allowed pairs).
        heuristic: priority of a stance at a configuration (lower first); default
            :func:`goal_distance`.
        move_prior: orders (or prunes) the moves of a stance before they are tried.
        config: IK-and-statics settings.
        step_length: how far [m] an added contact's target lies from where its robot
            surface is, towards the goal.
        longest_step: how far [m] ahead of its place about the COM an added contact's
            target may lie, once clamped onto its surface, to be tried with the other
            moves; a target farther on (the nearest placement on the stone after next)
            waits until the queue runs dry, tried only where nothing shorter gets on.
        longest_swing: how far [m] an added contact's body may travel to its target to be
            tried with the other moves; a farther one waits the same way.
        reach: moves onto surfaces farther than this [m] from the robot surface are
            not tried; ρ of the targets' window (:class:`AddPlacement`, the task's
            ``reach``).
        yaw_range: ψ_max of the targets' window [rad] (the task's ``yaw_range``).
        pose_grid: (position [m], yaw [rad]) cells that make two stances the same.
        milestone_radius: the COM this close [m] to a milestone's reaches it; the
            milestones (§3.1) are the guide of the α term, one by one.
        milestones: guide configurations, in order (default: the scene's; see
            :func:`~mc_gym.planning.plan_guide_path` for an RRT's).
        face_milestones: added soles (the start stance's robot surfaces, put on level
            surfaces) turn towards the heading of the milestone aimed at, and targets
            are placed in its frame (:meth:`_turn`), where the milestone's base
            stands upright (a crawl's faces nothing). None: with the scene's own
            milestones only (by default, or ``scene.milestones`` itself passed), whose
            headings are set along the route; an RRT's are drawn
            at random about the goal's direction (the walk's turns 156° over 3 m).
        partial_expansion: expand a stance move by move and stop at the first child
            ``_PROGRESS`` (5 cm) better than it, the stance going back to the queue with
            the moves left (partial-expansion best-first search): a long plan costs a
            few IK-and-statics calls per transition instead of every move of every
            stance. The moves are tried in order of how often their (robot surface,
            environment surface) pair has given a child no worse than its parent so
            far in this search; a stance whose moves left have (nearly) never done so
            (a sole put on the floor while crawling) waits until the queue runs dry.
            Plans come out longer (the first step that helps, not the best one).
        progress_margin: with partial expansion, a child this much [m] better than
            its stance ends the expansion (default ``_PROGRESS``, 5 cm); a negative
            margin lets a child up to that much worse end it too, the stance then
            waiting behind the child (a learned guide's first choice is followed).
        rank_by_pair: with partial expansion, try the moves in order of their pair's
            record (above); False keeps the ``move_prior``'s order (a learned guide's
            ranking) and sets no stance aside.
        max_depth: the most transitions a plan may have (a task's episode length: a
            plan must replay within it); a stance this deep is not expanded. None: no
            bound.

    Attributes:
        stats: ``ik_calls``, ``expanded``, ``time`` [s], ``best_distance`` [m], readable
            after a search, found or not.
    """

    def __init__(
        self,
        robot: Robot,
        scene: Scene,
        heuristic: Heuristic | None = None,
        move_prior: MovePrior | None = None,
        config: IKStaticsConfig | None = None,
        step_length: float = CAPABILITIES.step_length,
        longest_step: float = CAPABILITIES.longest_step,
        longest_swing: float = CAPABILITIES.longest_swing,
        reach: float = CAPABILITIES.reach,
        yaw_range: float = math.pi / 4,
        pose_grid: tuple[float, float] = (0.05, 0.3),
        milestone_radius: float = 0.2,
        milestones: Sequence[np.ndarray] | None = None,
        face_milestones: bool | None = None,
        partial_expansion: bool = False,
        progress_margin: float = _PROGRESS,
        rank_by_pair: bool = True,
        max_depth: int | None = None,
    ) -> None:
        if max_depth is not None and max_depth < 1:
            raise SearchError(f"max_depth must be at least 1, got {max_depth}")
        self.robot, self.scene, self.config = robot, scene, config or IKStaticsConfig()
        self.heuristic = heuristic or (lambda stance, q: goal_distance(robot, scene, stance, q))
        self.move_prior = move_prior
        self.step_length, self.reach, self.pose_grid = step_length, reach, pose_grid
        self.longest_step, self.longest_swing = longest_step, longest_swing
        self.placement = AddPlacement(reach, yaw_range)
        self.partial_expansion = partial_expansion
        self.progress_margin, self.rank_by_pair = progress_margin, rank_by_pair
        self.max_depth = max_depth
        self.stats: dict[str, float] = {
            "ik_calls": 0,
            "expanded": 0,
            "time": 0.0,
            "best_distance": float("inf"),
        }
        reachable = {s for r, s in scene.allowed_pairs if r in scene.goal.robot_surfaces}
        for name in scene.goal.robot_surfaces:
            if not any(s in reachable for s in scene.goal.surfaces):
                raise SearchError(
                    f"goal: no allowed pair puts {name} on {', '.join(scene.goal.surfaces)}"
                )
        start = solve_ik_statics(robot, scene, list(scene.start), scene.q_start, config=self.config)
        if not start.success:
            raise SearchError(f"the start stance is not in static equilibrium: {start.reason}")
        self._nominal = self._offsets(scene.q_start)
        self._nominal_yaw = self._yaw_offsets(scene)
        self.guide_path = MilestoneGuide.build(
            robot, scene.milestones if milestones is None else milestones, milestone_radius
        )
        own = milestones is None or milestones is scene.milestones
        self.face_milestones = own if face_milestones is None else face_milestones

    @property
    def milestones(self) -> tuple[np.ndarray, ...]:
        """The guide configurations aimed at, in order."""
        return self.guide_path.milestones

    def _offsets(self, q: np.ndarray) -> dict[str, np.ndarray]:
        """Horizontal position of every robot surface relative to the COM, in the base's
        heading frame: where a body sits in the start posture."""
        data = self.robot.scratch_data
        pin.framesForwardKinematics(self.robot.model, data, q)
        com, yaw = self.robot.com(q)[:2], _heading(q)
        c, s = np.cos(yaw), np.sin(yaw)
        to_base = np.array([[c, s], [-s, c]])
        return {
            name: to_base @ (self.robot.surface_placement(data, name).translation[:2] - com)
            for name in self.robot.surfaces
        }

    def _yaw_offsets(self, scene: Scene) -> dict[str, float]:
        """World yaw [rad] of each start contact's robot surface less the base's heading
        in the start configuration: how the start posture turns a sole (a knee) on
        level ground relative to the body."""
        data = self.robot.scratch_data
        pin.framesForwardKinematics(self.robot.model, data, scene.q_start)
        heading = _heading(scene.q_start)
        return {
            contact.robot_surface: wrap_angle(
                _yaw(self.robot.surface_placement(data, contact.robot_surface).rotation) - heading
            )
            for contact in scene.start
        }

    def _turn(self, data: pin.Data, move: AddContact, surface: EnvSurface, facing: float) -> float:
        r"""How far [rad] an added contact turns on its surface: a start contact's robot
        surface put on a level surface turns towards the yaw it has in the start posture
        about the heading the body faces,

        .. math:: \Delta\psi = \operatorname{clip}\big(\psi_{\text{facing}} + \delta
            - \psi_{\text{now}}, -\Delta_{\max}, \Delta_{\max}\big),

        with :math:`\delta` its start offset (:meth:`_yaw_offsets`) and
        :math:`\Delta_{\max}` = π/8 per step, :math:`\psi_{\text{facing}}` the heading of
        the milestone aimed at (the guide's orientation). Other contacts (a hand on a
        rail, a palm on a wall) keep their yaw, and so does every contact once the last
        milestone is passed (or without a guide, or without ``face_milestones``)."""
        offset = self._nominal_yaw.get(move.robot_surface)
        if offset is None or surface.rotation[2, 2] < _LEVEL:
            return 0.0
        now = _yaw(self.robot.surface_placement(data, move.robot_surface).rotation)
        return float(np.clip(wrap_angle(facing + offset - now), -_TURN, _TURN))

    def _aim(self, milestone: int) -> np.ndarray:
        """Where the COM heads for: milestone κ's COM, then the goal."""
        aim = self.guide_path.aim(milestone)
        return goal_point(self.scene) if aim is None else aim

    def _targets(
        self, q: np.ndarray, move: AddContact, milestone: int = 0
    ) -> list[tuple[tuple[float, float, float], bool]]:
        """Where to aim an added contact: steps of decreasing length towards the current
        milestone (then the goal), on its surface (the first the longest), each with
        whether its surface moves it more than ``longest_step`` ahead, or the body
        farther than ``longest_swing`` (a lunge); a target
        an earlier one repeats (within 1 mm: on a narrow surface such as a rung the
        steps clamp to one point) is left out, its transition being the same."""
        data = self.robot.scratch_data
        pin.framesForwardKinematics(self.robot.model, data, q)
        placement = self.robot.surface_placement(data, move.robot_surface)
        surface = self.scene.surfaces[move.env_surface]
        (x, y, yaw), distance, _ = surface.from_world(placement.translation, placement.rotation)
        if abs(distance) > self.reach:
            return []
        com = self.robot.com(q)[:2]
        heading = self._aim(milestone) - com
        norm = float(np.linalg.norm(heading))
        direction = np.zeros(2) if norm < 1e-9 else heading / norm
        guide = self.guide_path.guide(milestone) if self.face_milestones else None
        facing = None if guide is None or not _upright(guide) else _heading(guide)
        # The body faces the milestone's heading (else its base's) in the step's frame.
        body = _heading(q) if facing is None else facing
        c, s = np.cos(body), np.sin(body)
        if facing is not None:
            yaw = wrap_angle(yaw + self._turn(data, move, surface, facing))
        # Keep the body where the start posture has it about the COM, a step further on.
        nominal = com + np.array([[c, -s], [s, c]]) @ self._nominal[move.robot_surface]
        E = surface.rotation[:, :2]
        margin = placement_margin(self.robot, move.robot_surface, surface)
        targets: list[tuple[tuple[float, float, float], bool]] = []
        for fraction in (1.0, 0.5, 0.0):
            desired = np.append(
                nominal + fraction * self.step_length * direction, placement.translation[2]
            )
            xy = clamp_target(surface, E.T @ (desired - surface.center), margin)
            if np.linalg.norm(xy - [x, y]) > self.reach:
                continue
            advance = ((surface.center + E @ xy)[:2] - nominal) @ direction
            # The target as a task's action writes it (float32 ``where``), so that the
            # plan replays move for move through the task.
            pose = (float(xy[0]), float(xy[1]), float(yaw))
            where = self.placement.where(self.robot, data, surface, move.robot_surface, pose)
            if np.any(np.abs(where) > 1.0):
                continue
            target = self.placement.target(self.robot, data, surface, move.robot_surface, where)
            if all(
                np.linalg.norm(np.subtract(target[:2], t[:2])) > _SAME_TARGET for t, _ in targets
            ):
                swing = np.linalg.norm(surface.center + E @ target[:2] - placement.translation)
                lunge = advance > self.longest_step or swing > self.longest_swing
                targets.append((target, bool(lunge)))
        return targets

    def plan(
        self,
        time_limit: float = 60.0,
        progress: Callable[[dict[str, float]], None] | None = None,
        on_transition: Callable[[Stance, np.ndarray, Transition], None] | None = None,
    ) -> Plan | None:
        """Search until the goal is reached or ``time_limit`` [s] passes.

        Args:
            time_limit: wall-time budget [s].
            progress: called with :attr:`stats` after each expansion.
            on_transition: called with the node's stance and configuration and the
                transition of every IK-and-statics attempt, solved or not (e.g. to
                record the examples of a feasibility model).

        Returns:
            The plan, or None when no plan is found in time (``stats`` stay readable).
        """
        if not time_limit > 0:
            raise SearchError(f"time_limit must be positive, got {time_limit}")
        started = time.perf_counter()
        counter = itertools.count()
        scene, robot = self.scene, self.robot
        h0 = self.heuristic(scene.start, scene.q_start)
        root = _Node(h0, next(counter), scene.start, scene.q_start, distance=h0)
        queue = [root]
        visited = {stance_key(scene.start, self.pose_grid)}
        self.stats.update(ik_calls=0, expanded=0, best_distance=root.priority)
        record: dict[tuple[str, str, str], list[int]] = {}  # pair -> [no worse, tried]
        set_aside: list[_Node] = []  # stances whose moves left are all rare
        rank = self.partial_expansion and self.rank_by_pair
        rare = _RARE if rank else 0.0
        lunging: list[_Node] = []  # expanded stances with last-resort moves (lunges, deferred)
        while (queue or set_aside or lunging) and time.perf_counter() - started < time_limit:
            if not queue and not set_aside:
                for waiting in lunging:
                    waiting.untried = [*(waiting.untried or []), *waiting.last_resort]
                    waiting.last_resort = []
                set_aside, lunging = lunging, []
            if not queue:
                for waiting in set_aside:
                    waiting.order = next(counter)
                    heapq.heappush(queue, waiting)
                set_aside.clear()
                rare = 0.0  # nothing else left: every move is tried
            node = heapq.heappop(queue)
            if node.untried is None:
                if scene.goal_reached(node.stance, node.q):
                    self.stats["time"] = time.perf_counter() - started
                    return self._plan(node)
                if self.max_depth is not None and node.depth >= self.max_depth:
                    continue  # a plan through it would be longer than allowed
                self.stats["expanded"] += 1
                self.stats["time"] = time.perf_counter() - started
                if progress is not None:
                    progress(self.stats)
                node.untried = self._expansion(node)
                if node.last_resort:
                    lunging.append(node)
                if rank:
                    node.untried.sort(key=lambda m: -_rate(record, m))
            while node.untried:
                if time.perf_counter() - started >= time_limit:
                    break
                if _rate(record, node.untried[0]) < rare:
                    # What is left are moves whose pairs have (nearly) never given
                    # progress (a sole put on the floor while crawling): they wait until
                    # the queue runs dry.
                    set_aside.append(node)
                    break
                move = node.untried.pop(0)
                transition = apply_move(
                    robot,
                    scene,
                    node.stance,
                    node.q,
                    move,
                    q_guide=self.guide_path.guide(node.milestone),
                    config=self.config,
                )
                self.stats["ik_calls"] += 1
                tally = record.setdefault(_pair(move), [0, 0])
                tally[1] += 1
                if on_transition is not None:
                    on_transition(node.stance, node.q, transition)
                if not transition.success:
                    if isinstance(move, AddContact) and self._fell_short(move, transition.q):
                        # Its other targets, nearer, are for a body that does get there.
                        node.untried = [m for m in node.untried if _pair(m) != _pair(move)]
                    continue
                key = stance_key(transition.stance, self.pose_grid)
                if key in visited:
                    continue
                visited.add(key)
                distance = self.heuristic(transition.stance, transition.q)
                tally[0] += int(distance < node.distance + _PLATEAU)
                self.stats["best_distance"] = min(self.stats["best_distance"], distance)
                milestone = self.guide_path.advance(node.milestone, robot.com(transition.q))
                child = _Node(
                    distance,
                    next(counter),
                    transition.stance,
                    transition.q,
                    node,
                    node.depth + 1,
                    milestone,
                    move,
                    distance=distance,
                )
                heapq.heappush(queue, child)
                ahead = distance < node.distance - self.progress_margin
                if self.partial_expansion and ahead and node.untried:
                    # A step better (not a hand slid along its rail): the child goes
                    # first, the stance waits behind it with its other moves.
                    node.priority = max(node.priority, child.priority)
                    node.order = next(counter)
                    heapq.heappush(queue, node)
                    break
        self.stats["time"] = time.perf_counter() - started
        return None

    def _fell_short(self, move: AddContact, q: np.ndarray) -> bool:
        """Whether a failed add left its body farther than ``_FAR`` from the surface: the
        limb cannot get there from this stance (a knee onto a floor panel while standing),
        whichever target on the surface it aims at."""
        data = self.robot.scratch_data
        pin.framesForwardKinematics(self.robot.model, data, q)
        position = self.robot.surface_placement(data, move.robot_surface).translation
        return self.scene.surfaces[move.env_surface].distance(position) > _FAR

    def _expansion(self, node: _Node) -> list[Move]:
        """The moves of a stance, each add once per target; the lunges and the prior's
        last resort go to ``node.last_resort``."""
        candidates: Sequence[Move] = moves(node.stance, self.scene)
        last: Sequence[Move] = []
        if self.move_prior is not None:
            ranked = self.move_prior(node.stance, node.q, list(candidates))
            if isinstance(ranked, RankedMoves):
                candidates, last = ranked.first, ranked.last_resort
            else:
                candidates = ranked
        expanded: list[Move] = []
        tagged = [(m, True) for m in candidates] + [(m, False) for m in last]
        for move, first in tagged:
            if isinstance(move, AddContact) and move.target is None:
                for target, lunge in self._targets(node.q, move, node.milestone):
                    add = AddContact(move.robot_surface, move.env_surface, target)
                    (node.last_resort if lunge or not first else expanded).append(add)
            else:
                (expanded if first else node.last_resort).append(move)
        return expanded

    def _plan(self, node: _Node) -> Plan:
        chain = []
        while node is not None:
            chain.append(node)
            node = node.parent  # type: ignore[assignment]
        chain.reverse()
        return Plan(
            scene_reference(self.scene),
            self.scene.seed,
            self.robot.name,
            [n.stance for n in chain],
            [n.q for n in chain],
            dict(self.stats),
            dict(self.scene.parameters),
            [n.move for n in chain[1:] if n.move is not None],
        )
