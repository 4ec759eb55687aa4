"""Stage 2: furniture in every room, from the catalogue's room lists and the placement rules.

Per room: the required pieces, then each optional one with probability 0.6 (pieces that come
with a host, ``placement_rules.comes_with_host``, are never drawn on their own); against-wall
pieces first, largest first, then free-standing ones. A piece goes where its rule says
(``placement_rules.Near``: facing, in front of or beside an anchor piece), else against a wall
facing in or free-standing; tables get their chairs right after them, and a loose piece may
follow at the end. Each try is checked on the room's ``RoomGrid``: the doorways stay connected
and every receptacle keeps standing room. A room that cannot hold a required piece fails the
attempt.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import trimesh

from vilabot_warp.scene import meshes
from vilabot_warp.scene.catalog import (
    FURNITURE_BY_NAME,
    RECEPTACLE_BY_NAME,
    ROOM_BY_NAME,
    ObjectSpec,
    ReceptacleSpec,
    RoomSpec,
)
from vilabot_warp.scene.generation.floor_plan import FloorPlan
from vilabot_warp.scene.generation.layout import HomeConfig, PlacedInstance, Room, single_instance
from vilabot_warp.scene.generation.rects import (
    inside,
    local_rect_to_world,
    overlap,
    rotate_xy,
    snap_yaw,
    yaw_facing,
)
from vilabot_warp.scene.generation.room_grid import RoomGrid
from vilabot_warp.scene.placement_rules import (
    CHAIR_GAP_M,
    CHAIR_SLOT_M,
    FURNITURE_RULES,
    TABLE_CHAIR,
    FurnitureRule,
    Near,
    comes_with_host,
    furniture_rule,
)

#: Each optional piece of a room is wanted with this probability.
_OPTIONAL_CHANCE = 0.6
#: Placement tries per piece; a rule's own spot (``Near``) is tried in the first half.
_TRIES = 40
#: Yaw of a piece with its back against wall side 0 north (y max), 1 south, 2 east, 3 west.
_WALL_YAW = (0.0, np.pi, -np.pi / 2, np.pi / 2)
#: The wall side in front of a piece standing against a wall, by its yaw (north <-> south ...).
_FACED_SIDE = {0.0: 1, np.pi: 0, -np.pi / 2: 3, np.pi / 2: 2}
#: Gap (m) between a piece's back and its wall.
_WALL_GAP_M = 0.01
#: Free-standing pieces keep their centre this far (m) inside the walls.
_FREE_MARGIN_M = 0.5
#: "in_front" tries step the gap out by this much (m), over this many steps.
_IN_FRONT_STEP_M, _IN_FRONT_STEPS = 0.1, 4
#: Rectangles in front of a doorway stay clear: this much (m) past each jamb, this deep each way.
_DOOR_ZONE_SIDE_M, _DOOR_ZONE_DEPTH_M = 0.25, 0.95
#: Pieces keep at least this gap (m) between their footprints.
_ITEM_GAP_M = 0.04


@dataclass(frozen=True, eq=False)
class Item:
    """A placed piece of furniture: its room index, (x, y) m, yaw rad, world footprint rectangle,
    and its local mesh (shared with every piece of the same kind)."""

    spec: ReceptacleSpec
    room: int
    x: float
    y: float
    yaw: float
    rect: tuple[float, float, float, float]
    mesh_local: trimesh.Trimesh

    @property
    def is_receptacle(self) -> bool:
        return self.spec.name in RECEPTACLE_BY_NAME


@dataclass(frozen=True, eq=False)
class Furnished:
    """Every room's furniture (room order, then placement order) and each room's ``RoomGrid``
    (index: room index), which the people stage goes on checking against."""

    items: tuple[Item, ...]
    grids: dict[int, RoomGrid]

    def in_room(self, room: int) -> list[tuple[int, Item]]:
        """(item index, item) for the pieces of room ``room``."""
        return [(i, it) for i, it in enumerate(self.items) if it.room == room]


class MeshCache:
    """Local meshes by catalogue name, built once per attempt (a home has many chairs)."""

    def __init__(self):
        self._meshes: dict[str, trimesh.Trimesh] = {}

    def furniture(self, spec: ReceptacleSpec) -> trimesh.Trimesh:
        if spec.name not in self._meshes:
            self._meshes[spec.name] = meshes.furniture_mesh(spec)
        return self._meshes[spec.name]

    def object(self, spec: ObjectSpec) -> trimesh.Trimesh:
        key = "object:" + spec.name
        if key not in self._meshes:
            self._meshes[key] = meshes.object_mesh(spec)
        return self._meshes[key]


def furniture_spec(name: str) -> ReceptacleSpec:
    return RECEPTACLE_BY_NAME.get(name) or FURNITURE_BY_NAME[name]


def chair_count(rule: FurnitureRule, rng: np.random.Generator) -> int:
    """How many chairs a table of ``rule`` gets."""
    # The first generator drew a count from every ranged rule whenever any table got chairs (one
    # dict literal held them all). The homes are seeded draw by draw, so those draws stay, in
    # rule order, and each table uses its own; a fixed count (desk: 1) draws nothing.
    draws = {r.name: int(rng.integers(r.chairs[0], r.chairs[1] + 1))
             for r in FURNITURE_RULES if r.chairs is not None and r.chairs[0] != r.chairs[1]}
    return draws.get(rule.name, rule.chairs[0])


def furnish(plan: FloorPlan, cfg: HomeConfig, rng: np.random.Generator, cache: MeshCache) -> Furnished | None:
    """Furniture for every room of ``plan``, or None when a room cannot hold its required pieces."""
    f = _Furnisher(plan, cfg, rng, cache)
    for room in plan.rooms:
        if not f.furnish_room(room):
            return None
    return Furnished(tuple(f.items), f.grids)


def _kind_numbers(items) -> list[int]:
    """Each item's number among the pieces of its kind in its room (0, 1, ...)."""
    numbers, counts = [], {}
    for it in items:
        k = counts.get((it.room, it.spec.name), 0)
        counts[(it.room, it.spec.name)] = k + 1
        numbers.append(k)
    return numbers


def furniture_prims(plan: FloorPlan, items) -> list[str]:
    """USD prim path of each item: /World/rooms/<room>/<name>_<k>."""
    return [f"/World/rooms/{plan.rooms[it.room].name}/{it.spec.name}_{k}"
            for it, k in zip(items, _kind_numbers(items))]


def furniture_instances(plan: FloorPlan, items, cache: MeshCache, viewpoints=None) -> list[PlacedInstance]:
    """Each item (a receptacle with its ``viewpoints``, item index -> rows, [] when not yet
    known), each followed by what it carries (the TV on its stand)."""
    out = []
    prims = furniture_prims(plan, items)
    for i, (it, k) in enumerate(zip(items, _kind_numbers(items))):
        room, prim = plan.rooms[it.room], prims[i]
        m = meshes.transformed(it.mesh_local, it.x, it.y, it.yaw)
        attrs = {"room": room.name}
        if it.is_receptacle:
            attrs["viewpoints"] = [list(v) for v in (viewpoints or {}).get(i, [])]
        out.append(single_instance(prim, it.spec.name, m, it.spec.color, attrs))
        carried = furniture_rule(it.spec.name).carries
        if carried is not None:
            spec = FURNITURE_BY_NAME[carried]
            # It stands at the back of the host's top (``tv_local_offset`` is that rule).
            lx, ly, lz = meshes.tv_local_offset(it.spec, spec)
            wx, wy = rotate_xy(lx, ly, it.yaw)
            cm = meshes.transformed(cache.furniture(spec), it.x + wx, it.y + wy, it.yaw, lz)
            out.append(single_instance(f"/World/rooms/{room.name}/{carried}_{k}", carried, cm, spec.color,
                                       {"room": room.name}))
    return out


def _in_front_of(anchor: Item, spec: ReceptacleSpec, gap_m: float):
    """Try t -> (x, y, yaw): ``spec`` in front of ``anchor``, facing the same way, ``gap_m``
    apart and then a step further out at each try."""

    def spot(t: int) -> tuple[float, float, float]:
        fx, fy = rotate_xy(0.0, -1.0, anchor.yaw)
        dist = anchor.spec.size[1] / 2 + gap_m + spec.size[1] / 2 + _IN_FRONT_STEP_M * (t % _IN_FRONT_STEPS)
        return (round(anchor.x + fx * dist, 2), round(anchor.y + fy * dist, 2), anchor.yaw)

    return spot


class _Furnisher:
    """Places the pieces of one room after another; ``items`` grows as it goes."""

    def __init__(self, plan: FloorPlan, cfg: HomeConfig, rng: np.random.Generator, cache: MeshCache):
        self.plan, self.cfg, self.rng, self.cache = plan, cfg, rng, cache
        self.items: list[Item] = []
        self.grids: dict[int, RoomGrid] = {}

    def furnish_room(self, room: Room) -> bool:
        """Furnish ``room``; False when a required piece does not fit (the attempt fails)."""
        spec_room = ROOM_BY_NAME[room.kind]
        grid = RoomGrid(room, self.plan.doors_of(room), self.cfg)
        for n in self._wanted(spec_room):
            item = self._place(n, room, grid)
            if item is None:
                if n in spec_room.required:
                    return False
                continue
            self.items.append(item)
            rule = furniture_rule(n)
            if rule.chairs is not None:
                self._chairs_at(item, room, grid, chair_count(rule, self.rng))
        # A required piece that comes with a host (chairs at the dining table) must have come.
        here = [it.spec.name for it in self.items if it.room == room.index]
        present = set(here) | {furniture_rule(n).carries for n in here}
        if not set(spec_room.required) <= present:
            return False
        for n in spec_room.optional:  # a loose piece (a chair) now and then
            chance = furniture_rule(n).loose_chance
            if chance is not None and self.rng.random() < chance:
                item = self._place(n, room, grid)
                if item is not None:
                    self.items.append(item)
        self.grids[room.index] = grid
        return True

    def _wanted(self, spec_room: RoomSpec) -> list[str]:
        """The room's pieces in placing order: against-wall ones (largest first), then the rest."""
        wanted = [n for n in spec_room.required if not comes_with_host(n)]
        for n in spec_room.optional:
            if not comes_with_host(n) and self.rng.random() < _OPTIONAL_CHANCE:
                wanted.append(n)

        def size_key(n):
            s = furniture_spec(n).size
            return -s[0] * s[1]

        wall_items = sorted([n for n in wanted if furniture_spec(n).against_wall], key=size_key)
        return wall_items + [n for n in wanted if n not in wall_items]

    def _place(self, name: str, room: Room, grid: RoomGrid) -> Item | None:
        """One piece where its rule says, else its usual way (against a wall or free-standing)."""
        spec = furniture_spec(name)
        near = furniture_rule(name).near
        anchor = None
        if near is not None:
            anchor = next((it for it in self.items if it.room == room.index and it.spec.name == near.anchor), None)
        if anchor is not None and near.how == "beside":
            item = self._beside(spec, anchor, near, room, grid)
            if item is not None:
                return item
        if spec.against_wall:
            sides = [_FACED_SIDE[anchor.yaw]] if anchor is not None and near.how == "faces" else None
            return self._against_wall(spec, room, grid, sides=sides)
        in_front = anchor is not None and near.how == "in_front"
        return self._free_standing(spec, room, grid, near=_in_front_of(anchor, spec, near.gap_m) if in_front else None)

    def _door_zones(self, room: Room) -> list[tuple]:
        """Rectangles in front of each doorway that furniture must leave clear."""
        zones = []
        for d in self.plan.doors_of(room):
            cx, cy = d.center
            hw = d.width / 2 + _DOOR_ZONE_SIDE_M
            dz = _DOOR_ZONE_DEPTH_M
            if d.horizontal:
                zones.append((cx - hw, cy - dz, cx + hw, cy + dz))
            else:
                zones.append((cx - dz, cy - hw, cx + dz, cy + hw))
        return zones

    def _try_item(self, spec, room: Room, grid: RoomGrid, x, y, yaw) -> Item | None:
        """The piece at (x, y, yaw) if it fits the room and keeps it usable, else None."""
        mesh = self.cache.furniture(spec)
        lo, hi = mesh.bounds[0, :2], mesh.bounds[1, :2]
        rect = local_rect_to_world(lo, hi, x, y, yaw)
        ilo, ihi = room.interior()
        if not inside(rect, (ilo[0], ilo[1], ihi[0], ihi[1])):
            return None
        if any(overlap(rect, z) for z in self._door_zones(room)):
            return None
        here = [it for it in self.items if it.room == room.index]
        if any(overlap(rect, it.rect, gap=_ITEM_GAP_M) for it in here):
            return None
        item = Item(spec, room.index, float(x), float(y), float(yaw), rect, mesh)
        obstacles = [it.rect for it in here] + [rect]
        receptacles = [it.rect for it in here + [item] if it.is_receptacle]
        if not grid.ok(obstacles, receptacles, []):
            return None
        return item

    def _against_wall(self, spec, room: Room, grid: RoomGrid, sides=None) -> Item | None:
        """Back against a wall, front facing in: ``sides`` first (half the tries), then any."""
        mesh = self.cache.furniture(spec)
        (lx0, _ly0), (lx1, ly1) = mesh.bounds[0, :2], mesh.bounds[1, :2]
        ilo, ihi = room.interior()
        rng, gap = self.rng, _WALL_GAP_M
        for t in range(_TRIES):
            side = int(sides[t % len(sides)]) if sides is not None and t < _TRIES // 2 else int(rng.integers(4))
            yaw = _WALL_YAW[side]
            # Ranges of the item's centre that keep its rotated footprint inside the room, with
            # its back (local +y) against the chosen wall.
            if side == 0:
                lo_, hi_, fixed = ilo[0] - lx0, ihi[0] - lx1, ihi[1] - gap - ly1
            elif side == 1:
                lo_, hi_, fixed = ilo[0] + lx1, ihi[0] + lx0, ilo[1] + gap + ly1
            elif side == 2:
                lo_, hi_, fixed = ilo[1] + lx1, ihi[1] + lx0, ihi[0] - gap - ly1
            else:
                lo_, hi_, fixed = ilo[1] - lx0, ihi[1] - lx1, ilo[0] + gap + ly1
            if hi_ < lo_:
                continue
            along = float(np.round(rng.uniform(lo_, hi_), 2))
            x, y = (along, fixed) if side in (0, 1) else (fixed, along)
            x, y = round(float(x), 4), round(float(y), 4)
            item = self._try_item(spec, room, grid, x, y, yaw)
            if item is not None:
                return item
        return None

    def _free_standing(self, spec, room: Room, grid: RoomGrid, near=None) -> Item | None:
        """Anywhere in the room at 0 or 90 degrees; ``near(t)`` gives the first half's tries."""
        ilo, ihi = room.interior()
        rng, m = self.rng, _FREE_MARGIN_M
        for t in range(_TRIES):
            if near is not None and t < _TRIES // 2:
                x, y, yaw = near(t)
            else:
                yaw = float(rng.choice([0.0, np.pi / 2]))
                x = float(np.round(rng.uniform(ilo[0] + m, ihi[0] - m), 2))
                y = float(np.round(rng.uniform(ilo[1] + m, ihi[1] - m), 2))
            item = self._try_item(spec, room, grid, x, y, yaw)
            if item is not None:
                return item
        return None

    def _beside(self, spec, anchor: Item, near: Near, room: Room, grid: RoomGrid) -> Item | None:
        """Beside the anchor's head end (its back, local +y), backs flush, either side first."""
        bl, bh = anchor.mesh_local.bounds[:, :2]
        nl, nh = self.cache.furniture(spec).bounds[:, :2]
        for sx in self.rng.permutation(2):
            lx = (bh[0] + near.gap_m - nl[0]) if sx else (bl[0] - near.gap_m - nh[0])
            wx, wy = rotate_xy(lx, bh[1] - nh[1], anchor.yaw)
            item = self._try_item(spec, room, grid, round(anchor.x + wx, 4), round(anchor.y + wy, 4), anchor.yaw)
            if item is not None:
                return item
        return None

    def _chairs_at(self, table: Item, room: Room, grid: RoomGrid, count: int) -> None:
        """Up to ``count`` chairs in slots along the free sides of ``table``, facing it."""
        spec = RECEPTACLE_BY_NAME[TABLE_CHAIR]
        cd, gap = spec.size[1], CHAIR_GAP_M
        x0, y0, x1, y1 = table.rect
        slots = []
        for nx, ny in ((0, -1), (0, 1), (-1, 0), (1, 0)):
            length = (x1 - x0) if ny else (y1 - y0)
            k = max(1, int(length // CHAIR_SLOT_M))
            for j in range(k):
                s = (j + 0.5) / k
                if ny:
                    x = x0 + s * (x1 - x0)
                    y = (y0 - gap - cd / 2) if ny < 0 else (y1 + gap + cd / 2)
                else:
                    y = y0 + s * (y1 - y0)
                    x = (x0 - gap - cd / 2) if nx < 0 else (x1 + gap + cd / 2)
                slots.append((round(x, 3), round(y, 3), snap_yaw(yaw_facing((-nx, -ny)))))
        placed = 0
        for k in self.rng.permutation(len(slots)):
            if placed >= count:
                break
            x, y, yaw = slots[k]
            item = self._try_item(spec, room, grid, x, y, yaw)
            if item is not None:
                self.items.append(item)
                placed += 1
