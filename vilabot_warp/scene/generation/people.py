"""Stage 3: people (1-3) at activity spots that fit their room, and alternative human anchors.

Every activity a room's kind lists (``catalog.RoomSpec.activities``) gives spots by its posture
(``catalog.ACTIVITY_POSTURE``) and its rule (``placement_rules.ACTIVITY_RULES``): on a seat it
may use (facing the TV to watch it), in front of a counter it may use, or standing before the
room's first receptacles and in its middle. Spots are drawn with kitchens and living rooms
weighted up, one person per room first; a person is kept when their body stays out of the
furniture and the room stays usable (``RoomGrid``). Other standing spots become alternative
anchors a person may walk to.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from vilabot_warp.scene import catalog, meshes
from vilabot_warp.scene.catalog import ACTIVITY_POSTURE, PERSON_CLASS, ROOM_BY_NAME
from vilabot_warp.scene.generation.floor_plan import FloorPlan
from vilabot_warp.scene.generation.furnishing import Furnished, Item
from vilabot_warp.scene.generation.layout import HomeConfig, HumanAnchor, PlacedInstance, Room, part_of
from vilabot_warp.scene.generation.rects import inside, overlap, point_in, rotate_xy, wrap_angle
from vilabot_warp.scene.placement_rules import (
    ACTIVITY_RULE_BY_NAME,
    PEOPLE_ROOM_WEIGHT,
    SEATS,
    ActivityRule,
)

#: A seated person's hips sit this far (m) behind the seat's front edge, and at least this far
#: in front of its back.
_HIPS_BEHIND_FRONT_M, _HIPS_BEFORE_BACK_M = 0.40, 0.12
#: A seat wider than this (m) seats two.
_TWO_SEATER_M = 1.5
#: A standing person stands this far (m) in front of a receptacle, at the room's first so many.
_STAND_OFF_M, _STANDING_TARGETS = 0.45, 2
#: People keep this gap (m) between their whole bodies; alternatives are this far (m) apart.
_PERSON_GAP_M, _ANCHOR_SPACING_M = 0.1, 1.0


@dataclass(frozen=True, eq=False)
class Person:
    """A placed person: their spot, world-frame body parts (name, mesh), the rectangle they block
    on the floor (a seated person's lower legs; all of a standing one), the rectangle their whole
    body spans (arms over a counter included), and the seat they sit on (item index) or None."""

    spot: HumanAnchor
    parts: tuple
    foot_rect: tuple
    full_rect: tuple
    seat: int | None = None


@dataclass(frozen=True, eq=False)
class People:
    """The placed people and the alternative (standing) anchors, not yet checked for reach."""

    persons: tuple[Person, ...]
    alternatives: tuple[HumanAnchor, ...]

    @property
    def occupied(self) -> frozenset[int]:
        """Item indices of the seats someone sits on (nothing is put there)."""
        return frozenset(p.seat for p in self.persons if p.seat is not None)


def place_people(plan: FloorPlan, furnished: Furnished, cfg: HomeConfig,
                 rng: np.random.Generator) -> People | None:
    """1-3 people at activity spots, or None when nobody fits."""
    spots = activity_spots(plan.rooms, furnished.items)
    if not spots:
        return None
    want = int(rng.integers(cfg.min_people, cfg.max_people + 1))
    weight = np.array([PEOPLE_ROOM_WEIGHT.get(plan.rooms[s.room].kind, 1.0) for s in spots])
    order = rng.choice(len(spots), size=len(spots), replace=False, p=weight / weight.sum())
    persons: list[Person] = []
    used_rooms: set[int] = set()
    for pass_ in (0, 1):  # one person per room first
        for k in order:
            if len(persons) >= want:
                break
            spot = spots[k]
            if pass_ == 0 and spot.room in used_rooms:
                continue
            if any(p.spot == spot for p in persons):
                continue
            person = _person_fits(spot, plan, furnished, persons)
            if person is None:
                continue
            persons.append(person)
            used_rooms.add(spot.room)
    if not persons:
        return None
    return People(tuple(persons), _alternatives(spots, persons, cfg, rng))


def activity_spots(rooms, items) -> list[HumanAnchor]:
    """Every spot (in every room) where a person could do one of the room's activities."""
    spots = []
    for room in rooms:
        here = [it for it in items if it.room == room.index]
        for activity in ROOM_BY_NAME[room.kind].activities:
            rule, posture = ACTIVITY_RULE_BY_NAME[activity], ACTIVITY_POSTURE[activity]
            if room.kind in rule.not_in:
                continue
            if posture == "sitting":
                spots += _seat_spots(rule, room, here)
            elif posture == "standing_at_counter":
                spots += _counter_spots(rule, room, here)
            else:
                spots += _standing_spots(rule, room, here)
    return spots


def _seat_spots(rule: ActivityRule, room: Room, here: list[Item]) -> list[HumanAnchor]:
    spots = []
    for it in here:
        if it.spec.name not in rule.at:
            continue
        if rule.facing is not None and not _faces(it, here, rule.facing):
            continue
        surf = meshes.surfaces(it.spec)[0]
        n_spots = 2 if it.spec.size[0] > _TWO_SEATER_M else 1
        for j in range(n_spots):
            lx = surf.lo[0] + (j + 0.5) / n_spots * (surf.hi[0] - surf.lo[0])
            # Hips 0.4 m behind the seat's front edge, the back clear of the torso.
            ly = min(surf.lo[1] + _HIPS_BEHIND_FRONT_M, surf.hi[1] - _HIPS_BEFORE_BACK_M)
            wx, wy = rotate_xy(lx, ly, it.yaw)
            spots.append(HumanAnchor(round(it.x + wx, 3), round(it.y + wy, 3), wrap_angle(it.yaw - np.pi / 2),
                                     room.index, rule.activity, "sitting", surf.z))
    return spots


def _counter_spots(rule: ActivityRule, room: Room, here: list[Item]) -> list[HumanAnchor]:
    spots = []
    for it in here:
        if it.spec.name not in rule.at:
            continue
        ly = it.mesh_local.bounds[0, 1] - meshes.COUNTER_STAND_OFF_M
        wx, wy = rotate_xy(0.0, ly, it.yaw)
        spots.append(HumanAnchor(round(it.x + wx, 3), round(it.y + wy, 3), wrap_angle(it.yaw + np.pi / 2),
                                 room.index, rule.activity, "standing_at_counter"))
    return spots


def _standing_spots(rule: ActivityRule, room: Room, here: list[Item]) -> list[HumanAnchor]:
    """In front of the room's first receptacles, and in its middle."""
    spots = []
    for it in [it for it in here if it.is_receptacle][:_STANDING_TARGETS]:
        ly = it.mesh_local.bounds[0, 1] - _STAND_OFF_M
        wx, wy = rotate_xy(0.0, ly, it.yaw)
        spots.append(HumanAnchor(round(it.x + wx, 3), round(it.y + wy, 3), wrap_angle(it.yaw + np.pi / 2),
                                 room.index, rule.activity, "standing"))
    cx, cy = (room.lo[0] + room.hi[0]) / 2, (room.lo[1] + room.hi[1]) / 2
    spots.append(HumanAnchor(round(cx, 3), round(cy, 3), 0.0, room.index, rule.activity, "standing"))
    return spots


def _faces(seat: Item, here: list[Item], target: str) -> bool:
    """Does the seat face a piece named ``target`` in its room (within about 70 degrees)?"""
    fx, fy = rotate_xy(0.0, -1.0, seat.yaw)  # the seat's front direction
    for it in here:
        if it.spec.name == target:
            dx, dy = it.x - seat.x, it.y - seat.y
            if (fx * dx + fy * dy) > 0.35 * np.hypot(dx, dy):
                return True
    return False


def _person_fits(spot: HumanAnchor, plan: FloorPlan, furnished: Furnished, persons: list[Person]) -> Person | None:
    """The person at ``spot`` if they fit and keep the room connected, else None."""
    parts = meshes.person_parts(spot.posture, spot.seat_height)
    world = [(n, meshes.transformed(m, spot.x, spot.y, spot.yaw)) for n, m in parts]

    def rect_of(names_ok) -> tuple:
        v = np.concatenate([m.vertices for n, m in world if names_ok(n)])
        return (float(v[:, 0].min()), float(v[:, 1].min()), float(v[:, 0].max()), float(v[:, 1].max()))

    full = rect_of(lambda n: True)
    # Arms may reach over a counter or a table; the body itself may not enter furniture.
    body = rect_of(lambda n: "arm" not in n and "hand" not in n)
    room = plan.rooms[spot.room]
    ilo, ihi = room.interior()
    if not inside(full, (ilo[0], ilo[1], ihi[0], ihi[1])):
        return None
    here = furnished.in_room(room.index)
    sitting = spot.posture == "sitting"
    seat = None
    for i, it in here:
        if not overlap(body, it.rect):
            continue
        if sitting and it.spec.name in SEATS and point_in(spot.x, spot.y, it.rect):
            seat = i
            continue
        # Legs of a seated person may go under a table; nothing else may intersect.
        if sitting and it.spec.shape == "table":
            continue
        return None
    if any(overlap(full, p.full_rect, gap=_PERSON_GAP_M) for p in persons):
        return None
    if sitting and (seat is None or any(p.seat == seat for p in persons)):
        return None
    # What stands on the floor (a seated person's lower legs) is the footprint.
    foot = rect_of(lambda n: "lower_leg" in n or "foot" in n) if sitting else body
    others = [p for p in persons if p.spot.room == room.index]
    obstacles = [it.rect for _, it in here] + [p.foot_rect for p in others] + [foot]
    receptacles = [it.rect for _, it in here if it.is_receptacle]
    people = [(p.spot.x, p.spot.y) for p in others] + [(spot.x, spot.y)]
    if not furnished.grids[room.index].ok(obstacles, receptacles, people):
        return None
    return Person(spot, tuple(world), foot, full, seat)


def _alternatives(spots, persons, cfg: HomeConfig, rng: np.random.Generator) -> tuple[HumanAnchor, ...]:
    """Standing spots a person can walk to, spread out, in random order."""
    taken = [p.spot for p in persons]
    alts: list[HumanAnchor] = []
    standing = [s for s in spots if s.posture != "sitting"]
    for k in rng.permutation(len(standing)):
        s = standing[k]
        if len(alts) >= cfg.num_alternative_anchors:
            break
        if s in taken or any(np.hypot(s.x - a.x, s.y - a.y) < _ANCHOR_SPACING_M for a in alts + taken):
            continue
        alts.append(s)
    return tuple(alts)


def people_instances(plan: FloorPlan, persons, rng: np.random.Generator) -> list[PlacedInstance]:
    """Each person as a grouped instance; skin, shirt and trousers coloured (random clothes)."""
    out = []
    for k, person in enumerate(persons):
        spot = person.spot
        shirt = tuple(float(c) for c in np.round(rng.uniform(0.1, 0.9, 3), 3))
        trousers = tuple(float(c) for c in np.round(rng.uniform(0.1, 0.5, 3), 3))
        parts = []
        for name, m in person.parts:
            color = catalog.PERSON_COLOR if name in ("head", "neck") or name.endswith("hand") else \
                trousers if ("leg" in name or "foot" in name) else shirt
            parts.append(part_of(name, m, color))
        attrs = {"activity": spot.activity, "posture": spot.posture, "room": plan.rooms[spot.room].name}
        out.append(PlacedInstance(f"/World/people/person_{k}", PERSON_CLASS, tuple(parts), attrs, grouped=True))
    return out
