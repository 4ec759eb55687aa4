"""Builds the query/plan dataset (the paper's second contribution) into ``data/queries/``.

    python -m vilabot_warp.planner.dataset_builder --out data/queries

Every record is a request a person may make, its query type (structured, abstract_noun,
unstructured, implicit: the paper's Fig. 2a), the task variant (relocate to a receptacle or
deliver to the person), the goal object (for an implicit need, the set of catalogue objects
that fit it), the target receptacle, the plan, and the home it is asked in (objects O and
receptacles R present: the goal, a receptacle it may stand on, and seeded distractors, some
sharing a tag with the goal so grounding is tested).

The split is by phrasing and by object: every template and every implicit-need wording belongs
to one split only, and the objects named in test queries never appear in a train query.
Vocabulary (object names, synonyms, tags, receptacles) comes from the scene catalogue; the
extra ways of naming receptacles ("sofa" for couch) live in ``query_templates``, shared by both
splits like the catalogue's synonyms. Deterministic: the same code writes the same bytes.

The data lives beside this module: ``query_templates`` (query types, counts, object splits,
receptacle aliases, templates, tool uses), ``query_needs`` (implicit needs and non-task
utterances, ``train_wordings``) and ``dataset_files`` (``load_split``, ``load_non_tasks``);
every name is importable from here too.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

from vilabot_warp.conventions import rng_for
from vilabot_warp.planner.dataset_files import default_dataset_dir, load_non_tasks, load_split
from vilabot_warp.planner.lexicon import find_mentions, object_surfaces, plural, receptacle_surfaces, words
from vilabot_warp.planner.plan import DELIVER, RELOCATE, Plan
from vilabot_warp.planner.query_needs import NEEDS, NON_TASKS, Need, train_non_tasks, train_wordings
from vilabot_warp.planner.query_templates import (
    COUNTS,
    IMPLICIT_TRAIN_REPEATS,
    QUERY_TYPES,
    RECEPTACLE_ALIASES,
    RELOCATE_SHARE,
    SPLITS,
    TEMPLATES,
    TEST_OBJECTS,
    TOOL_USES,
    TRAIN_OBJECTS,
)
from vilabot_warp.scene.catalog import OBJECT_BY_NAME, OBJECTS, RECEPTACLES

__all__ = [
    "COUNTS", "IMPLICIT_TRAIN_REPEATS", "NEEDS", "NON_TASKS", "QUERY_TYPES", "RECEPTACLE_ALIASES",
    "RELOCATE_SHARE", "SPLITS", "TEMPLATES", "TEST_OBJECTS", "TOOL_USES", "TRAIN_OBJECTS", "Need",
    "build_split", "default_dataset_dir", "load_non_tasks", "load_split", "main", "train_non_tasks",
    "train_wordings", "write_dataset",
]

_ARTICLE_AN = ("a", "e", "i", "o", "u")


def _a(phrase: str) -> str:
    if phrase.endswith("s") and not phrase.endswith("ss"):  # chips, keys, glasses: "some"
        return "some " + phrase
    return ("an " if phrase.startswith(_ARTICLE_AN) else "a ") + phrase


def _object_words(name: str, type_: str, rng: np.random.Generator) -> str:
    """Structured and abstract queries use the catalogue name; unstructured ones sometimes a
    catalogue synonym."""
    spec = OBJECT_BY_NAME[name]
    options = [name.replace("_", " ")]
    if type_ == "unstructured":
        options += [s.replace("_", " ") for s in spec.synonyms]
    return options[int(rng.integers(len(options)))]


def _receptacle_words(name: str, type_: str, rng: np.random.Generator) -> str:
    options = [name.replace("_", " ")]
    if type_ in ("unstructured", "implicit"):
        options += list(RECEPTACLE_ALIASES.get(name, ()))
    return options[int(rng.integers(len(options)))]


def _home(rng: np.random.Generator, must_objects, must_receptacles, *, avoid_objects=(),
          hard_tags=(), num_objects=9, num_receptacles=7):
    """A plausible home: the given things, distractors sharing a tag with the goal, random
    distractors; each object's usual receptacle is present too. Sorted names."""
    objects = list(dict.fromkeys(must_objects))
    banned = set(avoid_objects) | set(objects)
    hard = [o.name for o in OBJECTS if o.name not in banned and set(o.tags) & set(hard_tags)]
    rng.shuffle(hard)
    objects += hard[:3]
    rest = [o.name for o in OBJECTS if o.name not in banned and o.name not in objects]
    rng.shuffle(rest)
    objects += rest[: max(0, num_objects - len(objects))]
    receptacles = list(dict.fromkeys(must_receptacles))
    for obj in objects[:3]:
        receptacles.append(OBJECT_BY_NAME[obj].found_on[0])
    receptacles = list(dict.fromkeys(receptacles))
    others = [r.name for r in RECEPTACLES if r.name not in receptacles]
    rng.shuffle(others)
    receptacles += others[: max(0, num_receptacles - len(receptacles))]
    return sorted(objects), sorted(receptacles)


def _fill(template: str, **slots) -> str:
    text = template.format(**slots)
    return text[0].upper() + text[1:]


def _explicit_record(split: str, type_: str, variant: str, template: str, index: int) -> dict:
    rng = rng_for("queries", split, type_, variant, index)
    pool = TEST_OBJECTS if split == "test" else TRAIN_OBJECTS
    context = None
    if "{ctx}" in template:
        uses = [u for u in TOOL_USES if u[0] in pool]
        obj, use, ctx_words = uses[int(rng.integers(len(uses)))]
        context = object_surfaces()[tuple(ctx_words.split())]
    else:
        obj = pool[int(rng.integers(len(pool)))]
        use = ctx_words = ""
    spec = OBJECT_BY_NAME[obj]
    recs = [r.name for r in RECEPTACLES]
    source = spec.found_on[int(rng.integers(len(spec.found_on)))]
    target = None
    if variant == RELOCATE:
        target = recs[int(rng.integers(len(recs)))]
        while target == source:
            target = recs[int(rng.integers(len(recs)))]
    obj_words = _object_words(obj, type_, rng)
    rec_words = _receptacle_words(target, type_, rng) if target else ""
    src_words = _receptacle_words(source, type_, rng)
    query = _fill(template, obj=obj_words, a_obj=_a(obj_words), objs=plural(obj_words), rec=rec_words,
                  src=src_words, use=use, ctx=ctx_words)
    objects, receptacles = _home(rng, [obj], [source] + ([target] if target else []),
                                 avoid_objects=[context] if context else [], hard_tags=spec.tags)
    plan = Plan(variant, obj, target)
    return {
        "query": query, "type": type_, "variant": variant, "object": obj, "objects": [obj],
        "need": None, "need_phrase": None, "receptacle": target, "steps": list(plan.steps),
        "object_phrase": obj_words, "receptacle_phrase": rec_words or None,
        "source_phrase": src_words if "{src}" in template else None,
        "source_receptacle": source if "{src}" in template else None,
        "home": {"objects": objects, "receptacles": receptacles},
    }


def _train_pairs() -> list[tuple[Need, str]]:
    """Every (need, train wording), in a fixed shuffled order (so both variants see all needs)."""
    pairs = [(need, phrase) for need in NEEDS for phrase in train_wordings(need)]
    order = rng_for("queries", "train", "implicit", "order").permutation(len(pairs))
    return [pairs[i] for i in order]


def _implicit_count(split: str) -> int:
    return IMPLICIT_TRAIN_REPEATS * len(_train_pairs()) if split == "train" else COUNTS[split]


def _implicit_record(split: str, variant: str, template: str, index: int, slot: int = 0) -> dict:
    """``slot``: the record's place among the split's implicit records (train: which wording)."""
    rng = rng_for("queries", split, "implicit", variant, index)
    if split == "test":
        need = NEEDS[int(rng.integers(len(NEEDS)))]
        phrase = need.test[int(rng.integers(len(need.test)))]
    else:
        pairs = _train_pairs()
        need, phrase = pairs[slot % len(pairs)]
    fitting = list(need.fitting())
    present = [fitting[i] for i in sorted(rng.choice(len(fitting), size=min(len(fitting), int(rng.integers(1, 3))),
                                                     replace=False))]
    recs = [r.name for r in RECEPTACLES]
    target = recs[int(rng.integers(len(recs)))] if variant == RELOCATE else None
    rec_words = _receptacle_words(target, "implicit", rng) if target else ""
    query = _fill(template, need=phrase, rec=rec_words)
    found_on = [OBJECT_BY_NAME[o].found_on[0] for o in present]
    tags = {t for o in present for t in OBJECT_BY_NAME[o].tags}
    objects, receptacles = _home(rng, present, found_on + ([target] if target else []),
                                 avoid_objects=fitting, hard_tags=tags)
    plan = Plan(variant, present[0], target)
    return {
        "query": query, "type": "implicit", "variant": variant, "object": None, "objects": fitting,
        "need": need.name, "need_phrase": phrase, "receptacle": target, "steps": list(plan.steps),
        "object_phrase": None, "receptacle_phrase": rec_words or None,
        "source_phrase": None, "source_receptacle": None,
        "home": {"objects": objects, "receptacles": receptacles},
    }


def build_split(split: str) -> list[dict]:
    """All records of ``split``, in a fixed order."""
    records = []
    for type_ in QUERY_TYPES:
        count = _implicit_count(split) if type_ == "implicit" else COUNTS[split]
        num_relocate = round(count * RELOCATE_SHARE[type_])
        for variant, num in ((RELOCATE, num_relocate), (DELIVER, count - num_relocate)):
            templates = TEMPLATES[(split, type_, variant)]
            offset = 0 if variant == RELOCATE else num_relocate
            for i in range(num):
                template = templates[i % len(templates)]
                if type_ == "implicit":
                    record = _implicit_record(split, variant, template, i, slot=offset + i)
                else:
                    record = _explicit_record(split, type_, variant, template, i)
                record["template"] = template
                records.append(record)
    for i, record in enumerate(records):
        record["id"] = f"{split}-{i:04d}"
    _check(records)
    _check_split_disjoint()
    return records


def _normalised(text: str) -> str:
    return " ".join(words(text))


def _check_split_disjoint() -> None:
    """No need wording and no non-task utterance in both splits (compared as lower-case words,
    so punctuation or case alone does not make a test wording new). Only the train side is
    named on failure."""
    test_needs = {_normalised(p) for need in NEEDS for p in need.test}
    shared = [p for need in NEEDS for p in train_wordings(need) if _normalised(p) in test_needs]
    assert not shared, f"train need wordings also in the test split: {shared}"
    test_chat = {_normalised(q) for q in NON_TASKS["test"]}
    shared = [q for q in train_non_tasks() if _normalised(q) in test_chat]
    assert not shared, f"train non-tasks also in the test split: {shared}"
    for need in NEEDS:
        wordings = train_wordings(need)
        assert len(set(map(_normalised, wordings))) == len(wordings), f"repeated train wording of {need.name}"


def _check(records: list[dict]) -> None:
    """The builder's own invariants: each query names its goal (and nothing else pickable but a
    "this <thing>" it is used on); implicit ones name no object at all."""
    objects = object_surfaces()
    receptacles = receptacle_surfaces({a: r for r, al in RECEPTACLE_ALIASES.items() for a in al})
    for record in records:
        named = [m.name for m in find_mentions(words(record["query"]), objects, receptacles) if m.kind == "object"]
        if record["type"] == "implicit":
            assert not named, (record["query"], named)
        else:
            assert named and named[0] == record["object"] or record["object"] in named, (record["query"], named)
        assert set(record["objects"]) & set(record["home"]["objects"]), record
        if record["receptacle"]:
            assert record["receptacle"] in record["home"]["receptacles"], record


def write_dataset(out: Path) -> dict[str, int]:
    out.mkdir(parents=True, exist_ok=True)
    counts = {}
    for split in SPLITS:
        records = build_split(split)
        with open(out / f"{split}.jsonl", "w", encoding="utf-8") as f:
            f.writelines(json.dumps(record, sort_keys=True) + "\n" for record in records)
        counts[split] = len(records)
        with open(out / f"non_tasks_{split}.jsonl", "w", encoding="utf-8") as f:
            f.writelines(json.dumps({"id": f"{split}-non-task-{i:03d}", "query": query, "type": "non_task"},
                                   sort_keys=True) + "\n" for i, query in enumerate(train_non_tasks() if split == "train" else NON_TASKS[split]))
    return counts


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=default_dataset_dir())
    args = parser.parse_args(argv)
    counts = write_dataset(args.out)
    print(json.dumps({"out": str(args.out), **counts}))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
