"""The open-vocabulary splits: requests made in homes whose names are not catalogue names.

    python -m vilabot_warp.planner.open_vocab_dataset --out data/queries

writes ``test_open_vocab.jsonl`` (the TEST vocabulary of ``open_vocab_vocabulary``, the main test
split's templates and need wordings) and ``dev_open_vocab.jsonl`` (the DEV vocabulary, templates
of its own and the train need wordings: the one the planner is tuned on). Records have the main
splits' fields plus ``vocabulary: "open"`` and ``kind`` (implicit records: ``need``, ``attribute``
or ``purpose``). Every object and receptacle of a record's home comes from the split's
vocabulary, so none is a catalogue name; an implicit record's ``objects`` is every thing of the
vocabulary that fits its request (the need it meets, the attribute it has, the purpose it
serves), and the home holds one or two of them and no other.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from vilabot_warp.conventions import rng_for
from vilabot_warp.planner.dataset_builder import NEEDS, QUERY_TYPES, TEMPLATES, _a, _fill, train_wordings
from vilabot_warp.planner.open_vocab_vocabulary import (
    DEV_RECEPTACLES,
    DEV_THINGS,
    TEST_RECEPTACLES,
    TEST_THINGS,
    Thing,
)
from vilabot_warp.planner.plan import DELIVER, RELOCATE, Plan
from vilabot_warp.planner.vocabulary import canonical_name, name_words

SPLITS = {"test": "test_open_vocab", "dev": "dev_open_vocab"}
COUNT_PER_TYPE = 30
RELOCATE_SHARE = {"structured": 0.5, "abstract_noun": 0.4, "unstructured": 0.45, "implicit": 0.25}

_DEV_TEMPLATES: dict[tuple[str, str], tuple[str, ...]] = {
    ("structured", RELOCATE): ("Shift the {obj} to the {rec}.", "Bring the {obj} over to the {rec}."),
    ("structured", DELIVER): ("Fetch the {obj} and hand it to me.", "Come back with the {obj}."),
    ("abstract_noun", DELIVER): ("Find me {a_obj}.", "I'm after {a_obj}."),
    ("abstract_noun", RELOCATE): ("Put {a_obj} onto the {rec}.",),
    ("unstructured", DELIVER): ("Any chance you could find the {obj} for me?",
                                "The {obj} is over on the {src}, could you get it?"),
    ("unstructured", RELOCATE): ("I'd be grateful if the {obj} went on the {rec}.",
                                 "Take the {obj} off the {src} and set it on the {rec}."),
    ("implicit", DELIVER): ("{need}, please.",),
    ("implicit", RELOCATE): ("{need}. Leave it on the {rec}.",),
}
#: Attribute and purpose requests (implicit records of kind "attribute" / "purpose").
_ASK_TEMPLATES = {
    "test": {"attribute": ("Could you bring me something {attr}?", "I'd like something {attr}, please."),
             "purpose": ("I need something to {purpose}.", "Can you get me something to {purpose}?")},
    "dev": {"attribute": ("Get me something {attr}.",),
            "purpose": ("Bring me something I can use to {purpose}.",)},
}


def _templates(split: str, type_: str, variant: str) -> tuple[str, ...]:
    if split == "dev":
        return _DEV_TEMPLATES[(type_, variant)]
    # The main test split's templates, less the ones about a catalogue tool and its use.
    return tuple(t for t in TEMPLATES[("test", type_, variant)] if "{ctx}" not in t)


def _attributes(thing: Thing) -> tuple[str, ...]:
    return ((thing.colour,) if thing.colour else ()) + thing.traits


def _fits(thing: Thing, kind: str, key: str) -> bool:
    if kind == "need":
        return key in thing.needs
    if kind == "attribute":
        return key in _attributes(thing)
    return thing.purpose == key


def _home(rng, things, receptacles, goals: list[Thing], kind: str | None, key: str | None,
          must_receptacles: list[str]) -> tuple[list[str], list[str]]:
    """Names of the goal(s), 4-7 distractors that do not fit the request, 3-5 receptacles."""
    others = [t for t in things if t not in goals and not (kind and _fits(t, kind, key))]
    order = rng.permutation(len(others))[: int(rng.integers(4, 8))]
    objects = [t.name for t in goals] + [others[i].name for i in order]
    recs = list(dict.fromkeys(must_receptacles))
    rest = [r for r in receptacles if r not in recs]
    recs += [rest[i] for i in rng.permutation(len(rest))[: max(0, int(rng.integers(3, 6)) - len(recs))]]
    rng.shuffle(objects)
    rng.shuffle(recs)
    return objects, recs


def _implicit(split, rng, things, receptacles, variant, template_index):
    """(query, kind, need name or None, fitting things, target) of one implicit record."""
    kinds = ("need", "need", "attribute", "purpose") if variant == DELIVER else ("need",)
    kind = kinds[template_index % len(kinds)]
    if kind == "need":
        needs = sorted({n for t in things for n in t.needs})
        key = needs[int(rng.integers(len(needs)))]
        spec = next(n for n in NEEDS if n.name == key)
        wordings = spec.test if split == "test" else train_wordings(spec)
        text = wordings[int(rng.integers(len(wordings)))]
    elif kind == "attribute":
        # An attribute at most two things of the vocabulary share, so the home can hold every one.
        pool = sorted({a for t in things for a in _attributes(t)})
        pool = [a for a in pool if sum(_fits(t, "attribute", a) for t in things) <= 2]
        key = pool[int(rng.integers(len(pool)))]
        text = key
    else:
        purposes = sorted(t.purpose for t in things if t.purpose)
        key = purposes[int(rng.integers(len(purposes)))]
        text = key
    fitting = [t for t in things if _fits(t, kind, key)]
    return kind, key, text, fitting


def _record(split: str, type_: str, variant: str, index: int) -> dict:
    things = TEST_THINGS if split == "test" else DEV_THINGS
    receptacles = TEST_RECEPTACLES if split == "test" else DEV_RECEPTACLES
    rng = rng_for("open_vocab", split, type_, variant, index)
    target = receptacles[int(rng.integers(len(receptacles)))] if variant == RELOCATE else None
    source = receptacles[int(rng.integers(len(receptacles)))]
    while source == target:
        source = receptacles[int(rng.integers(len(receptacles)))]
    rec_words = name_words(target).lower() if target else ""
    kind = need = None
    if type_ == "implicit":
        kind, key, text, fitting = _implicit(split, rng, things, receptacles, variant, index)
        need = key if kind == "need" else None
        present = [fitting[i] for i in sorted(rng.choice(len(fitting), size=min(len(fitting), int(rng.integers(1, 3))),
                                                         replace=False))]
        if kind == "need":
            templates = _templates(split, type_, variant)
            template = templates[index % len(templates)]
            query = _fill(template, need=text, rec=rec_words)
        else:
            templates = _ASK_TEMPLATES[split][kind]
            template = templates[index % len(templates)]
            query = _fill(template, attr=text, purpose=text)
        goal, objects_fit = present[0], [t.name for t in fitting]
    else:
        templates = _templates(split, type_, variant)
        template = templates[index % len(templates)]
        goal = things[int(rng.integers(len(things)))]
        present, objects_fit = [goal], [goal.name]
        query = _fill(template, obj=goal.say, a_obj=_a(goal.say), objs=goal.say, rec=rec_words,
                      src=name_words(source).lower())
    must = ([target] if target else []) + ([source] if "{src}" in template else [])
    objects, recs = _home(rng, things, receptacles, present, kind, key if kind else None, must)
    plan = Plan(variant, canonical_name(goal.name), canonical_name(target) if target else None)
    return {
        "query": query, "type": type_, "variant": variant, "vocabulary": "open", "kind": kind,
        "object": None if type_ == "implicit" else canonical_name(goal.name),
        "objects": [canonical_name(n) for n in objects_fit], "need": need,
        "receptacle": canonical_name(target) if target else None, "steps": list(plan.steps),
        "template": template, "home": {"objects": objects, "receptacles": recs},
    }


def build_open_split(split: str) -> list[dict]:
    """The records of the open-vocabulary ``split`` ("test" or "dev"), in a fixed order."""
    records = []
    for type_ in QUERY_TYPES:
        num_relocate = round(COUNT_PER_TYPE * RELOCATE_SHARE[type_])
        for variant, num in ((RELOCATE, num_relocate), (DELIVER, COUNT_PER_TYPE - num_relocate)):
            records += [_record(split, type_, variant, i) for i in range(num)]
    for i, record in enumerate(records):
        record["id"] = f"{SPLITS[split]}-{i:04d}"
    return records


def write_open_splits(out: Path) -> dict[str, int]:
    out.mkdir(parents=True, exist_ok=True)
    counts = {}
    for split, stem in SPLITS.items():
        records = build_open_split(split)
        with open(out / f"{stem}.jsonl", "w", encoding="utf-8") as f:
            f.writelines(json.dumps(r, sort_keys=True) + "\n" for r in records)
        counts[stem] = len(records)
    return counts


def load_open_split(split: str, root: Path | str | None = None) -> list[dict]:
    """The open-vocabulary records beside ``split`` ("test": ``test_open_vocab.jsonl``, "dev"),
    from ``root`` (default ``data/queries``); empty when the file is missing."""
    from vilabot_warp.planner.dataset_builder import default_dataset_dir

    stem = SPLITS.get(split)
    path = (Path(root) if root is not None else default_dataset_dir()) / f"{stem}.jsonl"
    if stem is None or not path.exists():
        return []
    with open(path, encoding="utf-8") as f:
        return [json.loads(line) for line in f if line.strip()]


def main(argv: list[str] | None = None) -> int:
    from vilabot_warp.planner.dataset_builder import default_dataset_dir

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=default_dataset_dir())
    args = parser.parse_args(argv)
    print(json.dumps({"out": str(args.out), **write_open_splits(args.out)}))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
