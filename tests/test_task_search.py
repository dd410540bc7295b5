"""The stance search in agreement with the tasks: plans replay move for move."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import mc_gym  # noqa: F401 (registers the tasks)
from mc_gym.envs.policies import SearchPolicy
from mc_gym.envs.task_search import action_index, task_search
from mc_gym.exceptions import McGymError, TaskConfigError
from mc_gym.planning import Plan, StanceSearch
from mc_gym.stance import AddContact, RemoveContact

# Seeds no other test uses.
REPLAYS = [
    ("mc_gym/Walk-v0", 31),
    ("mc_gym/Stairs-v0", 32),
    ("mc_gym/SteppingStones-v0", 37),
    ("mc_gym/TiltedSpiral-v0", 34),
]


@pytest.mark.parametrize(("task", "seed"), REPLAYS)
def test_a_plan_replays_through_its_task_move_for_move(task: str, seed: int) -> None:
    """Each move of a task search's plan is an unmasked action of the task (an add aimed
    at the search's target, within float32); replayed, it reaches the plan's stance at
    the plan's configuration, and the last one reaches the goal."""
    env = gym.make(task, low_level="statics")
    base = env.unwrapped
    _, info = env.reset(seed=0, options={"scene_seed": seed})
    policy = SearchPolicy(time_limit=60.0)
    policy.reset(base)
    plan = policy.plan
    assert plan is not None and len(plan.moves) == len(plan)
    for step, move in enumerate(plan.moves, 1):
        action = policy(base, info)
        assert action is not None
        assert info["action_mask"][action["move"]] == 1
        decoded = base.decode_action(action)
        assert type(decoded) is type(move) and decoded.robot_surface == move.robot_surface
        if isinstance(move, AddContact):
            np.testing.assert_allclose(decoded.target, move.target, atol=1e-6)  # type: ignore[arg-type]
        _, _, terminated, _, info = env.step(action)
        assert info["failure"] == "", f"move {step} {info['move']}: {info['reason']}"
        assert base.stance == plan.stances[step]
        np.testing.assert_allclose(base.q, plan.configurations[step], atol=1e-9)
    assert info["is_success"] and terminated
    assert policy(base, info) is None  # the plan is done


def test_plans_keep_their_moves_through_json(tmp_path) -> None:
    """A plan stores the move that made each stance (an add with the search's target);
    a file without moves reads them off the stances; a move that does not make its
    stance is refused."""
    env = gym.make("mc_gym/Walk-v0", low_level="statics")
    env.reset(seed=0)
    plan = task_search(env.unwrapped).plan(time_limit=60.0)
    assert plan is not None
    plan.save(tmp_path / "plan.json")
    again = Plan.load(tmp_path / "plan.json")
    assert again.moves == plan.moves
    adds = [m for m in plan.moves if isinstance(m, AddContact)]
    assert adds and all(m.target is not None for m in adds)
    derived = Plan(plan.scene, plan.seed, plan.robot, plan.stances, plan.configurations)
    for move, read in zip(plan.moves, derived.moves, strict=True):
        assert type(move) is type(read) and move.robot_surface == read.robot_surface
    wrong = [RemoveContact("left_hand"), *plan.moves[1:]]
    with pytest.raises(McGymError, match=r"moves\[0\]: RemoveContact"):
        Plan(plan.scene, plan.seed, plan.robot, plan.stances, plan.configurations, moves=wrong)


def test_task_plans_are_no_longer_than_the_episode() -> None:
    """The task's search takes the episode's length as its depth bound: with a bound of
    one transition, only the start stance is expanded and no plan comes (the walk needs
    dozens), the stats readable; a bound below one is refused."""
    env = gym.make("mc_gym/Walk-v0", low_level="statics")
    env.reset(seed=0)
    base = env.unwrapped
    assert task_search(base).max_depth == env.spec.max_episode_steps == 60  # type: ignore[union-attr]
    search = task_search(base)
    search.max_depth = 1
    expanded_from = []
    plan = search.plan(time_limit=60.0, on_transition=lambda s, q, t: expanded_from.append(s))
    assert plan is None and search.stats["expanded"] == 1
    assert expanded_from and all(s == base.scene.start for s in expanded_from)
    with pytest.raises(McGymError, match="max_depth must be at least 1"):
        StanceSearch(base.robot, base.scene, max_depth=0)


def test_observe_a_node_leaves_the_env_as_it_was() -> None:
    """`ContactEnv.observe` gives the observation and mask the env has in that state,
    and expressing a move at another node does not disturb the current one."""
    env = gym.make("mc_gym/Stairs-v0", low_level="statics")
    obs, info = env.reset(seed=3)
    base = env.unwrapped
    view = base.observe(base.stance, base.q)
    for key, value in obs.items():
        np.testing.assert_array_equal(view.observation[key], value)
    np.testing.assert_array_equal(view.action_mask, info["action_mask"])
    move = RemoveContact("right_foot")
    index = action_index(base, move, view.surfaces)
    assert base.action_for(move, base.stance, base.q)["move"] == index
    np.testing.assert_array_equal(base.action_masks(), info["action_mask"].astype(bool))


def test_reset_takes_the_scene_seed() -> None:
    """`reset(options={"scene_seed": N})` loads scene N; another option is refused; a
    `scene_seeds` range bounds the drawn seeds."""
    env = gym.make("mc_gym/Stairs-v0", low_level="statics")
    env.reset(seed=0, options={"scene_seed": 7})
    assert env.unwrapped.scene.seed == 7
    with pytest.raises(TaskConfigError, match="unknown reset options"):
        env.reset(options={"scene": 7})
    ranged = gym.make("mc_gym/Stairs-v0", low_level="statics", scene_seeds=(10, 13))
    drawn = set()
    for seed in range(6):
        ranged.reset(seed=seed)
        drawn.add(ranged.unwrapped.scene.seed)
    assert drawn <= {10, 11, 12}
    with pytest.raises(
        TaskConfigError, match=r"^scene_seeds: must be \(low, high\) with low < high, got \(5, 2\)$"
    ):
        gym.make("mc_gym/Stairs-v0", low_level="statics", scene_seeds=(5, 2))
