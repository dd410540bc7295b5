"""The feasibility model and the learned guide of the stance search."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from mc_gym.agents.demonstrations import make_task
from mc_gym.agents.feasibility import FeasibilityModel, roc_auc, train_feasibility
from mc_gym.agents.guide import SearchGuide, guided_task
from mc_gym.envs.task_search import action_index, task_search
from mc_gym.exceptions import AgentError, InvalidActionError
from mc_gym.planning import StanceSearch
from mc_gym.planning.stance_search import RankedMoves
from mc_gym.stance import AddContact
from tests.test_stance_search import verify_plan

MODELS = Path(__file__).resolve().parents[1] / "models"
WALK = "mc_gym/Walk-v0"


def test_roc_auc_counts_ordered_pairs() -> None:
    """The AUC is the share of (success, failure) pairs ranked right, ties half: with
    scores 0.9, 0.4 for successes and 0.4, 0.1 for failures, 3.5 of 4 pairs."""
    labels = np.array([True, True, False, False])
    assert roc_auc(labels, np.array([0.9, 0.4, 0.4, 0.1])) == pytest.approx(3.5 / 4)
    assert roc_auc(labels, np.array([0.1, 0.2, 0.3, 0.4])) == 0.0


def test_the_feasibility_model_learns_a_rule_on_unseen_seeds(tmp_path: Path) -> None:
    """Attempts that succeed when feature 0 plus where's first axis is positive: the
    model, trained on seeds 0-7, ranks seeds 8-9's attempts almost perfectly, and its
    file reloads to the same predictions; a model of another task is refused."""
    rng = np.random.default_rng(0)
    n = 2000
    attempts = {
        "observations": rng.normal(size=(n, 5)).astype(np.float32),
        "moves": rng.integers(0, 4, n),
        "where": rng.uniform(-1, 1, (n, 3)).astype(np.float32),
        "seeds": np.repeat(np.arange(10), n // 10),
    }
    attempts["success"] = attempts["observations"][:, 0] + attempts["where"][:, 0] > 0
    model = train_feasibility(attempts, WALK, "g1", 4, [8, 9], hidden=(32,), epochs=30)
    assert model.metrics["roc_auc"] > 0.97
    assert model.metrics["precision"] > 0.9 and model.metrics["recall"] > 0.9
    assert model.metrics["heldout_seeds"] == [8, 9]
    path = model.save(tmp_path / "Walk-v0.feasibility.pt")
    again = FeasibilityModel.load(path, WALK)
    x = attempts["observations"][:5], attempts["moves"][:5], attempts["where"][:5]
    np.testing.assert_allclose(again.predict(*x), model.predict(*x), atol=1e-6)
    with pytest.raises(
        AgentError, match=r"a feasibility model of mc_gym/Walk-v0, not of mc_gym/Stairs-v0$"
    ):
        FeasibilityModel.load(path, "mc_gym/Stairs-v0")


@pytest.fixture(scope="module")
def short_walk_task():
    env = make_task(WALK, distance=1.0)
    env.reset(seed=7, options={"scene_seed": 7})
    return env


def test_the_guide_ranks_by_the_policy_and_proposes_its_where(short_walk_task) -> None:
    """At the start, the guide's first move is the policy's best allowed move; after a
    foot is lifted, the add comes aimed at the policy's ``where`` before the moves
    without a target (the search's targets follow); top_k = 1 keeps one move."""
    guide = SearchGuide.load(short_walk_task, MODELS / "Walk-v0.zip", top_k=None)
    base = short_walk_task.unwrapped
    search = task_search(base)
    stance, q = base.scene.start, base.scene.q_start
    view = base.observe(stance, q)
    candidates = list(search.move_prior(stance, q, [*_moves(base, stance)]))
    scores = guide.policy.scores(view.observation)
    best = max(candidates, key=lambda m: scores[action_index(base, m, view.surfaces)])
    assert guide.move_prior(stance, q, candidates)[0] == best
    removed = base.scene.start.removed("left_foot")
    lifted = search.move_prior(removed, q, [*_moves(base, removed)])
    ranked = guide.move_prior(removed, q, list(lifted))
    add = next(m for m in lifted if isinstance(m, AddContact))
    index = action_index(base, add, base.observe(removed, q).surfaces)
    guide.policy.scores(base.observe(removed, q).observation)
    aimed = base.decode_action({"move": np.int64(index), "where": guide.policy.where}, removed, q)
    assert aimed.target is not None and ranked.index(aimed) < ranked.index(add)
    with pytest.raises(InvalidActionError, match=r"^give both the stance and q of the node"):
        base.decode_action({"move": np.int64(index), "where": guide.policy.where}, removed)
    top = SearchGuide.load(short_walk_task, MODELS / "Walk-v0.zip", top_k=1, defer=False)
    assert len(top.move_prior(stance, q, candidates)) == 1


def _moves(base, stance):
    from mc_gym.planning import moves

    return moves(stance, base.scene)


def test_a_guided_plan_passes_the_independent_checks(short_walk_task) -> None:
    """The search guided by the Walk policy and its feasibility model plans the 1 m
    walk; the plan passes the verifier of unguided plans (one contact change per step,
    both stances made by each transition configuration, balance on the shared
    contacts, start and goal), with fewer IK calls than the unguided search."""
    base = short_walk_task.unwrapped
    guide = SearchGuide.load(
        short_walk_task, MODELS / "Walk-v0.zip", MODELS / "Walk-v0.feasibility.pt"
    )
    search = task_search(base, **guide.search_options())
    plan = search.plan(time_limit=120.0)
    assert plan is not None, search.stats
    verify_plan(base.robot, base.scene, plan)
    unguided = task_search(base)
    assert unguided.plan(time_limit=120.0) is not None
    assert search.stats["ik_calls"] < unguided.stats["ik_calls"]


def test_a_prior_that_prunes_everything_gives_no_plan_and_stats(short_walk_task) -> None:
    """A move prior that keeps no move: no plan, no IK call, one stance expanded."""
    base = short_walk_task.unwrapped
    search = StanceSearch(base.robot, base.scene, move_prior=lambda stance, q, moves: [])
    assert search.plan(time_limit=10.0) is None
    assert search.stats["ik_calls"] == 0 and search.stats["expanded"] == 1


def test_moves_deferred_as_a_last_resort_are_still_tried(short_walk_task) -> None:
    """A prior that ranks every move as a last resort: nothing is tried until the
    queue runs dry, then everything is, so the search still plans the 1 m walk (the
    verifier's checks pass); the guide with ``defer`` hands its moves beyond ``top_k``
    over as that last resort, in its order, instead of pruning them."""
    base = short_walk_task.unwrapped
    search = StanceSearch(
        base.robot, base.scene, move_prior=lambda stance, q, moves: RankedMoves([], list(moves))
    )
    plan = search.plan(time_limit=120.0)
    assert plan is not None, search.stats
    verify_plan(base.robot, base.scene, plan)
    stance, q = base.scene.start, base.scene.q_start
    candidates = list(task_search(base).move_prior(stance, q, [*_moves(base, stance)]))
    ranked = SearchGuide.load(short_walk_task, MODELS / "Walk-v0.zip", top_k=None).move_prior(
        stance, q, candidates
    )
    deferred = SearchGuide.load(short_walk_task, MODELS / "Walk-v0.zip", top_k=1)
    split = deferred.move_prior(stance, q, candidates)
    assert isinstance(split, RankedMoves)
    assert split.first == list(ranked)[:1] and split.last_resort == list(ranked)[1:]
    assert deferred.stats["deferred"] == len(candidates) - 1


def test_an_aimed_target_no_action_reproduces_is_tried_as_decoded(
    short_walk_task, monkeypatch: pytest.MonkeyPatch
) -> None:
    """The guide writes an aimed add's target as the task's action of it decodes; where
    the task has no such action (``action_for`` refuses: a stone narrower than its
    margins), the add is tried as decoded from the policy's ``where``, not an error."""
    guide = SearchGuide.load(short_walk_task, MODELS / "Walk-v0.zip", top_k=None)
    base = short_walk_task.unwrapped
    removed, q = base.scene.start.removed("left_foot"), base.scene.q_start
    lifted = list(task_search(base).move_prior(removed, q, [*_moves(base, removed)]))
    written = list(guide.move_prior(removed, q, lifted))

    def refuse(*args: object, **kwargs: object) -> None:
        raise InvalidActionError("no action makes this target")

    monkeypatch.setattr(base, "action_for", refuse)
    decoded = list(guide.move_prior(removed, q, lifted))
    assert len(decoded) == len(written)
    aimed = [m for m in decoded if isinstance(m, AddContact) and m.target is not None]
    assert aimed
    for got, want in zip(decoded, written, strict=True):
        assert type(got) is type(want) and got.robot_surface == want.robot_surface
        if isinstance(got, AddContact) and got.target is not None:
            np.testing.assert_allclose(got.target, want.target, atol=1e-5)  # type: ignore[union-attr, arg-type]


def test_models_of_another_task_or_robot_are_refused(short_walk_task) -> None:
    """A policy or a feasibility model of another task, another robot, or another scene
    for mc-gym plan: refused, the mismatch named."""
    stairs = make_task("mc_gym/Stairs-v0")
    with pytest.raises(AgentError, match=r"a model of mc_gym/Walk-v0, not of mc_gym/Stairs-v0$"):
        SearchGuide.load(stairs, MODELS / "Walk-v0.zip")
    with pytest.raises(
        AgentError, match=r"a feasibility model of mc_gym/Walk-v0, not of mc_gym/Stairs-v0$"
    ):
        SearchGuide.load(stairs, None, MODELS / "Walk-v0.feasibility.pt")
    stairs.close()
    learned = FeasibilityModel.load(MODELS / "Walk-v0.feasibility.pt")
    learned.robot = "talos"
    with pytest.raises(
        AgentError, match=r"^a feasibility model of robot 'talos', the task has 'g1'$"
    ):
        SearchGuide(short_walk_task.unwrapped, feasibility=learned)
    with pytest.raises(AgentError, match=r"whose scene is walk, not stairs$"):
        guided_task(MODELS / "Walk-v0.zip", 3, scene="stairs")
    with pytest.raises(AgentError, match=r"^a guide needs a policy, a feasibility model or both$"):
        SearchGuide(short_walk_task.unwrapped)


def test_mc_gym_plan_with_a_guide_model(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    """``mc-gym plan walk --guide-model`` plans the task's walk, guided, into a plan file
    of the task's scene; a model of another scene is refused with the mismatch."""
    from mc_gym.cli import main
    from mc_gym.planning import Plan

    output = tmp_path / "plan.json"
    model = str(MODELS / "Walk-v0.zip")
    assert main(["plan", "walk", "--seed", "3", "--guide-model", model, "-o", str(output)]) == 0
    plan = Plan.load(output)
    assert plan.scene == "walk" and plan.seed == 3 and len(plan) > 0
    assert main(["plan", "stairs", "--seed", "3", "--guide-model", model]) == 1
    assert "whose scene is walk, not stairs" in capsys.readouterr().err
