"""Held-out validation from the train split: it reads train only, and holding a wording out is the
same as planning without those examples."""

import pytest

from vilabot_warp.planner.offline import OfflinePlanner
from vilabot_warp.planner.plan import PlanRefusal
from vilabot_warp.planner.validation import ValidationItem, validate, validation_records


@pytest.fixture(scope="module")
def non_tasks_train():
    from vilabot_warp.planner.dataset_builder import load_non_tasks

    return load_non_tasks("train")


def test_validation_items_come_from_train_only(train_records, test_records, non_tasks_train):
    from vilabot_warp.planner.dataset_builder import load_non_tasks

    items = validation_records(train_records, non_tasks_train)
    test_queries = {r["query"] for r in test_records} | {n["query"] for n in load_non_tasks("test")}
    assert items and all(i.record["id"].startswith("train") for i in items)
    assert not {i.record["query"] for i in items} & test_queries
    # Every implicit train record is held out by its need wording and template, explicit ones by
    # template.
    implicit = [i for i in items if i.record["type"] == "implicit"]
    assert len(implicit) == sum(r["type"] == "implicit" for r in train_records)
    assert all(i.hidden == {i.record["need_phrase"], i.record["template"]} for i in implicit)
    assert all(i.hidden == {i.record["template"]} for i in items if i.record["type"] not in ("implicit", "non_task"))


def test_holding_a_wording_out_equals_planning_without_its_examples(train_records):
    # A small E keeps the two planners cheap to embed.
    small = train_records[::5]
    wording = next(r["need_phrase"] for r in small if r["type"] == "implicit")
    without = [r for r in small if r.get("need_phrase") != wording]
    full, reduced = OfflinePlanner(small, non_tasks=()), OfflinePlanner(without, non_tasks=())
    queries = [r for r in train_records if r.get("need_phrase") == wording][:4]
    assert queries
    for r in queries:
        home = r["home"]["objects"], r["home"]["receptacles"]
        # The lambdas run at once; the defaults bind this iteration's record explicitly.
        assert _outcome(lambda r=r, home=home: full.plan_held_out(r["query"], *home, {wording})) == \
            _outcome(lambda r=r, home=home: reduced.plan(r["query"], *home))
    # Hiding nothing is plain planning.
    r = queries[0]
    assert _outcome(lambda: full.plan_held_out(r["query"], r["home"]["objects"], r["home"]["receptacles"], ())) == \
        _outcome(lambda: full.plan(r["query"], r["home"]["objects"], r["home"]["receptacles"]))


def test_validation_reaches_the_planner_targets_on_held_out_train(planner, train_records, non_tasks_train):
    # A slice keeps the test fast; `python -m vilabot_warp.planner.validation` runs all of it.
    items = [i for i in validation_records(train_records, non_tasks_train)][::3]
    summary = validate(planner, items)
    assert summary["exact_plan"]["structured"] >= 0.95
    assert summary["exact_plan"]["implicit"] >= 0.8
    assert summary["non_task_refused"] >= 0.8


def test_a_held_out_non_task_is_still_refused(planner, non_tasks_train):
    from vilabot_warp.scene.catalog import OBJECTS, RECEPTACLES

    greeting = next(n for n in non_tasks_train if n["query"] == "Goodbye.")
    item = ValidationItem(greeting, frozenset({greeting["query"]}), non_task=True)
    with pytest.raises(PlanRefusal) as refused:
        planner.plan_held_out(item.record["query"], [o.name for o in OBJECTS], [r.name for r in RECEPTACLES],
                              item.hidden)
    assert refused.value.reason == "not_a_task"


def _outcome(fn):
    try:
        return fn()
    except PlanRefusal as refusal:
        return refusal.reason
