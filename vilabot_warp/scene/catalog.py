"""The catalogue: rooms, receptacles, pickable objects and people. One source of truth.

The scene generator places from it, the loader's default class vocabulary comes from it, the
sensors take albedo from it, and the planner's vocabulary (objects O, receptacles R, and the
implicit needs an object fits) comes from it. Names are snake_case and are the USD class labels.

Sizes are metres: ``size`` is (width x, depth y, height z) of the box the item occupies when
axis-aligned at yaw 0. A receptacle's ``surface_heights`` are the heights (m, above the floor)
of the surfaces objects rest on. Colours are linear RGB in [0, 1].
"""

from __future__ import annotations

from dataclasses import dataclass

from vilabot_warp.conventions import NONE_CLASS, UNLABELED_CLASS


@dataclass(frozen=True)
class ReceptacleSpec:
    """A piece of furniture objects can rest on."""

    name: str
    size: tuple[float, float, float]
    surface_heights: tuple[float, ...]
    color: tuple[float, float, float]
    rooms: tuple[str, ...]
    #: "box" (solid block), "table" (top + legs), "shelf" (frame + boards), "seat" (seat + back),
    #: "bed", "sink" (counter with a basin cut): the generator's shape recipe.
    shape: str = "box"
    against_wall: bool = True


@dataclass(frozen=True)
class ObjectSpec:
    """A pickable object."""

    name: str
    size: tuple[float, float, float]
    color: tuple[float, float, float]
    #: Receptacle names it is usually found on, most likely first.
    found_on: tuple[str, ...]
    #: Properties the planner grounds implicit needs in ("sweet", "drink", "warm", ...).
    tags: tuple[str, ...] = ()
    #: "box", "cylinder" or "sphere": the generator's shape recipe.
    shape: str = "box"
    #: Words a person may use for it besides its name ("soda", "pop" for soda_can).
    synonyms: tuple[str, ...] = ()


@dataclass(frozen=True)
class RoomSpec:
    name: str
    #: Receptacles this room always has, then ones it may have.
    required: tuple[str, ...]
    optional: tuple[str, ...]
    #: Activities people do here (a person in this room is tagged with one).
    activities: tuple[str, ...]
    floor_color: tuple[float, float, float]


STRUCTURE_CLASSES: tuple[str, ...] = ("wall", "floor", "ceiling", "door_frame")
PERSON_CLASS = "person"

RECEPTACLES: tuple[ReceptacleSpec, ...] = (
    ReceptacleSpec("counter", (1.8, 0.6, 0.9), (0.9,), (0.75, 0.72, 0.68), ("kitchen",)),
    ReceptacleSpec("kitchen_island", (1.4, 0.8, 0.9), (0.9,), (0.55, 0.45, 0.35), ("kitchen",),
                   against_wall=False),
    ReceptacleSpec("sink", (1.0, 0.6, 0.9), (0.9,), (0.85, 0.85, 0.88), ("kitchen", "bathroom"),
                   shape="sink"),
    ReceptacleSpec("fridge", (0.8, 0.7, 1.8), (1.8,), (0.92, 0.93, 0.95), ("kitchen",)),
    ReceptacleSpec("kitchen_table", (1.2, 0.8, 0.75), (0.75,), (0.62, 0.45, 0.28), ("kitchen",),
                   shape="table", against_wall=False),
    ReceptacleSpec("dining_table", (1.8, 0.9, 0.75), (0.75,), (0.45, 0.30, 0.18), ("dining_room",),
                   shape="table", against_wall=False),
    ReceptacleSpec("chair", (0.5, 0.5, 0.9), (0.46,), (0.50, 0.35, 0.22),
                   ("kitchen", "dining_room", "bedroom", "living_room"), shape="seat",
                   against_wall=False),
    ReceptacleSpec("couch", (2.0, 0.9, 0.85), (0.45,), (0.30, 0.38, 0.55), ("living_room",),
                   shape="seat"),
    ReceptacleSpec("armchair", (0.9, 0.85, 0.85), (0.45,), (0.55, 0.30, 0.30), ("living_room",),
                   shape="seat"),
    ReceptacleSpec("coffee_table", (1.1, 0.6, 0.45), (0.45,), (0.40, 0.28, 0.20), ("living_room",),
                   shape="table", against_wall=False),
    ReceptacleSpec("tv_stand", (1.6, 0.45, 0.5), (0.5,), (0.20, 0.20, 0.22), ("living_room",)),
    ReceptacleSpec("shelf", (1.0, 0.35, 1.6), (0.5, 1.0, 1.5), (0.70, 0.55, 0.40),
                   ("living_room", "bedroom", "hallway", "dining_room"), shape="shelf"),
    ReceptacleSpec("cabinet", (1.0, 0.5, 0.9), (0.9,), (0.60, 0.50, 0.42),
                   ("kitchen", "dining_room", "hallway", "bathroom")),
    ReceptacleSpec("bed", (1.6, 2.0, 0.55), (0.55,), (0.80, 0.78, 0.90), ("bedroom",), shape="bed"),
    ReceptacleSpec("nightstand", (0.45, 0.4, 0.55), (0.55,), (0.55, 0.42, 0.30), ("bedroom",)),
    ReceptacleSpec("desk", (1.2, 0.6, 0.75), (0.75,), (0.68, 0.60, 0.50), ("bedroom", "living_room"),
                   shape="table"),
    ReceptacleSpec("dresser", (1.2, 0.5, 0.85), (0.85,), (0.52, 0.38, 0.26), ("bedroom",)),
    ReceptacleSpec("bathroom_counter", (1.2, 0.55, 0.85), (0.85,), (0.88, 0.86, 0.82),
                   ("bathroom",)),
    ReceptacleSpec("bench", (1.2, 0.4, 0.45), (0.45,), (0.45, 0.35, 0.25), ("hallway",),
                   shape="table"),
)

#: Non-receptacle furniture that fills rooms and blocks rays (not surfaces for objects).
FURNITURE: tuple[ReceptacleSpec, ...] = (
    ReceptacleSpec("tv", (1.2, 0.08, 0.7), (), (0.05, 0.05, 0.06), ("living_room",)),
    ReceptacleSpec("toilet", (0.4, 0.65, 0.8), (), (0.95, 0.95, 0.95), ("bathroom",)),
    ReceptacleSpec("bathtub", (0.75, 1.6, 0.55), (), (0.93, 0.93, 0.96), ("bathroom",)),
    ReceptacleSpec("plant", (0.4, 0.4, 1.1), (), (0.20, 0.50, 0.22),
                   ("living_room", "hallway", "dining_room")),
)

_K, _D, _L, _B = "kitchen", "dining_room", "living_room", "bedroom"

OBJECTS: tuple[ObjectSpec, ...] = (
    # Food: fruit
    ObjectSpec("apple", (0.08, 0.08, 0.08), (0.80, 0.10, 0.10),
               ("kitchen_table", "counter", "dining_table", "kitchen_island"),
               ("food", "fruit", "healthy", "sweet"), "sphere"),
    ObjectSpec("banana", (0.2, 0.05, 0.04), (0.95, 0.85, 0.20),
               ("counter", "kitchen_table", "kitchen_island"), ("food", "fruit", "healthy"), "box"),
    ObjectSpec("orange", (0.08, 0.08, 0.08), (0.98, 0.55, 0.05),
               ("kitchen_table", "counter", "dining_table"), ("food", "fruit", "healthy", "vitamin"),
               "sphere"),
    ObjectSpec("pear", (0.07, 0.07, 0.10), (0.70, 0.80, 0.20), ("counter", "kitchen_table"),
               ("food", "fruit", "healthy"), "sphere"),
    # Food: snacks and sweets
    ObjectSpec("cookie", (0.08, 0.08, 0.02), (0.75, 0.55, 0.30),
               ("counter", "kitchen_table", "coffee_table", "dining_table"),
               ("food", "sweet", "snack"), "cylinder", ("biscuit",)),
    ObjectSpec("candy", (0.06, 0.04, 0.02), (0.95, 0.30, 0.65),
               ("coffee_table", "counter", "desk", "nightstand"), ("food", "sweet", "snack"), "box",
               ("sweets", "lolly")),
    ObjectSpec("chocolate", (0.15, 0.07, 0.015), (0.35, 0.20, 0.10),
               ("coffee_table", "counter", "nightstand", "desk"), ("food", "sweet", "snack"), "box",
               ("chocolate_bar",)),
    ObjectSpec("cake", (0.2, 0.2, 0.1), (0.95, 0.85, 0.75), ("dining_table", "kitchen_table", "counter"),
               ("food", "sweet", "dessert"), "cylinder"),
    ObjectSpec("donut", (0.1, 0.1, 0.04), (0.85, 0.60, 0.45), ("counter", "kitchen_table"),
               ("food", "sweet", "snack"), "cylinder", ("doughnut",)),
    ObjectSpec("chips", (0.18, 0.08, 0.25), (0.95, 0.75, 0.10), ("counter", "coffee_table", "cabinet"),
               ("food", "salty", "snack"), "box", ("crisps",)),
    ObjectSpec("crackers", (0.2, 0.06, 0.15), (0.85, 0.70, 0.40), ("counter", "cabinet", "kitchen_table"),
               ("food", "salty", "snack"), "box"),
    ObjectSpec("bread", (0.25, 0.12, 0.12), (0.80, 0.60, 0.35), ("counter", "kitchen_table", "kitchen_island"),
               ("food", "breakfast"), "box", ("loaf",)),
    ObjectSpec("sandwich", (0.12, 0.12, 0.05), (0.90, 0.80, 0.55), ("kitchen_table", "counter", "dining_table"),
               ("food", "meal"), "box"),
    ObjectSpec("cereal_box", (0.2, 0.07, 0.28), (0.90, 0.40, 0.15), ("counter", "cabinet", "kitchen_table"),
               ("food", "breakfast"), "box", ("cereal",)),
    # Drinks and vessels
    ObjectSpec("soda_can", (0.066, 0.066, 0.12), (0.85, 0.05, 0.10),
               ("counter", "coffee_table", "kitchen_table", "fridge", "desk"),
               ("drink", "cold", "sweet"), "cylinder", ("soda", "pop", "coke", "fizzy_drink")),
    ObjectSpec("water_bottle", (0.07, 0.07, 0.22), (0.55, 0.75, 0.95),
               ("counter", "kitchen_table", "desk", "nightstand", "fridge"), ("drink", "cold"),
               "cylinder", ("water", "bottle_of_water")),
    ObjectSpec("juice_box", (0.07, 0.05, 0.12), (0.95, 0.65, 0.10), ("fridge", "counter", "kitchen_table"),
               ("drink", "sweet", "cold"), "box", ("juice",)),
    ObjectSpec("milk_carton", (0.09, 0.09, 0.24), (0.97, 0.97, 0.97), ("fridge", "counter"),
               ("drink", "breakfast"), "box", ("milk",)),
    ObjectSpec("cup", (0.09, 0.09, 0.1), (0.25, 0.50, 0.80),
               ("counter", "kitchen_table", "dining_table", "desk", "sink"), ("drink", "vessel"),
               "cylinder", ("glass",)),
    ObjectSpec("mug", (0.09, 0.09, 0.1), (0.90, 0.90, 0.85), ("counter", "desk", "coffee_table", "kitchen_table"),
               ("drink", "vessel", "warm"), "cylinder", ("coffee_mug", "tea_cup")),
    ObjectSpec("wine_glass", (0.08, 0.08, 0.2), (0.80, 0.85, 0.90), ("dining_table", "cabinet", "counter"),
               ("vessel",), "cylinder"),
    ObjectSpec("bowl", (0.16, 0.16, 0.07), (0.90, 0.88, 0.80),
               ("kitchen_table", "counter", "dining_table", "sink"), ("vessel", "kitchenware"),
               "cylinder"),
    ObjectSpec("plate", (0.24, 0.24, 0.02), (0.96, 0.96, 0.96), ("dining_table", "kitchen_table", "counter", "sink"),
               ("kitchenware",), "cylinder", ("dish",)),
    # Kitchen tools
    ObjectSpec("knife", (0.25, 0.03, 0.02), (0.70, 0.70, 0.72), ("counter", "kitchen_island", "kitchen_table"),
               ("kitchenware", "cutting", "tool"), "box"),
    ObjectSpec("spoon", (0.17, 0.04, 0.02), (0.75, 0.75, 0.78), ("kitchen_table", "counter", "dining_table"),
               ("kitchenware", "eating"), "box"),
    ObjectSpec("fork", (0.19, 0.03, 0.02), (0.72, 0.72, 0.75), ("kitchen_table", "dining_table", "counter"),
               ("kitchenware", "eating"), "box"),
    ObjectSpec("bottle_opener", (0.12, 0.04, 0.02), (0.50, 0.50, 0.55), ("counter", "kitchen_island", "cabinet"),
               ("kitchenware", "tool", "opening"), "box", ("opener",)),
    ObjectSpec("spatula", (0.3, 0.07, 0.03), (0.15, 0.15, 0.15), ("counter", "kitchen_island"),
               ("kitchenware", "cooking"), "box"),
    ObjectSpec("pan", (0.45, 0.26, 0.06), (0.20, 0.20, 0.22), ("counter", "kitchen_island"),
               ("kitchenware", "cooking"), "cylinder", ("frying_pan",)),
    ObjectSpec("sponge", (0.1, 0.07, 0.03), (0.95, 0.90, 0.25), ("sink", "counter", "bathroom_counter"),
               ("cleaning",), "box"),
    # Reading, work, leisure
    ObjectSpec("book", (0.16, 0.23, 0.03), (0.20, 0.35, 0.60),
               ("shelf", "nightstand", "desk", "coffee_table", "bed"), ("reading", "leisure"), "box",
               ("novel",)),
    ObjectSpec("magazine", (0.21, 0.28, 0.01), (0.85, 0.25, 0.35), ("coffee_table", "nightstand", "couch"),
               ("reading", "leisure"), "box"),
    ObjectSpec("newspaper", (0.3, 0.4, 0.01), (0.85, 0.85, 0.80), ("coffee_table", "dining_table", "kitchen_table"),
               ("reading", "news"), "box", ("paper",)),
    ObjectSpec("laptop", (0.33, 0.23, 0.02), (0.30, 0.30, 0.33), ("desk", "coffee_table", "bed", "dining_table"),
               ("work", "electronics"), "box", ("computer", "notebook_computer")),
    ObjectSpec("phone", (0.075, 0.15, 0.01), (0.10, 0.10, 0.12), ("nightstand", "desk", "coffee_table", "counter"),
               ("electronics", "calling"), "box", ("cellphone", "mobile", "smartphone")),
    ObjectSpec("remote", (0.05, 0.18, 0.02), (0.12, 0.12, 0.12), ("coffee_table", "tv_stand", "couch", "armchair"),
               ("electronics", "tv"), "box", ("remote_control", "tv_remote")),
    ObjectSpec("headphones", (0.18, 0.16, 0.08), (0.15, 0.15, 0.18), ("desk", "nightstand", "shelf"),
               ("electronics", "music"), "box"),
    ObjectSpec("pen", (0.14, 0.012, 0.012), (0.10, 0.20, 0.70), ("desk", "nightstand", "kitchen_table"),
               ("writing", "work"), "box"),
    ObjectSpec("notebook", (0.15, 0.21, 0.015), (0.90, 0.75, 0.30), ("desk", "nightstand", "shelf"),
               ("writing", "work"), "box", ("notepad",)),
    ObjectSpec("glasses", (0.14, 0.05, 0.04), (0.15, 0.12, 0.10), ("nightstand", "desk", "coffee_table"),
               ("reading", "vision"), "box", ("spectacles", "reading_glasses")),
    # Toys and personal items
    ObjectSpec("toy_plane", (0.25, 0.22, 0.08), (0.95, 0.80, 0.10), ("shelf", "bed", "coffee_table", "desk"),
               ("toy", "play"), "box", ("toy_airplane", "airplane_toy")),
    ObjectSpec("toy_car", (0.15, 0.07, 0.06), (0.10, 0.60, 0.20), ("shelf", "coffee_table", "bed"),
               ("toy", "play"), "box"),
    ObjectSpec("teddy_bear", (0.22, 0.18, 0.3), (0.60, 0.40, 0.20), ("bed", "shelf", "couch", "armchair"),
               ("toy", "play", "comfort"), "box", ("teddy", "stuffed_animal")),
    ObjectSpec("ball", (0.2, 0.2, 0.2), (0.90, 0.20, 0.20), ("shelf", "bench", "bed"), ("toy", "play", "sport"),
               "sphere", ("football",)),
    ObjectSpec("backpack", (0.3, 0.18, 0.42), (0.20, 0.30, 0.20), ("chair", "bed", "bench", "couch"),
               ("bag", "school", "travel"), "box", ("rucksack", "school_bag")),
    ObjectSpec("handbag", (0.3, 0.12, 0.22), (0.55, 0.15, 0.15), ("chair", "bench", "dresser", "bed"),
               ("bag", "travel"), "box", ("purse",)),
    ObjectSpec("keys", (0.08, 0.04, 0.02), (0.80, 0.70, 0.30), ("bench", "cabinet", "counter", "nightstand"),
               ("leaving", "travel"), "box", ("house_keys", "car_keys")),
    ObjectSpec("wallet", (0.11, 0.09, 0.02), (0.30, 0.18, 0.10), ("nightstand", "dresser", "bench", "desk"),
               ("leaving", "money"), "box"),
    ObjectSpec("umbrella", (0.08, 0.08, 0.7), (0.10, 0.10, 0.30), ("bench", "cabinet"), ("rain", "leaving"),
               "cylinder"),
    # Comfort, care, cleaning
    ObjectSpec("blanket", (0.4, 0.3, 0.12), (0.70, 0.20, 0.25), ("couch", "bed", "armchair"),
               ("warm", "cold_weather", "comfort"), "box", ("throw", "quilt")),
    ObjectSpec("pillow", (0.45, 0.3, 0.15), (0.92, 0.92, 0.85), ("couch", "bed", "armchair"),
               ("comfort", "sleep"), "box", ("cushion",)),
    ObjectSpec("towel", (0.3, 0.2, 0.06), (0.35, 0.70, 0.80), ("bathroom_counter", "shelf", "bed"),
               ("bath", "drying"), "box"),
    ObjectSpec("toothbrush", (0.19, 0.02, 0.02), (0.20, 0.70, 0.90), ("bathroom_counter", "sink"),
               ("hygiene", "teeth"), "box"),
    ObjectSpec("soap", (0.09, 0.06, 0.03), (0.95, 0.80, 0.85), ("bathroom_counter", "sink"),
               ("hygiene", "washing"), "box"),
    ObjectSpec("medicine_bottle", (0.05, 0.05, 0.1), (0.95, 0.50, 0.10), ("bathroom_counter", "nightstand", "cabinet"),
               ("health", "medicine"), "cylinder", ("pills", "medicine", "painkillers")),
    ObjectSpec("tissue_box", (0.22, 0.12, 0.09), (0.60, 0.80, 0.95), ("nightstand", "coffee_table", "desk"),
               ("health", "sneeze"), "box", ("tissues",)),
    ObjectSpec("vase", (0.14, 0.14, 0.3), (0.30, 0.55, 0.60), ("dining_table", "shelf", "tv_stand", "dresser"),
               ("decoration",), "cylinder"),
    ObjectSpec("candle", (0.07, 0.07, 0.12), (0.95, 0.93, 0.85), ("dining_table", "shelf", "coffee_table"),
               ("decoration", "light"), "cylinder"),
    ObjectSpec("lamp", (0.2, 0.2, 0.4), (0.95, 0.90, 0.70), ("nightstand", "desk"), ("light", "reading"),
               "cylinder"),
)

ROOMS: tuple[RoomSpec, ...] = (
    RoomSpec("kitchen", ("counter", "sink", "fridge"), ("kitchen_table", "kitchen_island", "cabinet", "chair"),
             ("cooking", "washing_dishes", "eating"), (0.78, 0.76, 0.72)),
    RoomSpec("living_room", ("couch", "tv_stand", "tv", "coffee_table"),
             ("armchair", "shelf", "desk", "plant", "chair"), ("watching_tv", "reading", "resting"),
             (0.55, 0.42, 0.30)),
    RoomSpec("bedroom", ("bed", "nightstand"), ("dresser", "desk", "shelf", "chair"),
             ("reading", "resting", "working"), (0.62, 0.52, 0.42)),
    RoomSpec("bathroom", ("bathroom_counter", "toilet"), ("bathtub", "cabinet"), ("washing",),
             (0.85, 0.85, 0.88)),
    RoomSpec("dining_room", ("dining_table", "chair"), ("cabinet", "shelf", "plant"), ("eating", "reading"),
             (0.58, 0.46, 0.34)),
    RoomSpec("hallway", ("bench",), ("shelf", "cabinet", "plant"), ("waiting",), (0.66, 0.60, 0.52)),
)

#: People's pose for each activity: standing, sitting (on a seat receptacle), or working at a counter.
ACTIVITY_POSTURE: dict[str, str] = {
    "cooking": "standing_at_counter",
    "washing_dishes": "standing_at_counter",
    "eating": "sitting",
    "watching_tv": "sitting",
    "reading": "sitting",
    "resting": "sitting",
    "working": "sitting",
    "washing": "standing",
    "waiting": "standing",
}

PERSON_COLOR = (0.85, 0.65, 0.50)

RECEPTACLE_BY_NAME: dict[str, ReceptacleSpec] = {r.name: r for r in RECEPTACLES}
FURNITURE_BY_NAME: dict[str, ReceptacleSpec] = {f.name: f for f in FURNITURE}
OBJECT_BY_NAME: dict[str, ObjectSpec] = {o.name: o for o in OBJECTS}
ROOM_BY_NAME: dict[str, RoomSpec] = {r.name: r for r in ROOMS}

#: The default class vocabulary: index = class id. Generated homes load with these ids, so one
#: id means one class across every home of a batch.
CLASS_NAMES: tuple[str, ...] = (
    (NONE_CLASS, UNLABELED_CLASS)
    + STRUCTURE_CLASSES
    + (PERSON_CLASS,)
    + tuple(r.name for r in RECEPTACLES)
    + tuple(f.name for f in FURNITURE)
    + tuple(o.name for o in OBJECTS)
)
CLASS_ID: dict[str, int] = {name: i for i, name in enumerate(CLASS_NAMES)}


def class_color(name: str) -> tuple[float, float, float]:
    """Albedo of a class (linear RGB); grey for anything the catalogue does not know."""
    if name in OBJECT_BY_NAME:
        return OBJECT_BY_NAME[name].color
    if name in RECEPTACLE_BY_NAME:
        return RECEPTACLE_BY_NAME[name].color
    if name in FURNITURE_BY_NAME:
        return FURNITURE_BY_NAME[name].color
    return {
        PERSON_CLASS: PERSON_COLOR,
        "wall": (0.88, 0.86, 0.80),
        "floor": (0.60, 0.50, 0.40),
        "ceiling": (0.95, 0.95, 0.95),
        "door_frame": (0.50, 0.38, 0.28),
    }.get(name, (0.5, 0.5, 0.5))


def objects_with_tag(tag: str) -> tuple[str, ...]:
    """Object names carrying ``tag`` (e.g. "sweet" -> cookie, candy, chocolate, ...)."""
    return tuple(o.name for o in OBJECTS if tag in o.tags)
