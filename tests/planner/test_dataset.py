"""The query/plan dataset: size, types, plans, determinism, and a split by phrasing and object."""

import json
from pathlib import Path

from vilabot_warp.planner.dataset_builder import (
    NEEDS,
    QUERY_TYPES,
    TEST_OBJECTS,
    TRAIN_OBJECTS,
    build_split,
    default_dataset_dir,
    write_dataset,
)
from vilabot_warp.planner.plan import DELIVER, RELOCATE, parse_plan, validate_plan
from vilabot_warp.scene.catalog import OBJECT_BY_NAME


def test_size_types_and_variants(train_records, test_records):
    records = train_records + test_records
    assert len(records) >= 800
    for split in (train_records, test_records):
        assert {r["type"] for r in split} == set(QUERY_TYPES)
        for t in QUERY_TYPES:
            assert {r["variant"] for r in split if r["type"] == t} == {RELOCATE, DELIVER}
    assert len({r["id"] for r in records}) == len(records)


def test_every_plan_is_valid_in_its_own_home(train_records, test_records):
    for r in train_records + test_records:
        plan = validate_plan(parse_plan(r["steps"]), r["home"]["objects"], r["home"]["receptacles"])
        assert plan.variant == r["variant"] and plan.receptacle == r["receptacle"]
        assert plan.object in r["objects"]
        if r["type"] != "implicit":
            assert r["objects"] == [r["object"]] and plan.object == r["object"]


def test_implicit_needs_map_to_tagged_objects(train_records):
    sweet = next(n for n in NEEDS if n.name == "hungry_sweet").fitting()
    assert {"cookie", "candy", "chocolate"} <= set(sweet)
    assert all("sweet" in OBJECT_BY_NAME[o].tags for o in sweet)
    assert {"soda_can", "water_bottle", "cup"} <= set(next(n for n in NEEDS if n.name == "thirsty").fitting())
    assert "blanket" in next(n for n in NEEDS if n.name == "cold").fitting()
    for r in train_records:
        if r["type"] == "implicit":
            need = next(n for n in NEEDS if n.name == r["need"])
            assert r["objects"] == list(need.fitting())
            # The home holds some fitting objects and no other fitting ones by chance.
            present = set(r["objects"]) & set(r["home"]["objects"])
            assert present and r["steps"][0] == f"Find {min(present, key=r['objects'].index)}"


def test_split_by_phrasing_and_by_object(train_records, test_records):
    assert not set(TEST_OBJECTS) & set(TRAIN_OBJECTS)
    train_templates = {r["template"] for r in train_records}
    assert not train_templates & {r["template"] for r in test_records}
    train_queries = {r["query"] for r in train_records}
    assert not train_queries & {r["query"] for r in test_records}
    for r in train_records:
        if r["type"] != "implicit":
            assert r["object"] in TRAIN_OBJECTS
    for r in test_records:
        if r["type"] != "implicit":
            assert r["object"] in TEST_OBJECTS
    train_needs = {r["need_phrase"] for r in train_records if r["type"] == "implicit"}
    test_needs = {r["need_phrase"] for r in test_records if r["type"] == "implicit"}
    assert test_needs and not train_needs & test_needs


def test_build_is_deterministic_and_matches_the_committed_files(tmp_path):
    assert build_split("test") == build_split("test")
    write_dataset(tmp_path)
    for name in ("train.jsonl", "test.jsonl", "non_tasks_train.jsonl", "non_tasks_test.jsonl"):
        assert (tmp_path / name).read_bytes() == (default_dataset_dir() / name).read_bytes(), name
    first = json.loads((tmp_path / "test.jsonl").read_text().splitlines()[0])
    assert {"query", "type", "variant", "object", "objects", "receptacle", "steps", "home"} <= set(first)
    assert Path(default_dataset_dir() / "README.md").exists()
