"""The query dataset's templates and fixed numbers: query types, splits, per-split counts, the
objects each split may name, receptacle aliases, the wordings of every (split, type, variant),
the relocate share and the tool uses of "I need a bottle opener to open this soda".

Data only; ``dataset_builder`` fills these into records.
"""

from __future__ import annotations

from vilabot_warp.planner.plan import DELIVER, RELOCATE
from vilabot_warp.scene.catalog import OBJECTS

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
