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
extra ways of naming receptacles ("sofa" for couch) live here, shared by both splits like the
catalogue's synonyms. Deterministic: the same code writes the same bytes.
"""

from __future__ import annotations

import argparse
import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from vilabot_warp.conventions import rng_for
from vilabot_warp.planner.lexicon import find_mentions, object_surfaces, plural, receptacle_surfaces, words
from vilabot_warp.planner.need_wordings_extra import EXTRA_TRAIN_NON_TASKS, EXTRA_TRAIN_WORDINGS
from vilabot_warp.planner.plan import DELIVER, RELOCATE, Plan
from vilabot_warp.scene.catalog import OBJECT_BY_NAME, OBJECTS, RECEPTACLES

QUERY_TYPES = ("structured", "abstract_noun", "unstructured", "implicit")
SPLITS = ("train", "test")
#: Records per (split, query type).
COUNTS = {"train": 180, "test": 70}
#: Implicit train records: every train need wording (the blind extra ones of
#: ``need_wordings_extra`` too) this many times, in different templates and homes, so E holds
#: each wording.
IMPLICIT_TRAIN_REPEATS = 1

#: Objects only test queries name (about a quarter of the catalogue, spread over its groups).
TEST_OBJECTS: tuple[str, ...] = tuple(o.name for i, o in enumerate(OBJECTS) if i % 4 == 2)
TRAIN_OBJECTS: tuple[str, ...] = tuple(o.name for o in OBJECTS if o.name not in TEST_OBJECTS)

#: Other ways people name receptacles (vocabulary, used by both splits; the offline planner
#: learns them from the train examples' annotations).
RECEPTACLE_ALIASES: dict[str, tuple[str, ...]] = {
    "couch": ("sofa",),
    "fridge": ("refrigerator",),
    "counter": ("kitchen counter",),
    "nightstand": ("bedside table",),
    "shelf": ("bookshelf",),
    "cabinet": ("cupboard",),
    "dresser": ("chest of drawers",),
    "tv_stand": ("tv unit",),
    "dining_table": ("dinner table",),
    "kitchen_island": ("island",),
    "desk": ("writing desk",),
}

# Templates. {obj}: the object's words; {a_obj}: with "a"/"an"; {objs}: plural; {rec}: target
# receptacle; {src}: where the object is now. Capitalised on output.
TEMPLATES: dict[tuple[str, str, str], tuple[str, ...]] = {
    ("train", "structured", RELOCATE): (
        "Move the {obj} to the {rec}.",
        "Put the {obj} on the {rec}.",
        "Place the {obj} on the {rec}.",
        "Take the {obj} to the {rec}.",
        "Carry the {obj} to the {rec}.",
        "Relocate the {obj} to the {rec}.",
        "Set the {obj} on the {rec}.",
    ),
    ("train", "structured", DELIVER): (
        "Bring the {obj} to me.",
        "Give me the {obj}.",
        "Fetch the {obj} for me.",
        "Hand me the {obj}.",
        "Bring the {obj} here.",
    ),
    ("test", "structured", RELOCATE): (
        "Transfer the {obj} to the {rec}.",
        "Drop the {obj} off at the {rec}.",
        "Get the {obj} onto the {rec}.",
        "Leave the {obj} on the {rec}.",
    ),
    ("test", "structured", DELIVER): (
        "Deliver the {obj} to me.",
        "Pass me the {obj}.",
        "Get the {obj} and give it to me.",
    ),
    ("train", "abstract_noun", DELIVER): (
        "Bring me {a_obj}.",
        "Get me {a_obj}.",
        "I want {a_obj}.",
        "Can I have {a_obj}?",
        "Fetch me {a_obj}.",
        "I would like {a_obj}.",
    ),
    ("train", "abstract_noun", RELOCATE): (
        "Put {a_obj} on the {rec}.",
        "Bring {a_obj} to the {rec}.",
        "Place {a_obj} on the {rec}.",
    ),
    ("test", "abstract_noun", DELIVER): (
        "Grab me {a_obj}.",
        "{a_obj}, please.",
        "I'd love {a_obj}.",
        "Could I get {a_obj}?",
    ),
    ("test", "abstract_noun", RELOCATE): (
        "Leave {a_obj} on the {rec}.",
        "Set {a_obj} down on the {rec}.",
    ),
    ("train", "unstructured", DELIVER): (
        "I could really use {a_obj} right now, would you get me one?",
        "Hey, would you mind bringing me the {obj}? Thanks.",
        "I left my {obj} on the {src}, could you bring it to me?",
        "Could you go and find {a_obj} for me please?",
        "Do we have any {objs}? Bring me one if so.",
        "Please find my {obj} and bring it over here.",
        "I need {a_obj} to {use} this {ctx}.",
        "The {obj} is on the {src}, please bring it here.",
        "Could you get me the {obj} that is lying on the {src}?",
        "There should be {a_obj} on the {src}; I'd like it brought to me.",
    ),
    ("train", "unstructured", RELOCATE): (
        "The {obj} should go on the {rec}, could you put it there?",
        "Could you please tidy up and put the {obj} on the {rec}?",
        "When you get a chance, move the {obj} over to the {rec} for me.",
        "I think the {obj} belongs on the {rec}, can you take it there?",
        "Grab the {obj} from the {src} and put it on the {rec}, please.",
        "I'd like the {obj} on the {rec} where it belongs.",
        "Can the {obj} go onto the {rec}? It's in the way here.",
    ),
    ("test", "unstructured", DELIVER): (
        "I'd really appreciate it if you could track down the {obj} for me.",
        "Would you be so kind as to get me {a_obj}?",
        "My {obj} is somewhere on the {src}, I need it over here.",
        "Is there {a_obj} around? I'd like one.",
        "Can you find me {a_obj}? I want to {use} this {ctx}.",
    ),
    ("test", "unstructured", RELOCATE): (
        "It would be great if the {obj} ended up on the {rec}.",
        "Can you help me out and stick the {obj} on the {rec}?",
        "Pick up the {obj} off the {src} and leave it on the {rec}.",
        "The {rec} is where the {obj} goes, please take it there.",
    ),
    ("train", "implicit", DELIVER): (
        "{need}.",
        "{need}, can you help?",
        "Excuse me, {need}.",
    ),
    ("train", "implicit", RELOCATE): (
        "{need}. Put it on the {rec}.",
    ),
    ("test", "implicit", DELIVER): (
        "{need}, if you don't mind.",
        "Robot, {need}.",
        "Um, {need}...",
    ),
    ("test", "implicit", RELOCATE): (
        "{need}, and leave it on the {rec} for me.",
    ),
}

#: Share of relocate records per query type (the rest deliver).
RELOCATE_SHARE = {"structured": 0.5, "abstract_noun": 0.4, "unstructured": 0.45, "implicit": 0.25}

#: A tool and the thing it is used on, for "I need a bottle opener to open this soda".
TOOL_USES: tuple[tuple[str, str, str], ...] = (
    ("bottle_opener", "open", "soda"),
    ("bottle_opener", "open", "juice"),
    ("knife", "cut", "bread"),
    ("knife", "slice", "cake"),
    ("spoon", "eat", "cereal"),
    ("fork", "eat", "cake"),
    ("fork", "eat", "sandwich"),
    ("sponge", "clean", "plate"),
    ("sponge", "wash", "bowl"),
    ("pen", "write in", "notebook"),
    ("glasses", "read", "book"),
    ("glasses", "read", "newspaper"),
    ("plate", "serve", "cake"),
    ("bowl", "pour", "cereal"),
    ("cup", "pour", "milk"),
    ("mug", "pour", "juice"),
    ("towel", "dry", "cup"),
)


@dataclass(frozen=True)
class Need:
    """An implicit need: the objects carrying every tag of ``all_of`` and none of ``none_of``
    fit it; ``phrases`` say it without naming an object, split between train and test."""

    name: str
    all_of: tuple[str, ...]
    none_of: tuple[str, ...]
    train: tuple[str, ...]
    test: tuple[str, ...]

    def fitting(self) -> tuple[str, ...]:
        return tuple(o.name for o in OBJECTS
                     if all(t in o.tags for t in self.all_of) and not any(t in o.tags for t in self.none_of))


NEEDS: tuple[Need, ...] = (
    Need("hungry_sweet", ("food", "sweet"), (),
         ("I am feeling hungry, bring me something sweet", "I have a sweet tooth right now",
          "I'm craving something sugary",
          "I want a little treat", "I need some dessert-like snack"),
         ("I could go for a sugary treat", "my blood sugar is low, I want something sweet to eat")),
    Need("hungry_salty", ("food", "salty"), (),
         ("I want a salty snack", "I'm peckish for something savoury and crunchy",
          "I'd like something savoury to nibble"),
         ("I fancy something salty to munch on",)),
    Need("healthy", ("fruit",), (),
         ("I want something healthy to eat", "bring me some fruit",
          "I need a snack that is good for me"),
         ("I'm trying to eat better, get me a piece of fruit",)),
    Need("meal", ("food",), ("sweet", "snack", "fruit", "drink"),
         ("I'm starving, I need a proper meal", "I skipped lunch and I'm really hungry",
          "I want some lunch", "dinner is late and I am famished"),
         ("I haven't eaten all day",)),
    Need("breakfast", ("breakfast",), (),
         ("I want to make breakfast", "it's breakfast time, bring me something for it",
          "I just woke up and want to eat something"),
         ("I'd like something for my morning meal",)),
    Need("thirsty", ("drink",), ("warm",),
         ("I am thirsty", "I need something to drink", "bring me a drink",
          "I want something to quench my thirst", "I'm dehydrated"),
         ("I'm parched", "my throat is dry")),
    Need("cold", ("cold_weather",), (),
         ("I am cold", "it's freezing in here",
          "I'm freezing on the sofa", "I need to warm up"),
         ("I'm shivering", "I feel chilly")),
    Need("read", ("reading", "leisure"), (),
         ("I want something to read", "I'd like to read for a while", "I want to read in bed tonight",
          "I'd like a good story"),
         ("I'm bored and want a story to get lost in",)),
    Need("bored", ("toy",), (),
         ("the kids are bored, bring them something to play with", "I want to play",
          "the children want to have some fun", "I'd like a game to pass the time"),
         ("my son needs something to entertain himself",)),
    Need("headache", ("medicine",), (),
         ("I have a headache", "I'm not feeling well, I need something for the pain",
          "I'm in pain", "my back aches badly"),
         ("my head is pounding", "I think I'm coming down with a fever")),
    Need("sneeze", ("sneeze",), (),
         ("I keep sneezing", "I have a runny nose",
          "I have a cold and keep coughing"),
         ("I need to blow my nose",)),
    Need("going_out", ("leaving",), ("rain",),
         ("I'm about to leave the house", "I'm heading out now",
          "I'm leaving for work", "I need to lock up on my way out"),
         ("I'm off to the shops",)),
    Need("rain", ("rain",), (),
         ("it's raining outside and I have to go out", "I don't want to get wet outside",
          "there's a storm outside and I'm going out"),
         ("it's pouring out there",)),
    Need("work", ("work", "electronics"), (),
         ("I need to get some work done", "I have to answer my emails",
          "I need to join an online meeting", "I have to do my homework online"),
         ("I've got a report to finish",)),
    Need("write", ("writing",), (),
         ("I need to write something down", "I want to take some notes",
          "I need to sign something", "I want to make a shopping list"),
         ("I have to jot down a number",)),
    Need("music", ("music",), (),
         ("I want to listen to music", "I'd like to hear some songs",
          "I'd like to listen to a podcast without disturbing anyone"),
         ("I want to enjoy my playlist quietly",)),
    Need("call", ("calling",), (),
         ("I need to call my mother", "I have to ring the doctor",
          "I need to make a call", "I have to get in touch with my sister"),
         ("I want to text my friend",)),
    Need("watch_tv", ("tv",), (),
         ("I want to change the channel", "I'd like to watch the news on tv",
          "I want to switch on the tv", "my show is about to start"),
         ("the volume is too loud",)),
    Need("see", ("vision",), (),
         ("I can't read the small print", "everything looks blurry to me",
          "I can't see the words on this page clearly", "my eyesight is bad without help"),
         ("my eyes are struggling with this tiny text",)),
    Need("dark", ("light",), (),
         ("it's too dark in here", "the power is out and it's dark",
          "I need some light in here", "it's getting dark and I want to light up the room"),
         ("I can barely see anything, it's so dim",)),
    Need("sleepy", ("sleep",), (),
         ("I'm sleepy and my neck hurts", "I want to lie down and rest my head",
          "I'm going to sleep on the couch tonight",
          "I want to be comfortable while I sleep"),
         ("I'd like to take a nap",)),
    Need("dry", ("drying",), (),
         ("I just got out of the shower", "my hands are wet",
          "I need to dry off"),
         ("I'm dripping wet after my bath",)),
    Need("teeth", ("teeth",), (),
         ("I want to brush my teeth", "my breath smells",
          "I want fresh breath before my date"),
         ("I have to clean my teeth before bed",)),
    Need("wash", ("washing",), (),
         ("my hands are dirty", "I need to wash my hands",
          "I need to clean my hands before dinner"),
         ("my fingers are sticky",)),
    Need("open_bottle", ("opening",), (),
         ("I can't get the cap off this drink", "I need to open a bottle",
          "this cap is stuck"),
         ("this beer won't open",)),
    Need("warm_drink", ("warm", "drink"), (),
         ("I want to make some hot tea", "I'd like a hot coffee",
          "I want something hot to drink"),
         ("I fancy some hot cocoa",)),
    Need("cut", ("cutting",), (),
         ("I need to slice some vegetables", "I want to chop an onion",
          "I need to cut some cheese"),
         ("I have to dice these carrots",)),
    Need("cook", ("cooking",), (),
         ("I'm going to fry some eggs", "I want to cook dinner",
          "I'm making an omelette", "I want to stir-fry some vegetables"),
         ("I'd like to make pancakes",)),
    Need("clean", ("cleaning",), (),
         ("I spilled something on the floor", "I need to scrub a mess",
          "the table is dirty and needs wiping"),
         ("there's a sticky stain I have to wipe",)),
    Need("comfort", ("comfort", "toy"), (),
         ("my daughter is scared and wants something to cuddle", "the baby needs something soft to hug",
          "my little one is crying and needs a soft friend"),
         ("I feel lonely and want something cuddly",)),
    Need("dessert", ("dessert",), (),
         ("it's my birthday and I want dessert", "I'd like something to celebrate with after dinner",
          "I want something sweet after my meal"),
         ("we are having a party and need a treat to share",)),
)

#: Things people say to a robot that are not fetch-or-move tasks: the planner must refuse them.
#: Written to ``non_tasks.jsonl`` (split like the rest), not counted among the four query types.
NON_TASKS: dict[str, tuple[str, ...]] = {
    "train": (
        "What time is it?", "Tell me a joke.", "How are you today?", "What is your name?",
        "Good morning!", "Thank you, that's all.", "Who won the football game last night?",
        "What colour is the sky?", "Can you sing a song?", "How old are you?", "Never mind.",
        "What day is it today?", "Do you like music?", "Where were you born?", "Goodnight robot.",
        "What is the capital of France?", "How many legs does a spider have?", "I love you.",
        "Are you a robot?", "What is two plus two?", "Is the apple red?", "How big is the couch?",
        "Which room is the kitchen?", "Stop talking.", "Hello there.", "Explain quantum physics.",
        "What should I name my cat?", "Who is the president?", "Say something funny.",
        "What did you have for breakfast?",
        # Greetings, farewells, thanks and other pleasantries (a class of their own: they name
        # no object and no need, yet are short and friendly like many requests).
        "Hello!", "Hey robot.", "Good evening.", "Good afternoon, robot.", "Welcome back.",
        "Lovely to see you again.", "Goodbye.", "Bye for now.", "Take care.", "Have a nice day.",
        "Talk to you tomorrow.", "Thanks a lot.", "Cheers.", "You're welcome.", "Sorry about that.",
        "Good job, robot.", "Congratulations!",
        # Other talk that is no fetch-or-move task: replies, statements, commands of other kinds.
        "Okay, sounds good.", "Let me think for a moment.", "I'm fine, thank you.", "That's interesting.",
        "We had a lovely day at the beach.", "My sister is visiting next week.", "Wake me up at seven.",
        "Dance for me.", "Count to ten.", "Be quiet.",
    ),
    "test": (
        "What's the weather like?", "Hi, how's it going?", "Can you tell me a story?",
        "What year is it?", "Who made you?", "Do you dream?", "What is the meaning of life?",
        "Nice to meet you.", "How tall is the fridge?", "What does a cookie taste like?",
        "See you later.", "Is it going to snow tomorrow?", "What's your favourite colour?",
        "Play some jazz.", "How far away is the moon?",
    ),
}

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


def train_wordings(need: Need) -> tuple[str, ...]:
    """The train wordings of ``need``: its own and the blind extra ones."""
    return need.train + EXTRA_TRAIN_WORDINGS.get(need.name, ())


def train_non_tasks() -> tuple[str, ...]:
    return NON_TASKS["train"] + EXTRA_TRAIN_NON_TASKS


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


def load_split(split: str, root: Path | str | None = None) -> list[dict]:
    """Records of ``split`` from ``root`` (default: the repository's ``data/queries``)."""
    from vilabot_warp.errors import UserError

    if split not in SPLITS:
        raise UserError(f"unknown split {split!r} (expected train or test)")
    root = Path(root) if root is not None else default_dataset_dir()
    path = root / f"{split}.jsonl"
    if not path.exists():
        raise UserError(f"{path} not found: build it with python -m vilabot_warp.planner.dataset_builder --out {root}")
    with open(path, encoding="utf-8") as f:
        return [json.loads(line) for line in f if line.strip()]


def load_non_tasks(split: str, root: Path | str | None = None) -> list[dict]:
    """The non-task requests of ``split`` (empty when the file is missing)."""
    root = Path(root) if root is not None else default_dataset_dir()
    path = root / f"non_tasks_{split}.jsonl"
    if not path.exists():
        return []
    with open(path, encoding="utf-8") as f:
        return [json.loads(line) for line in f if line.strip()]


def default_dataset_dir() -> Path:
    return Path(__file__).resolve().parents[2] / "data" / "queries"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=default_dataset_dir())
    args = parser.parse_args(argv)
    counts = write_dataset(args.out)
    print(json.dumps({"out": str(args.out), **counts}))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
