"""Stage 1: the floor plan (rectangular rooms and the walls between them) and the doorways.

Rooms: 4-8 kinds (``placement_rules.BASE_ROOMS`` plus extras) with target areas; a slicing plan
splits the house across its longer side in proportion to the areas of two groups of kinds,
recursively, backtracking until every room is at least its kind's minimum width.

Doorways: a random spanning tree over rooms sharing enough wall (so every room is reachable),
plus a few extra doors between public rooms (not ``placement_rules.PRIVATE_ROOMS``).
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass

import numpy as np

from vilabot_warp.scene import meshes
from vilabot_warp.scene.generation.layout import Door, HomeConfig, Room
from vilabot_warp.scene.placement_rules import (
    BASE_ROOMS,
    EXTRA_ROOMS,
    MIN_SIDE_M,
    PRIVATE_ROOMS,
    TARGET_AREA_M2,
)

#: Doors keep this much wall (m) to either end of the wall the rooms share.
_DOOR_MARGIN_M = 0.35
#: The splits tried for a group, as factors on its area share: the target first.
_STRETCHES = (1.0, 0.85, 1.15, 0.7, 1.3)
#: A room's long side is at most this many times its short side.
_MAX_ASPECT = 2.6

Segment = tuple[tuple[float, float], tuple[float, float]]


@dataclass(frozen=True)
class FloorPlan:
    """Rooms (index order = the USD room index), wall centrelines, and doorways between rooms."""

    rooms: tuple[Room, ...]
    walls: tuple[Segment, ...]
    doors: tuple[Door, ...] = ()

    def doors_of(self, room: Room) -> list[Door]:
        return [d for d in self.doors if room.index in (d.a, d.b)]


def plan_floor(cfg: HomeConfig, rng: np.random.Generator) -> FloorPlan | None:
    """Rooms and doorways, or None when this draw does not fit (the caller tries afresh)."""
    plan = _plan_rooms(cfg, rng)
    if plan is None:
        return None
    doors = _plan_doors(plan.rooms, cfg, rng)
    if doors is None:
        return None
    return FloorPlan(plan.rooms, plan.walls, doors)


def _plan_rooms(cfg: HomeConfig, rng: np.random.Generator) -> FloorPlan | None:
    n = int(rng.integers(cfg.min_rooms, cfg.max_rooms + 1))
    kinds = list(BASE_ROOMS)
    kinds += [str(k) for k in rng.choice(np.array(EXTRA_ROOMS), size=n - len(BASE_ROOMS), replace=False)]
    kinds = [kinds[i] for i in rng.permutation(n)]
    areas = [TARGET_AREA_M2[k] * rng.uniform(0.85, 1.2) for k in kinds]
    total = sum(areas)
    aspect = rng.uniform(1.0, 1.5)
    width = round(float(np.sqrt(total * aspect)), 1)
    depth = round(float(total / width), 1)
    min_side = [MIN_SIDE_M.get(k, cfg.min_room_side_m) for k in kinds]
    sliced = _slice((0.0, 0.0, width, depth), list(range(n)), areas, min_side)
    if sliced is None:
        return None
    leaves, splits = sliced
    rooms, counts = [], {}
    # Room indices in a fixed spatial order (by y then x of the lower-left corner).
    for i, (r, g) in enumerate(sorted(leaves, key=lambda e: (e[0][1], e[0][0]))):
        kind = kinds[g]
        k = counts.get(kind, 0)
        counts[kind] = k + 1
        rooms.append(Room(i, f"{kind}_{k}", kind, (r[0], r[1]), (r[2], r[3])))
    h = meshes.WALL_THICKNESS_M / 2
    outer = [((-h, 0.0), (width + h, 0.0)), ((-h, depth), (width + h, depth)),
             ((0.0, 0.0), (0.0, depth)), ((width, 0.0), (width, depth))]
    return FloorPlan(tuple(rooms), tuple(outer + splits))


def _slice(rect, group: list[int], areas, min_side) -> tuple[list, list] | None:
    """(leaves [(rect, room)], split segments) for the rooms ``group`` in ``rect``, or None.

    Each way of splitting the group in two is tried, the most balanced first, each across the
    longer side first; the first that lets both halves be sliced in turn wins (backtracking).
    """
    x0, y0, x1, y1 = rect
    w, d = x1 - x0, y1 - y0
    if len(group) == 1:
        ok = min(w, d) >= min_side[group[0]] and max(w, d) / min(w, d) <= _MAX_ASPECT
        return ([(rect, group[0])], []) if ok else None
    tries = []
    for k in range(1, len(group)):
        a = sum(areas[i] for i in group[:k]) / sum(areas[i] for i in group)
        tries.append((abs(a - 0.5), k, a))
    for _, k, a in sorted(tries):
        ga, gb = group[:k], group[k:]
        side_a, side_b = min(min_side[i] for i in ga), min(min_side[i] for i in gb)
        for along_x, stretch in itertools.product(((w >= d), (w < d)), _STRETCHES):
            length = w if along_x else d
            base = x0 if along_x else y0
            # Rooms may end up a little off their target areas rather than not fit.
            s = round(base + min(0.9, a * stretch) * length, 1)
            if s - base < side_a or base + length - s < side_b:
                continue
            if along_x:
                ra, rb, seg = (x0, y0, s, y1), (s, y0, x1, y1), ((s, y0), (s, y1))
            else:
                ra, rb, seg = (x0, y0, x1, s), (x0, s, x1, y1), ((x0, s), (x1, s))
            left = _slice(ra, ga, areas, min_side)
            right = _slice(rb, gb, areas, min_side) if left is not None else None
            if right is not None:
                return left[0] + right[0], [seg] + left[1] + right[1]
    return None


def _door_candidates(rooms, cfg: HomeConfig) -> list[tuple]:
    """(room a, room b, axis, wall line, lo, hi) for each pair sharing wall enough for a door;
    axis 0: the shared wall is the vertical line x = const."""
    candidates = []
    for a in rooms:
        for b in rooms:
            if b.index <= a.index:
                continue
            for axis in (0, 1):
                o = 1 - axis
                for sa, sb in ((a.hi, b.lo), (b.hi, a.lo)):
                    if abs(sa[axis] - sb[axis]) < 1e-6:
                        lo = max(a.lo[o], b.lo[o])
                        hi = min(a.hi[o], b.hi[o])
                        if hi - lo >= cfg.door_width_m + 2 * _DOOR_MARGIN_M:
                            candidates.append((a.index, b.index, axis, sa[axis], lo, hi))
    return candidates


def _plan_doors(rooms, cfg: HomeConfig, rng: np.random.Generator) -> tuple[Door, ...] | None:
    candidates = _door_candidates(rooms, cfg)
    order = rng.permutation(len(candidates))
    parent = list(range(len(rooms)))

    def find(i):
        while parent[i] != i:
            parent[i] = parent[parent[i]]
            i = parent[i]
        return i

    chosen = []
    for k in order:
        a, b = candidates[k][:2]
        ra, rb = find(a), find(b)
        if ra != rb:
            parent[ra] = rb
            chosen.append(candidates[k])
        elif (rooms[a].kind not in PRIVATE_ROOMS and rooms[b].kind not in PRIVATE_ROOMS
              and rng.random() < 0.3):
            chosen.append(candidates[k])
    if len({find(i) for i in range(len(rooms))}) != 1:
        return None
    w, m = cfg.door_width_m, _DOOR_MARGIN_M
    doors = []
    for a, b, axis, line, lo, hi in sorted(chosen):
        c = round(float(rng.uniform(lo + m + w / 2, hi - m - w / 2)), 2)
        center = (line, c) if axis == 0 else (c, line)
        doors.append(Door(a, b, center, horizontal=(axis == 1), width=w))
    return tuple(doors)
