"""The mc-gym command line."""

from __future__ import annotations

from pathlib import Path

import pytest

from mc_gym.cli import main
from mc_gym.planning import Plan
from mc_gym.sim.execution_recording import ExecutionRecording
from tests.test_scenes import SCENES


def test_demo_plans_executes_and_records(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    """`mc-gym demo` (here on a 0.5 m walk) plans, executes in MuJoCo and writes the
    plan, its picture, a video, the recording, the execution plot and the contact
    regions; `mc-gym execute` writes beside the plan, nothing in the working folder."""
    workdir = tmp_path / "workdir"
    workdir.mkdir()
    monkeypatch.chdir(workdir)
    scene_file = tmp_path / "short_walk.yaml"
    scene_file.write_text(
        "name: short_walk\ndescription: a short walk\nrobot: g1\ngenerator: walk\n"
        "parameters: {distance: 0.5}\n"
    )
    out = tmp_path / "out"
    assert main(["demo", "--scene", str(scene_file), "--out", str(out)]) == 0
    for name in ("plan.png", "execution.png", "contact_regions.png"):
        assert (out / name).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert (out / "demo.mp4").stat().st_size > 10_000
    recording = ExecutionRecording.load(out / "execution.npz")
    assert len(recording.t) > 10 and recording.q.shape[1] == 36
    captured = capsys.readouterr()
    assert "executed (" in captured.out and "real-time factor" in captured.out
    assert "plan short_walk" in captured.err and "IK calls" in captured.err  # the bars
    # The plan names its scene file: `mc-gym execute` runs it again from the file alone.
    assert main(["execute", str(out / "plan.json")]) == 0
    assert "executed (" in capsys.readouterr().out
    assert (out / "plan_execution.png").is_file() and (out / "plan_execution.npz").is_file()
    assert list(workdir.iterdir()) == []


def test_unknown_command_exits_with_usage(capsys: pytest.CaptureFixture[str]) -> None:
    """An unknown sub-command is an argparse error (exit status 2)."""
    with pytest.raises(SystemExit) as exit_info:
        main(["fly"])
    assert exit_info.value.code == 2
    assert "invalid choice" in capsys.readouterr().err


def test_scenes_lists_nine_lines(capsys: pytest.CaptureFixture[str]) -> None:
    """`mc-gym scenes` prints one line per scenario, name first."""
    assert main(["scenes"]) == 0
    lines = capsys.readouterr().out.strip().splitlines()
    assert [line.split()[0] for line in lines] == SCENES


def test_show_renders_a_scene(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """`mc-gym show stairs --seed 2 -o file.png` writes the picture of the start."""
    output = tmp_path / "stairs.png"
    assert (
        main(
            [
                "show",
                "stairs",
                "--seed",
                "2",
                "-o",
                str(output),
                "--width",
                "160",
                "--height",
                "120",
            ]
        )
        == 0
    )
    assert output.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert "stairs (seed 2, g1)" in capsys.readouterr().out


def test_show_reports_bad_input_without_a_traceback(capsys: pytest.CaptureFixture[str]) -> None:
    """An unknown scene is a one-line error and exit status 1."""
    assert main(["show", "moon"]) == 1
    assert capsys.readouterr().err.startswith("mc-gym show: unknown scene 'moon'")


def test_plan_writes_a_plan_and_its_picture(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """`mc-gym plan walk -o plan.json` plans on an RRT guide (walk gives no milestones),
    saves the JSON and a PNG beside it."""
    from mc_gym.planning import Plan

    output = tmp_path / "plan.json"
    assert main(["plan", "walk", "--time-limit", "60", "-o", str(output)]) == 0
    plan = Plan.load(output)
    assert plan.scene == "walk" and len(plan) >= 2
    assert output.with_suffix(".png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    out = capsys.readouterr().out
    assert "milestones (RRT)" in out and "IK calls" in out


def test_tasks_lists_every_task_with_its_spaces(capsys: pytest.CaptureFixture[str]) -> None:
    """`mc-gym tasks` prints one line per registered task, with its action space."""
    from mc_gym.envs import TASK_IDS

    assert main(["tasks"]) == 0
    lines = capsys.readouterr().out.strip().splitlines()
    assert [line.split()[0] for line in lines] == list(TASK_IDS)
    assert all("Discrete(99)" in line for line in lines)


def test_rollout_prints_each_move_and_writes_a_video(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """`mc-gym rollout --policy search` replays the search's plan move by move on the
    statics task until the goal (the 3 m walk), and records a video; a random policy runs
    its steps and reports each outcome; the episode's stances are a plan file."""
    video, episode = tmp_path / "walk.mp4", tmp_path / "episode.json"
    task = ["mc_gym/Walk-v0", "--seed", "1"]
    command = ["rollout", *task, "--policy", "search", "--video", str(video)]
    assert main([*command, "--plan-out", str(episode)]) in (0, 1)
    output = capsys.readouterr().out
    assert output.startswith("search: a plan of")
    assert "  1 remove" in output and "success after" in output
    assert video.stat().st_size > 5_000
    plan = Plan.load(episode)
    assert len(plan) == int(output.split("success after ")[1].split()[0])  # transitions: all ok
    assert plan.robot == "g1" and plan.scene == "walk"
    assert main(["rollout", *task, "--steps", "3"]) == 1
    lines = capsys.readouterr().out.strip().splitlines()
    assert len(lines) == 4 and lines[-1].startswith("no success after 3 steps")
