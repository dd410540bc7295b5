"""Progress bars of the long jobs, as a log reads them (stderr not a terminal)."""

from __future__ import annotations

import pytest

from mc_gym.agents import progress
from mc_gym.job_progress import ExecutionProgress, SearchProgress


@pytest.fixture
def every_update(monkeypatch: pytest.MonkeyPatch) -> None:
    """Bars print at every update instead of every 5 s."""
    monkeypatch.setattr(progress, "LOG_INTERVAL", 0.0)


def test_search_bar_prints_lines_with_the_search_figures(
    every_update: None, capsys: pytest.CaptureFixture[str]
) -> None:
    """Outside a terminal the search's bar is whole lines (no carriage returns) with the
    budget used, expanded stances, IK calls and best distance."""
    bar = SearchProgress(60.0, "plan walk")
    for second in (1.0, 2.0):
        bar({"time": second, "expanded": 3 * second, "ik_calls": 10 * second, "best_distance": 0.5})
    bar.close()
    err = capsys.readouterr().err
    assert "\r" not in err
    lines = err.strip().splitlines()
    assert "plan walk: 2/60 s of the budget" in lines[-1]
    assert "expanded 6, IK calls 20, best distance 0.50 m" in lines[-1]


def test_execution_bar_counts_steps_and_shows_the_move(
    every_update: None, capsys: pytest.CaptureFixture[str]
) -> None:
    """The execution's bar counts the steps done, names the current step's move and the
    simulated time (updated every 50 ticks)."""
    bar = ExecutionProgress(4)
    bar.on_step(1, "step 1 (remove left_foot)")
    bar.on_step(2, "step 2 (add left_foot on floor)")
    for tick in range(1, 51):
        bar(None, tick * 0.002)
    last = capsys.readouterr().err.strip().splitlines()[-1]
    assert "1/4" in last and "step 2 (add left_foot on floor), 0.1 s simulated" in last
    assert "real-time factor" in last
    bar.on_step(6, "step 6")  # the machine's step after the last one: the bar stays full
    bar.close()
    assert "4/4" in capsys.readouterr().err.strip().splitlines()[-1]


def test_training_bar_counts_decisions_with_the_episodes_return(
    every_update: None, capsys: pytest.CaptureFixture[str]
) -> None:
    """SB3 training with :class:`TrainingProgress` (PPO, 128 decisions of CartPole) ends
    with a full bar of decisions and the recent episodes' mean return and length."""
    import gymnasium as gym
    from stable_baselines3 import PPO

    from mc_gym.agents.training_progress import TrainingProgress

    model = PPO("MlpPolicy", gym.make("CartPole-v1"), n_steps=64, batch_size=64, seed=0)
    model.learn(128, callback=TrainingProgress(128, "train ppo CartPole"))
    lines = capsys.readouterr().err.strip().splitlines()
    assert "\r" not in "".join(lines)
    assert "train ppo CartPole: 100%" in lines[-1] and "128/128" in lines[-1]
    assert "decisions an episode (last" in lines[-1]
