"""The Gymnasium contact tasks: spaces, steps, errors, vector envs and RL libraries."""

from __future__ import annotations

import itertools
import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import mc_gym
from mc_gym.envs import TASK_IDS
from mc_gym.envs.tasks.walk import WalkEnv
from mc_gym.envs.wrappers import DiscreteContactAction, FlatContactAction
from mc_gym.exceptions import InvalidActionError, TaskConfigError
from mc_gym.stance import AddContact

FAILURES = {"infeasible", "masked_move", "controller", "slipped", "bumped", "fell"}


def _statics(task: str = "mc_gym/Walk-v0", **kwargs: object) -> gym.Env:
    return gym.make(task, low_level="statics", **kwargs)


def _random_action(env: gym.Env, info: dict, rng: np.random.Generator) -> dict:
    move = int(rng.choice(np.flatnonzero(info["action_mask"])))
    return {"move": np.int64(move), "where": rng.uniform(-1, 1, 3).astype(np.float32)}


def test_every_scenario_is_registered_on_import() -> None:
    """`import mc_gym` registers one task per scenario."""
    assert mc_gym.envs.TASK_IDS == TASK_IDS
    assert len(TASK_IDS) == 9
    for task in TASK_IDS:
        assert task in gym.registry


@pytest.mark.parametrize("task", TASK_IDS)
def test_check_env_and_random_soak(task: str) -> None:
    """Gymnasium's checker passes; random masked actions never raise, observations stay
    finite and inside the space, every failure is named with a reason, the reward is the
    sum of its terms."""
    env = _statics(task)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        check_env(env.unwrapped, skip_render_check=True)
    rng = np.random.default_rng(0)
    obs, info = env.reset(seed=3)
    for _ in range(20):
        assert info["action_mask"].dtype == np.int8 and info["action_mask"].any()
        obs, reward, terminated, truncated, info = env.step(_random_action(env, info, rng))
        assert env.observation_space.contains(obs)
        assert all(np.all(np.isfinite(v)) for v in obs.values())
        assert info["failure"] == "" or info["failure"] in FAILURES
        assert bool(info["failure"]) == bool(info["reason"])
        assert reward == pytest.approx(sum(info["reward_terms"].values()))
        if terminated or truncated:
            obs, info = env.reset()


def test_sb3_check_env_through_the_wrappers() -> None:
    """SB3's checker accepts the flat and the discrete action wrappers."""
    from stable_baselines3.common.env_checker import check_env as sb3_check_env

    with warnings.catch_warnings():
        warnings.simplefilter("error")
        sb3_check_env(FlatContactAction(_statics()))
        sb3_check_env(DiscreteContactAction(_statics()))


def test_seeded_episodes_reproduce() -> None:
    """The same seed and actions give the same observations, rewards and scenes (the
    scene's seed is drawn from the env's generator)."""

    def episode(seed: int) -> tuple[list, int | None]:
        env = _statics("mc_gym/Stairs-v0")
        obs, info = env.reset(seed=seed)
        rng = np.random.default_rng(1)
        out = [obs]
        for _ in range(4):
            obs, reward, *_, info = env.step(_random_action(env, info, rng))
            out += [obs, reward]
        return out, env.unwrapped.scene.seed

    first, seed_a = episode(5)
    second, seed_b = episode(5)
    other, seed_c = episode(6)
    assert seed_a == seed_b != seed_c
    assert not np.array_equal(first[0]["surfaces"], other[0]["surfaces"])
    for a, b in zip(first, second, strict=True):
        if isinstance(a, dict):
            for key in a:
                np.testing.assert_array_equal(a[key], b[key])
        else:
            assert a == b


def test_invalid_actions_raise_naming_the_field() -> None:
    """Actions outside the space raise InvalidActionError; a masked move is a failed step."""
    env = _statics()
    env.reset(seed=0)
    where = np.zeros(3, np.float32)
    size = env.action_space["move"].n
    cases = [
        ({"move": 0}, "an action is a dict with keys move and where, got ['move']"),
        ({"move": 1.5, "where": where}, "action move must be an integer scalar, got 1.5"),
        ({"move": size, "where": where}, f"action move must be in [0, {size}), got {size}"),
        ({"move": 0, "where": np.zeros(2)}, "action where must be 3 floats, got shape (2,)"),
        ({"move": 0, "where": np.array([0, 0, 0])}, "action where must be 3 floats"),
        ({"move": 0, "where": np.array([np.nan, 0, 0])}, "action where must be finite"),
        ({"move": 0, "where": np.array([2.0, 0, 0])}, "action where must lie in [-1, 1]"),
    ]
    for action, message in cases:
        with pytest.raises(InvalidActionError) as error:
            env.step(action)
        assert str(error.value).startswith(message)
    masked = int(np.flatnonzero(env.unwrapped.action_masks() == 0)[0])
    _, reward, terminated, _, info = env.step({"move": masked, "where": where})
    assert info["failure"] == "masked_move" and not terminated
    assert info["reward_terms"]["failed_move"] == -0.1 and reward < 0


def test_bad_settings_raise() -> None:
    """Malformed task settings raise TaskConfigError with the field and value."""
    with pytest.raises(TaskConfigError, match=r"^low_level: must be one of wbc, statics, got 'x'$"):
        gym.make("mc_gym/Walk-v0", low_level="x")
    with pytest.raises(TaskConfigError, match=r"^surface_slots: must be > 0, got 0$"):
        gym.make("mc_gym/Walk-v0", surface_slots=0)
    with pytest.raises(TaskConfigError, match="render_mode must be one of rgb_array, human"):
        WalkEnv(render_mode="video")


def test_a_successful_move_changes_the_stance_as_planned() -> None:
    """Removing a foot then adding it back on the floor, ahead: the stance and the robot
    follow (the contact lands on the floor near the aimed point), the progress term
    rewards the potential's decrease."""
    env = _statics()
    table = env.unwrapped.moves
    env.reset(seed=0)
    obs, _, _, _, info = env.step(
        {"move": table.remove_index("right_foot"), "where": np.zeros(3, np.float32)}
    )
    assert info["failure"] == "" and info["stance"] == ["left_foot@floor"]
    slot = info["surfaces"].index("floor")
    before = float(obs["goal"][3])
    floor = env.unwrapped.scene.surfaces["floor"]
    start = floor.to_world(env.unwrapped.scene.start.contact("right_foot").pose)[0]
    obs, _, _, _, info = env.step(
        {"move": table.add_index("right_foot", slot), "where": np.array([0.3, 0, 0], np.float32)}
    )
    assert info["failure"] == "", info["reason"]
    assert sorted(info["stance"]) == ["left_foot@floor", "right_foot@floor"]
    landed = floor.to_world(env.unwrapped.stance.contact("right_foot").pose)[0]
    assert landed[0] > start[0] + 0.05  # the foot went ahead
    assert info["reward_terms"]["progress"] == pytest.approx(before - obs["goal"][3], abs=1e-5)


@pytest.mark.parametrize("task", ["mc_gym/Stairs-v0", "mc_gym/TiltedSpiral-v0"])
def test_action_for_inverts_decode_action(task: str) -> None:
    """`ContactEnv.action_for` gives back an action that makes the same move as the one
    `decode_action` read: removals, and adds anywhere in the reach window, its corners
    included (where the target is clamped onto the surface's margin, out of the
    window's box on a narrow step), with a foot lifted."""
    env = _statics(task)
    _, info = env.reset(seed=0)
    base = env.unwrapped
    lift = base.moves.remove_index("right_foot")
    _, _, _, _, info = env.step({"move": np.int64(lift), "where": np.zeros(3, np.float32)})
    assert not info["failure"], info["reason"]
    rng = np.random.default_rng(2)
    corners = [np.array(c, np.float32) for c in itertools.product((-1.0, 1.0), repeat=3)]
    adds = 0
    for move in np.flatnonzero(info["action_mask"]):
        for where in [*corners, *rng.uniform(-1, 1, (3, 3)).astype(np.float32)]:
            decoded = base.decode_action({"move": np.int64(move), "where": where})
            again = base.decode_action(base.action_for(decoded))
            assert type(again) is type(decoded) and again.robot_surface == decoded.robot_surface
            if isinstance(decoded, AddContact):
                adds += 1
                assert again.env_surface == decoded.env_surface
                np.testing.assert_allclose(again.target, decoded.target, atol=1e-5)  # type: ignore[arg-type]
                far = AddContact(decoded.robot_surface, decoded.env_surface, (5.0, 5.0, 0.0))
                with pytest.raises(InvalidActionError, match=r"^cannot aim .* beyond the reach"):
                    base.action_for(far)
    assert adds > 0


def test_vector_envs() -> None:
    """The tasks run in Gymnasium's sync and async vector envs and SB3's SubprocVecEnv."""
    from stable_baselines3.common.vec_env import SubprocVecEnv

    for vector in (gym.vector.SyncVectorEnv, gym.vector.AsyncVectorEnv):
        envs = vector([_statics for _ in range(2)])
        obs, _ = envs.reset(seed=0)
        assert obs["com"].shape == (2, 3)
        obs, reward, *_ = envs.step(envs.action_space.sample())
        assert reward.shape == (2,)
        envs.close()
    sb3 = SubprocVecEnv([lambda: FlatContactAction(_statics()) for _ in range(2)])
    sb3.reset()
    _, reward, _, infos = sb3.step(np.stack([sb3.action_space.sample() for _ in range(2)]))
    assert reward.shape == (2,) and "failure" in infos[0]
    sb3.close()


def test_rgb_array_rendering() -> None:
    """`render_mode="rgb_array"` gives a picture of the robot in its scene."""
    env = _statics(render_mode="rgb_array")
    env.reset(seed=0)
    picture = env.render()
    assert picture.shape == (480, 640, 3) and picture.dtype == np.uint8
    assert picture.std() > 10  # not a blank frame
    env.close()


def test_a_short_wbc_episode() -> None:
    """With the whole-body controller, a foot lifts and lands in MuJoCo; the stance is
    read from the simulator and the robot stands at rest."""
    env = gym.make("mc_gym/Walk-v0")
    table = env.unwrapped.moves
    obs, info = env.reset(seed=0)
    obs, _, terminated, _, info = env.step(
        {"move": table.remove_index("right_foot"), "where": np.zeros(3, np.float32)}
    )
    assert info["failure"] == "", info["reason"]
    slot = info["surfaces"].index("floor")
    obs, _, terminated, _, info = env.step(
        {"move": table.add_index("right_foot", slot), "where": np.array([0.2, 0, 0], np.float32)}
    )
    assert info["failure"] == "", info["reason"]
    assert sorted(info["stance"]) == ["left_foot@floor", "right_foot@floor"]
    assert not terminated and env.observation_space.contains(obs)
    assert np.abs(obs["velocity"]).max() < 0.5
    assert env.unwrapped.timing["physics"] > 0 and env.unwrapped.timing["controller"] > 0


def test_sb3_ppo_and_maskable_ppo_train(monkeypatch: pytest.MonkeyPatch, tmp_path) -> None:
    """PPO (flat action) and MaskablePPO (discrete action, masks) train a few thousand
    steps on the statics task without error."""
    from sb3_contrib import MaskablePPO
    from stable_baselines3 import PPO

    monkeypatch.setenv("SB3_LOGDIR", str(tmp_path))  # SB3's logger makes a folder per run

    ppo = PPO("MultiInputPolicy", FlatContactAction(_statics()), n_steps=512, batch_size=128,
              n_epochs=2, seed=0)  # fmt: skip
    ppo.learn(2048)
    assert ppo.num_timesteps >= 2048
    maskable = MaskablePPO("MultiInputPolicy", DiscreteContactAction(_statics()), n_steps=512,
                           batch_size=128, n_epochs=2, seed=0)  # fmt: skip
    maskable.learn(2048)
    assert maskable.num_timesteps >= 2048


def test_rsl_rl_adapter_runs_one_ppo_iteration() -> None:
    """rsl_rl's OnPolicyRunner runs a PPO iteration on the adapter; time-outs are flagged."""
    from rsl_rl.runners import OnPolicyRunner

    from mc_gym.envs.wrappers import RslRlVecEnv

    env = RslRlVecEnv("mc_gym/Walk-v0", num_envs=2, low_level="statics", max_episode_steps=3)
    config = _rsl_rl_config()
    runner = OnPolicyRunner(env, config, log_dir=None, device="cpu")
    runner.learn(num_learning_iterations=1)
    assert env.episode_length_buf.shape == (2,)
    import torch

    _, _, dones, extras = env.step(torch.zeros((2, env.num_actions)))
    assert dones.shape == (2,) and extras["time_outs"].dtype == torch.bool
    env.close()


def _rsl_rl_config() -> dict:
    return {
        "num_steps_per_env": 8,
        "save_interval": 100,
        "obs_groups": {"actor": ["policy"], "critic": ["critic"]},
        "algorithm": {"class_name": "PPO"},
        "actor": {
            "class_name": "MLPModel",
            "hidden_dims": [32, 32],
            "distribution_cfg": {"class_name": "GaussianDistribution"},
        },
        "critic": {"class_name": "MLPModel", "hidden_dims": [32, 32]},
        "multi_gpu": None,
    }


def test_a_failed_wbc_step_puts_the_simulation_back() -> None:
    """With constraints that cannot hold (every contact pushing 10⁴ N) the controller
    relaxes them and the feet lose their hold: the wbc step fails with the execution's
    reason, the episode goes on, and MuJoCo's state is the one before the step."""
    from mc_gym.controllers import ControllerConfig

    env = gym.make("mc_gym/Walk-v0", controller=ControllerConfig(min_normal_force=1e4))
    table = env.unwrapped.moves
    env.reset(seed=0)
    sim = env.unwrapped.low_level.sim
    before = sim.data.qpos.copy()
    _, reward, terminated, _, info = env.step(
        {"move": table.remove_index("right_foot"), "where": np.zeros(3, np.float32)}
    )
    assert info["failure"] in ("controller", "slipped", "bumped"), info["reason"]
    assert info["reason"].startswith(("step 1 (remove right_foot)", "controller")), info["reason"]
    assert not terminated and reward < 0
    np.testing.assert_array_equal(sim.data.qpos, before)
    assert sorted(info["stance"]) == ["left_foot@floor", "right_foot@floor"]
