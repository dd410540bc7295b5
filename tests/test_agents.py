"""Agents: demonstrations, behaviour cloning, training runs and evaluation."""

from __future__ import annotations

import csv
import subprocess
import sys
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest

from mc_gym.agents.algorithms import load_agent_config, load_model
from mc_gym.agents.behaviour_cloning import behaviour_cloning, demonstrations_from
from mc_gym.agents.demonstrations import (
    collect,
    load_attempts,
    load_demonstrations,
    make_task,
)
from mc_gym.agents.training import latest_checkpoint, train
from mc_gym.cli import main
from mc_gym.exceptions import AgentError

TASK = "mc_gym/Walk-v0"
SEEDS = [41, 42]  # seeds no other test uses


@pytest.fixture(scope="module")
def collection(tmp_path_factory: pytest.TempPathFactory) -> Path:
    root = tmp_path_factory.mktemp("datasets")
    collect(TASK, SEEDS, root, workers=2, time_limit=60.0)
    return root


def test_collected_demonstrations_replay_to_the_same_observations(collection: Path) -> None:
    """Two collected seeds give a Minari dataset that loads; each episode's actions,
    replayed in the task from the same scene seed, give the stored observations, and
    every action is in the action space and unmasked; the search's IK attempts are
    stored beside, labelled."""
    dataset = load_demonstrations(TASK, collection)
    assert dataset.total_episodes == 2
    env = gym.make(TASK, low_level="statics")
    for episode, seed in zip(dataset.iterate_episodes(), SEEDS, strict=True):
        obs, info = env.reset(seed=seed, options={"scene_seed": seed})
        for t in range(len(episode.rewards)):
            for key, value in obs.items():
                np.testing.assert_array_equal(episode.observations[key][t], value)
            action = {"move": np.int64(episode.actions["move"][t]),
                      "where": episode.actions["where"][t]}  # fmt: skip
            assert env.action_space.contains(action)
            assert info["action_mask"][action["move"]] == 1
            np.testing.assert_array_equal(episode.infos["action_mask"][t], info["action_mask"])
            obs, reward, terminated, _, info = env.step(action)
            assert info["failure"] == "" and reward == pytest.approx(episode.rewards[t])
        assert info["is_success"] and terminated
    attempts = load_attempts(TASK, collection)
    assert attempts["observations"].shape[1] == gym.spaces.flatdim(env.observation_space)
    assert len(attempts["moves"]) == len(attempts["success"]) > 0
    assert set(attempts["seeds"]) == set(SEEDS)


def test_a_collection_resumes(collection: Path) -> None:
    """Collecting again plans no seed already planned (the plan files stay as they were)."""
    plans = sorted((collection / "Walk-v0" / "plans").glob("*.json"))
    stamps = [p.stat().st_mtime_ns for p in plans]
    collect(TASK, SEEDS, collection, workers=1)
    assert [p.stat().st_mtime_ns for p in plans] == stamps


@pytest.mark.parametrize("algo", ["maskable_ppo", "ppo"])
def test_behaviour_cloning_imitates_the_search(collection: Path, tmp_path: Path, algo: str) -> None:
    """Cloning lowers the loss, the cloned policy picks the demonstrated action on most
    training states (far above the chance of ~1/10 allowed moves) and the model file
    opens with its algorithm's `load`."""
    demos = demonstrations_from(load_demonstrations(TASK, collection))
    config = load_agent_config(algo, TASK)
    model, history = behaviour_cloning(demos, config, tmp_path / "bc.zip", epochs=60)
    assert history[-1]["loss"] < 0.5 * history[0]["loss"]
    assert history[-1]["accuracy"] > 0.8
    loaded, card = load_model(tmp_path / "bc.zip", TASK)
    assert card.algo == algo and loaded.observation_space == model.observation_space


def test_training_writes_model_events_and_checkpoints_and_resumes(tmp_path: Path) -> None:
    """A few hundred steps of PPO and MaskablePPO write a model, tensorboard events and
    checkpoints; `resume` goes on from the latest checkpoint."""
    for algo in ("ppo", "maskable_ppo"):
        final = train(algo, TASK, tmp_path, total_steps=256, checkpoint_freq=128,
                      eval_freq=10**9, n_envs=1, progress_bar=False)  # fmt: skip
        run = final.parent
        assert final.exists() and final.with_suffix(".json").exists()
        assert list((run / "tb").rglob("events.out.tfevents.*"))
        checkpoint = latest_checkpoint(run)
        assert checkpoint is not None
        again = train(algo, TASK, tmp_path, total_steps=384, resume=run, checkpoint_freq=128,
                      eval_freq=10**9, n_envs=1, progress_bar=False)  # fmt: skip
        model, _ = load_model(again)
        assert model.num_timesteps >= 384


def test_rsl_rl_training_runs_and_resumes(tmp_path: Path) -> None:
    """rsl_rl's PPO runner trains from the shipped config, checkpoints, and resumes."""
    first = train("rsl_rl_ppo", TASK, tmp_path, total_steps=128, n_envs=2)
    assert first.exists() and list(first.parent.glob("events.out.tfevents.*"))
    second = train("rsl_rl_ppo", TASK, tmp_path, total_steps=256, n_envs=2, resume=first.parent)
    assert second != first
    assert main(["eval", str(second), "--seeds", "43:44", "--csv", str(tmp_path / "e.csv")]) == 0


def test_the_rl_zoo_runs_a_shipped_config(tmp_path: Path) -> None:
    """`python -m rl_zoo3.train` trains PPO from `configs/agents/ppo.yml` as it is."""
    config = Path(__file__).resolve().parents[1] / "configs" / "agents" / "ppo.yml"
    done = subprocess.run(
        [sys.executable, "-m", "rl_zoo3.train", "--algo", "ppo", "--env", TASK,
         "--gym-packages", "mc_gym", "-conf", str(config), "-n", "128", "-f", str(tmp_path),
         "--n-eval-envs", "1", "--eval-freq", "-1", "--hyperparams", "n_envs:1"],
        capture_output=True, text=True, timeout=600,
    )  # fmt: skip
    assert done.returncode == 0, done.stderr[-2000:]
    assert list(tmp_path.rglob("*.zip"))


def test_eval_writes_the_csv(collection: Path, tmp_path: Path) -> None:
    """`mc-gym eval` on a cloned model writes one row per seed with the columns."""
    model = tmp_path / "model.zip"
    demos = demonstrations_from(load_demonstrations(TASK, collection))
    behaviour_cloning(demos, load_agent_config("ppo", TASK), model, epochs=5)
    table = tmp_path / "eval.csv"
    assert main(["eval", str(model), "--seeds", "43:45", "--csv", str(table)]) == 0
    rows = list(csv.DictReader(table.open()))
    assert [int(r["seed"]) for r in rows] == [43, 44]
    for column in ("seed", "success", "moves", "failed_moves", "return", "wall_time"):
        assert column in rows[0]


def test_bad_agent_input_is_named(collection: Path, tmp_path: Path) -> None:
    """An unknown task, algorithm or config key, and a model of another task, are
    refused with their names."""
    with pytest.raises(AgentError, match="unknown task 'mc_gym/Nope-v0'"):
        make_task("mc_gym/Nope-v0")
    with pytest.raises(AgentError, match="unknown algorithm 'a2c'"):
        load_agent_config("a2c", TASK)
    bad = tmp_path / "bad.yml"
    bad.write_text(f"{TASK}:\n  policy: MultiInputPolicy\n  learning_rat: 0.1\n")
    with pytest.raises(AgentError, match=r"unknown keys \['learning_rat'\] for PPO"):
        load_agent_config("ppo", TASK, bad)
    demos = demonstrations_from(load_demonstrations(TASK, collection))
    behaviour_cloning(demos, load_agent_config("ppo", TASK), tmp_path / "m.zip", epochs=1)
    with pytest.raises(AgentError, match="a model of mc_gym/Walk-v0, not of mc_gym/Stairs-v0"):
        load_model(tmp_path / "m.zip", "mc_gym/Stairs-v0")
    with pytest.raises(AgentError, match="no dataset of mc_gym/Stairs-v0"):
        load_demonstrations("mc_gym/Stairs-v0", collection)
    with pytest.raises(
        AgentError, match=r"observation 'contact_slots' has shape \(88,\), the task's \(99,\)"
    ):
        config = load_agent_config("ppo", TASK)
        wider = type(config)(**{**config.__dict__, "env_kwargs": {**config.env_kwargs,
                                                                   "surface_slots": 9}})  # fmt: skip
        behaviour_cloning(demos, wider, tmp_path / "w.zip", epochs=1)
