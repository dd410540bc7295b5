"""The comparison harness: rows, plans, summary, plots, resume, and its backends."""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest

from mc_gym.agents.comparison import (
    COLUMNS,
    CompareConfig,
    check_ray_address,
    compare,
    read_rows,
    run_instance,
)
from mc_gym.agents.guide import SearchGuide
from mc_gym.exceptions import AgentError
from mc_gym.planning import Plan

MODELS = str(Path(__file__).resolve().parents[1] / "models")
TASK = "mc_gym/Walk-v0"
SEEDS = [4995, 4996]  # seeds of no other test, nor of training or the table
PLANNERS = ["policy", "guided"]


def _same(row: dict) -> tuple:
    """A row without its wall time."""
    return tuple(row[c] for c in COLUMNS if c != "wall_time")


@pytest.fixture(scope="module")
def sweep(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("compare")
    compare([TASK], SEEDS, PLANNERS, out, CompareConfig(MODELS), workers=2)
    return out


def test_the_harness_writes_rows_plans_summary_and_plots(sweep: Path) -> None:
    """2 seeds × 2 planners: four rows with the columns, each success's plan file (a
    Plan that loads, of the row's length and scene seed), the summary's lines for both
    planners, and both plots."""
    rows = read_rows(sweep)
    assert sorted((r["planner"], int(r["seed"])) for r in rows) == sorted(
        (p, s) for p in PLANNERS for s in SEEDS
    )
    assert list(rows[0]) == COLUMNS
    for row in rows:
        assert row["error"] == "", row["error"]
        path = sweep / "plans" / f"{row['planner']}-Walk-v0-{row['seed']}.json"
        assert path.exists() == (row["success"] == "True")
        if path.exists():
            plan = Plan.load(path)
            assert len(plan) == int(row["plan_length"]) and plan.seed == int(row["seed"])
    from mc_gym.agents.comparison_report import write_report

    summary, success, calls = write_report(rows, sweep)
    text = summary.read_text()
    assert "| `mc_gym/Walk-v0` | policy |" in text and "| `mc_gym/Walk-v0` | guided |" in text
    assert success.stat().st_size > 0 and calls.stat().st_size > 0


def test_a_rerun_adds_no_row(sweep: Path) -> None:
    """Every instance has its row: a rerun runs nothing and writes nothing."""
    before = (sweep / "results.csv").read_text()
    ran: list[dict] = []
    compare([TASK], SEEDS, PLANNERS, sweep, CompareConfig(MODELS), 2, progress=ran.append)
    assert ran == [] and (sweep / "results.csv").read_text() == before


def test_ray_gives_the_rows_of_the_processes(sweep: Path, tmp_path: Path) -> None:
    """The same instances as Ray tasks on a local 2-CPU cluster: the same rows, wall
    times aside."""
    ray = pytest.importorskip("ray")
    try:
        compare([TASK], SEEDS, PLANNERS, tmp_path, CompareConfig(MODELS), 2, "auto")
    finally:
        ray.shutdown()
    assert sorted(map(_same, read_rows(tmp_path))) == sorted(map(_same, read_rows(sweep)))


def test_an_instance_that_raises_is_a_row() -> None:
    """A planner that raises (here: no model in the folder) gives a row with its error."""
    row = run_instance("policy", TASK, 1, CompareConfig("/nonexistent"))
    assert row["success"] is False and row["plan"] is None
    assert row["error"].startswith("AgentError: /nonexistent/Walk-v0.zip: no such model")


def test_a_feasibility_model_alone_guides(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """A task with a feasibility model and no policy: ``guided`` is the search in the
    feasibility model's order (the guide built without a policy, its ranking used);
    with neither model, the row names both files."""
    for suffix in (".feasibility.pt", ".feasibility.json"):
        shutil.copy(Path(MODELS) / f"Walk-v0{suffix}", tmp_path)
    guides: list[SearchGuide] = []
    options = SearchGuide.search_options
    monkeypatch.setattr(SearchGuide, "search_options", lambda g: guides.append(g) or options(g))
    row = run_instance("guided", TASK, SEEDS[0], CompareConfig(str(tmp_path)))
    assert row["error"] == "" and row["success"] is True
    (guide,) = guides
    assert guide.policy is None and guide.feasibility is not None
    assert guide.stats["nodes"] > 0
    empty = run_instance("guided", TASK, SEEDS[0], CompareConfig(str(tmp_path / "none")))
    assert "Walk-v0.zip: no such model, nor Walk-v0.feasibility.pt beside it" in empty["error"]


def test_bad_comparison_input_is_named(tmp_path: Path) -> None:
    """An unknown planner; a Ray address where nothing answers, refused within seconds."""
    with pytest.raises(AgentError, match=r"^unknown planners \['astar'\]; the planners are"):
        compare([TASK], SEEDS, ["astar"], tmp_path)
    with pytest.raises(AgentError, match=r"^no Ray cluster answers at 127.0.0.1:9 "):
        compare([TASK], SEEDS, ["policy"], tmp_path, ray_address="127.0.0.1:9")
    with pytest.raises(AgentError, match=r"^a Ray address is host:port"):
        check_ray_address("nowhere")
