"""The mc-gym command line."""

from __future__ import annotations

from pathlib import Path

import pytest

from mc_gym.cli import main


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
