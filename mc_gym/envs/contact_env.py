"""The base of every contact task: the next contact as the action, the real low level
underneath (§3.3's moves and transitions, §4's controller in MuJoCo)."""

from __future__ import annotations

import time
from collections.abc import Mapping
from typing import Any, ClassVar, NamedTuple

import gymnasium as gym
import numpy as np
import pinocchio as pin
from gymnasium import spaces

from mc_gym.envs.contact_env_config import ContactEnvConfig
from mc_gym.envs.goal_potential import goal_potential
from mc_gym.envs.low_level import StaticsLowLevel, WbcLowLevel
from mc_gym.envs.move_table import MoveTable
from mc_gym.envs.observation import ObservationBuilder, nearest_surfaces
from mc_gym.exceptions import InvalidActionError, TaskConfigError
from mc_gym.planning.add_placement import AddPlacement
from mc_gym.planning.milestone_guide import MilestoneGuide
from mc_gym.planning.transition import apply_move
from mc_gym.robots import load_robot
from mc_gym.scenes import Scene, load_scene
from mc_gym.sim import MujocoSim
from mc_gym.stance import Move, RemoveContact, Stance

__all__ = ["ContactEnv", "TaskView"]

TERMS = ("progress", "success", "failed_move", "fall", "step_cost")


class TaskView(NamedTuple):
    """What the agent sees in a state: the observation, the action mask (int8), the
    environment surfaces of the slots (nearest first) and the goal potential [m]."""

    observation: dict[str, np.ndarray]
    action_mask: np.ndarray
    surfaces: list[str]
    potential: float


class ContactEnv(gym.Env[dict[str, np.ndarray], dict[str, Any]]):
    """A multi-contact task: each step adds or removes one contact.

    The step calls :func:`~mc_gym.planning.apply_move`, the IK-and-statics transition
    of the stance search, on the chosen move; a successful transition is then realised
    by the low level: ``"statics"`` places the robot at the transition configuration,
    ``"wbc"`` executes it with the contact FSM and the whole-body QP in MuJoCo, the
    simulator judging the outcome. A failed transition leaves the robot where it was
    (the simulation is put back), with a penalty and ``info["failure"]``; a fall ends
    the episode. See :mod:`mc_gym.envs.move_table` for the action and
    :mod:`mc_gym.envs.observation` for the observation.

    Args:
        render_mode: ``"rgb_array"``, ``"human"`` or None.
        config: the task's settings; or keywords, the config's fields by name and
            anything else a scenario parameter.

    Attributes:
        config: the settings.
        robot: the robot.
        scene: the episode's scene.
        stance: the current stance.
        q: the current configuration (pinocchio's convention).
        v: the current velocity (zero with ``low_level="statics"``).
        guide_path: the scene's milestones (§3.1), aimed at one by one as the stance
            search does: milestone κ is the α term's guide of the next transition.
        milestone: κ, the milestone aimed at.
        moves: the move table of the action.
        low_level: what realises the transitions (its ``sim`` is MuJoCo's, once built).
        timing: wall time [s] spent since construction by part: ``ik``, ``low_level``,
            ``observation``, and with ``low_level="wbc"`` the execution's ``fsm``,
            ``controller``, ``physics`` and ``judge``.
    """

    metadata = {  # noqa: RUF012 (Gymnasium's attribute)
        "render_modes": ["rgb_array", "human"],
        "render_fps": 2,
        "autoreset_mode": gym.vector.AutoresetMode.NEXT_STEP,
    }
    config_class: ClassVar[type[ContactEnvConfig]] = ContactEnvConfig

    def __init__(
        self,
        render_mode: str | None = None,
        config: ContactEnvConfig | None = None,
        **kwargs: Any,
    ) -> None:
        if config is not None and kwargs:
            raise TaskConfigError(f"give a config or keywords, not both (got {sorted(kwargs)})")
        self.config = config or self.config_class.from_kwargs(**kwargs)
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise TaskConfigError(
                f"render_mode must be one of {', '.join(self.metadata['render_modes'])} "
                f"or None, got {render_mode!r}"
            )
        self.render_mode = render_mode
        cfg = self.config
        self.scene = self._load_scene(0 if cfg.scene_seed is None else cfg.scene_seed)
        self.robot = load_robot(self.scene.robot)
        self.moves = MoveTable(
            tuple(self.robot.surfaces),
            cfg.surface_slots,
            AddPlacement(cfg.reach, cfg.yaw_range),
            cfg.mask_distance,
        )
        self.action_space: spaces.Dict = spaces.Dict(
            {
                "move": spaces.Discrete(self.moves.size),
                "where": spaces.Box(-1.0, 1.0, (3,), dtype=np.float32),
            }
        )
        self._observe = ObservationBuilder(self.robot, cfg.surface_slots)
        self.observation_space: spaces.Dict = self._observe.space  # type: ignore[assignment]
        self.low_level: StaticsLowLevel | WbcLowLevel = (
            StaticsLowLevel(self.robot)
            if cfg.low_level == "statics"
            else WbcLowLevel(self.robot, cfg.controller, cfg.fsm, cfg.mpc)
        )
        self._data = self.robot.model.createData()
        self._node_data = self.robot.model.createData()  # for views of other states
        self._viewer: Any = None
        self._viewer_model: Any = None
        self.timing = dict.fromkeys(("ik", "low_level", "observation"), 0.0)
        self._begin(self.scene)

    # --- episode ------------------------------------------------------------------

    def _load_scene(self, seed: int) -> Scene:
        cfg = self.config
        return load_scene(cfg.scene, seed=seed, robot=cfg.robot, **cfg.scene_parameters)

    def _begin(self, scene: Scene) -> None:
        self.guide_path = MilestoneGuide.build(
            self.robot, scene.milestones, self.config.milestone_radius
        )
        self.scene, self.milestone = scene, 0
        self.stance, self.q = scene.start, scene.q_start.copy()
        self.v = np.zeros(self.robot.model.nv)
        self.low_level.reset(scene, self.q)
        self._update()

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[dict[str, np.ndarray], dict[str, Any]]:
        """Start an episode. The scene's seed is ``options["scene_seed"]`` when given,
        else the config's ``scene_seed``, else drawn from the env's generator (within
        the config's ``scene_seeds``)."""
        super().reset(seed=seed)
        cfg = self.config
        options = options or {}
        unknown = sorted(set(options) - {"scene_seed"})
        if unknown:
            raise TaskConfigError(f"unknown reset options {unknown}; the one option is scene_seed")
        scene_seed = options.get("scene_seed", cfg.scene_seed)
        if scene_seed is None:
            low, high = cfg.scene_seeds or (0, 2**31 - 1)
            scene_seed = int(self.np_random.integers(low, high))
        elif isinstance(scene_seed, bool) or not isinstance(scene_seed, int | np.integer):
            raise TaskConfigError(f"scene_seed must be an integer, got {scene_seed!r}")
        scene_seed = int(scene_seed)
        scene = self.scene if scene_seed == self.scene.seed else self._load_scene(scene_seed)
        self._begin(scene)
        terms = dict.fromkeys(TERMS, 0.0)
        if self.render_mode == "human":
            self.render()
        return self._observation, self._info("", "", "", terms, False)

    def step(
        self, action: Mapping[str, Any]
    ) -> tuple[dict[str, np.ndarray], float, bool, bool, dict[str, Any]]:
        """Apply one move (see the class docstring)."""
        index, where = self._check(action)
        weights = self.config.rewards
        terms = dict.fromkeys(TERMS, 0.0)
        terms["step_cost"] = -weights.step_cost
        described = self.moves.describe(index, self._slots)
        failure, reason = "", ""
        if not self._mask[index]:
            failure, reason = "masked_move", f"{described} makes no sense in this stance"
        else:
            move = self._move(index, where)
            started = time.perf_counter()
            transition = apply_move(
                self.robot,
                self.scene,
                self.stance,
                self.q,
                move,
                q_guide=self.guide_path.guide(self.milestone),
                config=self.config.ik,
            )
            self.timing["ik"] += time.perf_counter() - started
            if not transition.success:
                failure, reason = "infeasible", transition.reason
            else:
                started = time.perf_counter()
                outcome = self.low_level.execute(self.stance, transition)
                self.timing["low_level"] += time.perf_counter() - started
                for part, seconds in outcome.timing.items():
                    self.timing[part] = self.timing.get(part, 0.0) + seconds
                self.stance, self.q, self.v = outcome.stance, outcome.q, outcome.v
                failure, reason = outcome.failure, outcome.reason
                if outcome.success:
                    self.milestone = self.guide_path.advance(self.milestone, self.robot.com(self.q))
        fell = failure == "fell"
        if failure:
            terms["failed_move"] = -weights.failed_move
        if fell:
            terms["fall"] = -weights.fall
        before = self._potential
        self._update()
        terms["progress"] = weights.progress * (before - self._potential)
        success = not fell and self.scene.goal_reached(self.stance, self.q)
        if success:
            terms["success"] = weights.success
        if self.render_mode == "human":
            self.render()
        info = self._info(described, failure, reason, terms, success)
        return self._observation, float(sum(terms.values())), success or fell, False, info

    def _check(self, action: Mapping[str, Any]) -> tuple[int, np.ndarray]:
        """The action's move index and ``where``, or an :class:`InvalidActionError`."""
        if not isinstance(action, Mapping) or set(action) != {"move", "where"}:
            keys = sorted(action) if isinstance(action, Mapping) else type(action).__name__
            raise InvalidActionError(f"an action is a dict with keys move and where, got {keys}")
        move = np.asarray(action["move"])
        if move.shape != () or not np.issubdtype(move.dtype, np.integer):
            raise InvalidActionError(
                f"action move must be an integer scalar, got {action['move']!r}"
            )
        if not 0 <= int(move) < self.moves.size:
            raise InvalidActionError(
                f"action move must be in [0, {self.moves.size}), got {int(move)}"
            )
        where = np.asarray(action["where"])
        if where.shape != (3,) or not np.issubdtype(where.dtype, np.floating):
            raise InvalidActionError(
                f"action where must be 3 floats, got shape {where.shape} and dtype {where.dtype}"
            )
        if not np.all(np.isfinite(where)):
            raise InvalidActionError(f"action where must be finite, got {where.tolist()}")
        if np.any(np.abs(where) > 1.0):
            raise InvalidActionError(f"action where must lie in [-1, 1], got {where.tolist()}")
        return int(move), where.astype(float)

    # --- what the agent sees ------------------------------------------------------

    def _update(self) -> None:
        """Slots, mask and observation at the current state."""
        started = time.perf_counter()
        view = self._view(self.stance, self.q, self.v, self._data)
        self._observation, self._mask, self._slots, self._potential = view
        self.timing["observation"] += time.perf_counter() - started

    def _view(self, stance: Stance, q: np.ndarray, v: np.ndarray, data: pin.Data) -> TaskView:
        """What the agent sees at (stance, q, v); ``data`` gets the frame placements."""
        robot = self.robot
        pin.framesForwardKinematics(robot.model, data, q)
        com = robot.com(q)
        positions = {
            name: robot.surface_placement(data, name).translation for name in robot.surfaces
        }
        potential = goal_potential(robot, self.scene, stance, com, positions)
        slots = nearest_surfaces(self.scene, com, self.config.surface_slots)
        mask = self.moves.mask(robot, self.scene, stance, data, slots)
        observation = self._observe(self.scene, stance, q, v, data, slots, com, potential)
        return TaskView(observation, mask, slots, potential)

    def observe(self, stance: Stance, q: np.ndarray) -> TaskView:
        """What the agent would see at rest in ``stance`` at ``q`` (e.g. at a search
        node), the env's own state untouched."""
        return self._view(stance, q, np.zeros(self.robot.model.nv), self._node_data)

    def _info(
        self, move: str, failure: str, reason: str, terms: dict[str, float], success: bool
    ) -> dict[str, Any]:
        return {
            "action_mask": self._mask.copy(),
            "move": move,
            "failure": failure,
            "reason": reason,
            "reward_terms": dict(terms),
            "is_success": success,
            "stance": [f"{c.robot_surface}@{c.env_surface}" for c in self.stance],
            "surfaces": list(self._slots),
        }

    def decode_action(
        self, action: Mapping[str, Any], stance: Stance | None = None, q: np.ndarray | None = None
    ) -> Move:
        """The move an action makes now (an add with its target pose), or at another
        ``stance`` and ``q`` (a search node; the slots and the body's reach there).

        Raises:
            InvalidActionError: an action outside the action space, or only one of
                ``stance`` and ``q``.
        """
        index, where = self._check(action)
        if stance is None and q is None:
            return self._move(index, where)
        if stance is None or q is None:
            raise InvalidActionError("give both the stance and q of the node, or neither")
        slots = self.observe(stance, q).surfaces
        return self.moves.move(self.robot, self.scene, self._node_data, slots, index, where)

    def _move(self, index: int, where: np.ndarray) -> Move:
        return self.moves.move(self.robot, self.scene, self._data, self._slots, index, where)

    def action_for(
        self, move: Move, stance: Stance | None = None, q: np.ndarray | None = None
    ) -> dict[str, Any]:
        """The native action that makes ``move`` (an add aimed at its target; the inverse
        of the action's decoding, within float32), e.g. to replay a search's plan: now,
        or at another ``stance`` and ``q`` (a search node).

        Raises:
            InvalidActionError: the move's surface is in no slot, an add has no target,
                or its target lies beyond the reach of ``where``.
        """
        zero = np.zeros(3, dtype=np.float32)
        if isinstance(move, RemoveContact):
            return {"move": np.int64(self.moves.remove_index(move.robot_surface)), "where": zero}
        data, slots = self._data, self._slots
        if stance is not None or q is not None:
            if stance is None or q is None:
                raise InvalidActionError("give both the stance and q of the node, or neither")
            data, slots = self._node_data, self.observe(stance, q).surfaces
        if move.env_surface not in slots or move.target is None:
            raise InvalidActionError(
                f"cannot express {move}: its surface is in no slot ({', '.join(slots)}) "
                "or it has no target"
            )
        index = self.moves.add_index(move.robot_surface, slots.index(move.env_surface))
        where = self.moves.where(self.robot, self.scene, data, move, move.target)
        return {"move": np.int64(index), "where": where}

    @property
    def surface_slots(self) -> list[str]:
        """The environment surfaces in the observation's slots, nearest first."""
        return list(self._slots)

    def action_masks(self) -> np.ndarray:
        """(M,) bool: the moves that make sense in the current stance."""
        return self._mask.astype(bool)

    # --- pictures -----------------------------------------------------------------

    def render(self) -> np.ndarray | None:
        """An RGB picture (``rgb_array``), or the MuJoCo viewer's update (``human``)."""
        if self.render_mode is None:
            gym.logger.warn("render() called without a render_mode; pass render_mode=...")
            return None
        sim = self.low_level.view(self.q)
        if self.render_mode == "rgb_array":
            return sim.render(640, 480, shadows=False)
        self._show(sim)
        return None

    def _show(self, sim: MujocoSim) -> None:
        import mujoco.viewer

        if self._viewer is not None and self._viewer_model is not sim.model:
            self._viewer.close()
            self._viewer = None
        if self._viewer is None:
            self._viewer = mujoco.viewer.launch_passive(sim.model, sim.data)
            self._viewer_model = sim.model
        self._viewer.sync()

    def close(self) -> None:
        """Release the viewer and the simulation's renderer."""
        if self._viewer is not None:
            self._viewer.close()
            self._viewer = None
        if self.low_level.sim is not None:
            self.low_level.sim.close()
