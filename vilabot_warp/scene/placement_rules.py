"""Placement rules: where rooms, furniture and people go. Catalogue data the generator reads.

``catalog`` says what exists (sizes, colours, which room kinds list which furniture); this module
says how the generator arranges it. The stages in ``scene.generation`` read these tables with
generic code and never branch on a furniture or room name, so a new relation ("a lamp beside the
armchair") is a row here, not a new ``if``.

Changing a row changes the homes: every home is seeded draw by draw, and a rule decides which
draws are made (``scenes_usd/homes`` must then be regenerated with ``vilabot scenes samples``).
"""

from __future__ import annotations

from dataclasses import dataclass

# --- Floor plan ---------------------------------------------------------------------------------

#: Every home has these room kinds, in this order before shuffling.
BASE_ROOMS: tuple[str, ...] = ("living_room", "kitchen", "bedroom", "bathroom")
#: Extra kinds a bigger home draws from (without replacement; two bedrooms are possible).
EXTRA_ROOMS: tuple[str, ...] = ("dining_room", "hallway", "bedroom", "bedroom", "bathroom")
#: Room kinds by the floor area they usually get (m^2).
TARGET_AREA_M2: dict[str, float] = {"living_room": 24.0, "kitchen": 16.0, "dining_room": 15.0,
                                    "bedroom": 14.0, "hallway": 8.0, "bathroom": 7.5}
#: Smallest side of a room of this kind (m); others use ``HomeConfig.min_room_side_m``.
MIN_SIDE_M: dict[str, float] = {"bathroom": 2.4, "hallway": 2.2}
#: Rooms that get only the doors the spanning tree needs (no extra door to a bedroom).
PRIVATE_ROOMS: frozenset[str] = frozenset({"bathroom", "bedroom"})
#: Where the robot starts: the roomiest free spot of the first of these kinds the home has.
START_ROOMS: tuple[str, ...] = ("hallway", "living_room")

# --- Furniture ----------------------------------------------------------------------------------


@dataclass(frozen=True)
class Near:
    """Place a piece relative to the first ``anchor`` already in its room.

    ``how``:
        "faces": against the wall in front of the anchor, so the two face each other (the TV
            stand opposite the couch); tried for the first half of the tries.
        "in_front": free-standing in front of the anchor, same yaw, ``gap_m`` between them (the
            coffee table before the couch); tried for the first half of the tries.
        "beside": beside the anchor's head end, backs flush, ``gap_m`` apart (a nightstand by
            the bed), either side; then the piece's usual way.
    Without the anchor in the room the piece is placed its usual way (``against_wall`` or not).
    """

    anchor: str
    how: str
    gap_m: float = 0.0


@dataclass(frozen=True)
class FurnitureRule:
    """How one piece of furniture is placed, beyond its catalogue ``against_wall``.

    Attributes:
        name: the catalogue name (a receptacle or other furniture).
        near: placed relative to another piece (``Near``), or None.
        chairs: (fewest, most) chairs set at its free sides, facing it; None for none.
        carries: a piece standing on top of it (the TV on its stand); written with it, never
            placed on its own.
        loose_chance: where its room lists it as optional, the chance that one more stands
            free in the room after everything else (a loose chair).
    """

    name: str
    near: Near | None = None
    chairs: tuple[int, int] | None = None
    carries: str | None = None
    loose_chance: float | None = None


#: The piece set at tables (``FurnitureRule.chairs``): it comes with its table, not on its own.
TABLE_CHAIR = "chair"
#: Chairs keep this gap to the table's edge (m) and get one slot per this much edge (m).
CHAIR_GAP_M = 0.06
CHAIR_SLOT_M = 0.65

#: The rule table. Its order is the order of the chair-count draws
#: (``generation.furnishing.chair_count``), so reordering it changes the homes.
FURNITURE_RULES: tuple[FurnitureRule, ...] = (
    FurnitureRule("dining_table", chairs=(2, 6)),
    FurnitureRule("kitchen_table", chairs=(1, 3)),
    FurnitureRule("desk", chairs=(1, 1)),
    FurnitureRule("tv_stand", near=Near("couch", "faces"), carries="tv"),
    FurnitureRule("coffee_table", near=Near("couch", "in_front", gap_m=0.45)),
    FurnitureRule("nightstand", near=Near("bed", "beside", gap_m=0.05)),
    FurnitureRule("chair", loose_chance=0.3),
)
FURNITURE_RULE_BY_NAME: dict[str, FurnitureRule] = {r.name: r for r in FURNITURE_RULES}
_NO_RULE = FurnitureRule("")


def furniture_rule(name: str) -> FurnitureRule:
    """The rule for ``name`` (an empty rule, "place it its usual way", for most pieces)."""
    return FURNITURE_RULE_BY_NAME.get(name, _NO_RULE)


def comes_with_host(name: str) -> bool:
    """Is ``name`` placed only with another piece (a TV on its stand, chairs at a table)?"""
    return name == TABLE_CHAIR or any(r.carries == name for r in FURNITURE_RULES)


# --- People -------------------------------------------------------------------------------------

#: Seats a person may sit on (the catalogue's ``shape == "seat"`` pieces).
SEATS: tuple[str, ...] = ("couch", "armchair", "chair")


@dataclass(frozen=True)
class ActivityRule:
    """Where an activity happens (its posture is ``catalog.ACTIVITY_POSTURE``).

    Attributes:
        activity: the catalogue activity.
        at: furniture it is done at: a seat (sitting) or a counter (standing at a counter);
            () for standing, which happens in front of the room's first receptacles and in its
            middle.
        facing: the seat must face a piece of this name in the room (within about 70 degrees).
        not_in: room kinds where it does not happen (no meals on the living-room couch).
    """

    activity: str
    at: tuple[str, ...] = ()
    facing: str | None = None
    not_in: tuple[str, ...] = ()


ACTIVITY_RULES: tuple[ActivityRule, ...] = (
    ActivityRule("cooking", at=("counter", "kitchen_island", "bathroom_counter")),
    ActivityRule("washing_dishes", at=("sink",)),
    ActivityRule("eating", at=SEATS, not_in=("living_room",)),
    ActivityRule("watching_tv", at=("couch", "armchair"), facing="tv_stand"),
    ActivityRule("reading", at=SEATS),
    ActivityRule("resting", at=SEATS),
    ActivityRule("working", at=SEATS),
    ActivityRule("washing"),
    ActivityRule("waiting"),
)
ACTIVITY_RULE_BY_NAME: dict[str, ActivityRule] = {r.activity: r for r in ACTIVITY_RULES}
#: People are this many times likelier to be in these rooms (kitchens and TV lounges, as in the
#: paper's scenes) than in any other.
PEOPLE_ROOM_WEIGHT: dict[str, float] = {"kitchen": 3.0, "living_room": 3.0}
