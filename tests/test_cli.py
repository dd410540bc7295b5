"""The mc-gym command line."""

from __future__ import annotations

from pathlib import Path

import pytest

from mc_gym.cli import main
from tests.test_scenes import SCENES


def test_demo_writes_its_figure(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """`mc-gym demo` computes the demo stance's regions and writes a PNG figure."""
    assert main(["demo", "--out", str(tmp_path)]) == 0
    figure = tmp_path / "contact_regions.png"
    assert figure.stat().st_size > 10_000
    assert figure.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    output = capsys.readouterr().out
    assert "static-equilibrium polygon" in output
    assert "ZMP support area of the whole stance: unbounded" in output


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
