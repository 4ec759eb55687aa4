"""Procedural homes: floor plan, doorways, furniture, objects on surfaces, people, viewpoints.

``generate_layout(name, seed)`` builds a ``HomeLayout`` (every instance with its meshes and
metadata, what the USD writer writes); ``generate_home`` returns its ``SceneGeometry``, the same
thing loading the written ``.usda`` gives. Every random choice comes from
``conventions.rng_for(seed, name, attempt)``: the same (name, seed) gives the same home, bit for
bit, in any process.

How a home is made:
1. Floor plan: 4-8 room kinds (always a kitchen and a living room) with target areas; a slicing
   plan splits the house across its longer side in proportion to the areas of two groups of
   kinds, recursively, backtracking until every room is at least its kind's minimum width.
2. Doorways: a random spanning tree over rooms sharing enough wall (so every room is reachable),
   plus a few extra doors between public rooms; walls are cut with manifold3d.
3. Furniture per room from the catalogue (required, then optional), against walls facing in or
   free-standing; chairs around tables and at desks, nightstands beside beds, the TV stand facing
   the couch with a TV on it. Each placement is checked on a room-local footprint grid: the
   doorways stay connected and every receptacle keeps floor where the robot can stand 0.4-0.9 m
   from it.
4. People (1-3) at activity spots that fit their room (``catalog.ACTIVITY_POSTURE``): sitting on
   a seat (facing the TV to watch it), standing at a counter, standing; other standing spots
   become alternative human anchors.
5. The free-space grid is built from the triangles (``free_space.build_free_space``); the robot
   start region is the roomiest free spot of the hallway or living room; every receptacle gets
   viewpoints on free cells reachable from there, in its room, with a clear line to it. An
   attempt that leaves anything unreachable is thrown away and the next attempt (a fresh
   Generator) is tried.
6. Pickable objects rest on receptacle surfaces (``found_on`` guides the choice), inside the top,
   not overlapping, below the board above, clear of people.
"""

from __future__ import annotations

import itertools
import re
from dataclasses import dataclass, field

import numpy as np
import trimesh
from scipy import ndimage

from vilabot_warp.conventions import GRID_CELL_M, rng_for
from vilabot_warp.scene import catalog, meshes
from vilabot_warp.scene.catalog import (
    ACTIVITY_POSTURE,
    CLASS_ID,
    CLASS_NAMES,
    FURNITURE_BY_NAME,
    OBJECTS,
    PERSON_CLASS,
    RECEPTACLE_BY_NAME,
    ROOM_BY_NAME,
    ReceptacleSpec,
    class_color,
)
from vilabot_warp.scene.free_space import FreeSpaceGrid, build_free_space
from vilabot_warp.scene.geometry import Instance, SceneGeometry

# Room kinds by the floor area they usually get (m^2), biggest first.
_TARGET_AREA = {"living_room": 24.0, "kitchen": 16.0, "dining_room": 15.0, "bedroom": 14.0,
                "hallway": 8.0, "bathroom": 7.5}
_EXTRA_ROOMS = ("dining_room", "hallway", "bedroom", "bedroom", "bathroom")
#: Smallest side of a room of this kind (m); others use ``HomeConfig.min_room_side_m``.
_MIN_SIDE = {"bathroom": 2.4, "hallway": 2.2}
_SEATS = ("couch", "armchair", "chair")
_COUNTERS = ("counter", "kitchen_island", "sink", "bathroom_counter")
_TABLES_WITH_CHAIRS = ("dining_table", "kitchen_table", "desk")


@dataclass(frozen=True)
class HomeConfig:
    """Knobs of the generator (sizes in metres)."""

    min_rooms: int = 4
    max_rooms: int = 8
    min_room_side_m: float = 2.8
    door_width_m: float = 1.0
    ceilings: bool = True
    #: Floors and ceilings are tiled (tiles of this size) so a home has ~30k triangles.
    floor_tile_m: float = 0.15
    robot_radius_m: float = 0.17
    robot_height_m: float = 1.4
    min_people: int = 1
    max_people: int = 3
    num_alternative_anchors: int = 6
    #: Viewpoints per receptacle: every ``viewpoint_stride_cells``-th free-space cell of the band,
    #: at most ``max_viewpoints`` of them.
    max_viewpoints: int = 1024
    viewpoint_stride_cells: int = 2
    #: Standing room a receptacle must keep when furniture is placed, m from its footprint.
    viewpoint_distance_m: tuple[float, float] = (0.4, 0.9)
    #: Viewpoints run from here to the band's far end, m from the footprint. 0: every reachable
    #: pose that close (the free-space grid already keeps the base clear of the furniture) sees
    #: and reaches it; a gap here made the robot's closest stops fail the 0.1 m test.
    viewpoint_near_m: float = 0.0
    #: A person counts as reachable when a reachable free cell lies this close to them.
    person_reach_m: float = 0.9
    #: Every person, room and receptacle must be reachable along a route with this much
    #: clearance (m from any obstacle to the base centre; the base radius is 0.17): a robot
    #: fits a 0.44 m gap between two pieces of furniture, but a home whose only way to a person
    #: is such a gap tests threading a needle, not finding them. Doorways are 1.0 m.
    route_clearance_m: float = 0.25
    #: Mean objects per m^2 of receptacle surface (Poisson), and the cap per receptacle.
    objects_per_m2: float = 5.0
    max_objects_per_receptacle: int = 8
    #: Objects rest only on surfaces at most this high, m: the robot's lift reaches 1.1 m and its
    #: head camera is at 1.31 m, so an object on a fridge top (1.8 m) or a high shelf could be
    #: neither seen nor picked, and every skill episode on it would be impossible.
    max_object_surface_m: float = 1.1
    max_attempts: int = 40


@dataclass(frozen=True)
class Room:
    """A rectangular room. ``lo``/``hi``: (2,) wall-centreline corners, m; ``index`` into the
    home's room list (the USD room index)."""

    index: int
    name: str
    kind: str
    lo: tuple[float, float]
    hi: tuple[float, float]

    def interior(self, wall_t: float = meshes.WALL_THICKNESS_M) -> tuple[np.ndarray, np.ndarray]:
        h = wall_t / 2
        return np.array(self.lo) + h, np.array(self.hi) - h


@dataclass(frozen=True)
class Door:
    """A doorway between rooms ``a`` and ``b`` (indices): centre (2,) m on the wall centreline,
    ``horizontal`` when the wall runs along x."""

    a: int
    b: int
    center: tuple[float, float]
    horizontal: bool
    width: float


@dataclass(frozen=True, eq=False)
class Part:
    """One mesh: (V, 3) float32 world vertices (m), (T, 3) int32 triangles, linear RGB colour."""

    name: str
    vertices: np.ndarray
    triangles: np.ndarray
    color: tuple[float, float, float]


@dataclass(frozen=True, eq=False)
class PlacedInstance:
    """One labelled thing as written to USD.

    ``prim`` is its path; a person (``grouped``) is an Xform with one Mesh child per part, any
    other instance is one Mesh (its single part). ``attributes`` are the ``vilabot:*`` custom
    attributes without the namespace, plain Python values.
    """

    prim: str
    class_name: str
    parts: tuple[Part, ...]
    attributes: dict = field(default_factory=dict)
    grouped: bool = False


@dataclass(frozen=True)
class HumanAnchor:
    """A spot a person can be at: (x, y) m, yaw rad (the way they face), room index, and what
    they do there."""

    x: float
    y: float
    yaw: float
    room: int
    activity: str
    posture: str
    seat_height: float = 0.45


@dataclass(frozen=True, eq=False)
class HomeLayout:
    """A generated home: rooms, doors, every instance in stage order, anchors, start region.

    Attributes:
        human_anchors: the people's own spots first, then alternatives.
        robot_start_region: (2, 2) float32 [[xmin, ymin], [xmax, ymax]], m.
        num_people: how many of ``human_anchors`` are occupied by a person.
    """

    name: str
    seed: int
    rooms: tuple[Room, ...]
    doors: tuple[Door, ...]
    instances: tuple[PlacedInstance, ...]
    human_anchors: tuple[HumanAnchor, ...]
    robot_start_region: np.ndarray
    num_people: int
    config: HomeConfig

    @property
    def num_triangles(self) -> int:
        return sum(len(p.triangles) for i in self.instances for p in i.parts)

    def human_anchors_array(self) -> np.ndarray:
        """(P, 4) float32 rows (x, y, yaw, room index)."""
        rows = [[a.x, a.y, a.yaw, a.room] for a in self.human_anchors]
        return np.asarray(rows, np.float32).reshape(-1, 4)

    def doors_array(self) -> np.ndarray:
        """(D, 4) float32 rows (x, y, room a, room b): doorway centres and the rooms they join."""
        return np.asarray([[*d.center, d.a, d.b] for d in self.doors], np.float32).reshape(-1, 4)

    def room_bounds_array(self) -> np.ndarray:
        """(R, 4) float32 rows (xmin, ymin, xmax, ymax)."""
        return np.asarray([[*r.lo, *r.hi] for r in self.rooms], np.float32).reshape(-1, 4)

    def world_attributes(self) -> dict:
        """The /World ``vilabot:*`` attributes as plain Python values (float32-rounded floats),
        exactly what a loader reading the written stage gives back."""

        def rows(a) -> list:
            return [[float(v) for v in row] for row in np.asarray(a, np.float32)]

        return {
            "doors": rows(self.doors_array()),
            "human_anchor_activities": [a.activity for a in self.human_anchors],
            "human_anchor_postures": [a.posture for a in self.human_anchors],
            "human_anchors": rows(self.human_anchors_array()),
            "num_people": int(self.num_people),
            "robot_start_region": rows(np.asarray(self.robot_start_region, np.float32).reshape(2, 2)),
            "room_bounds": rows(self.room_bounds_array()),
            "rooms": [r.name for r in self.rooms],
            "seed": int(self.seed),
        }

    def scene_geometry(self) -> SceneGeometry:
        """The home as ``SceneGeometry`` (class ids from ``catalog.CLASS_NAMES``)."""
        verts, tris, fclass, finst, instances = [], [], [], [], []
        offset = 0
        for iid, inst in enumerate(self.instances, start=1):
            cid = CLASS_ID[inst.class_name]
            inst_verts = []
            for part in inst.parts:
                verts.append(part.vertices)
                tris.append(part.triangles + offset)
                fclass.append(np.full(len(part.triangles), cid, np.int32))
                finst.append(np.full(len(part.triangles), iid, np.int32))
                offset += len(part.vertices)
                inst_verts.append(part.vertices)
            allv = np.concatenate(inst_verts)
            vp = np.asarray(inst.attributes.get("viewpoints", []), np.float32).reshape(-1, 3)
            instances.append(Instance(id=iid, prim=inst.prim, class_name=inst.class_name, class_id=cid,
                                      aabb_min=allv.min(axis=0).astype(np.float64),
                                      aabb_max=allv.max(axis=0).astype(np.float64),
                                      viewpoints_w=vp, attributes=dict(inst.attributes)))
        return SceneGeometry(
            name=self.name,
            vertices_w=np.concatenate(verts).astype(np.float32),
            triangles=np.concatenate(tris).astype(np.int32),
            face_class=np.concatenate(fclass),
            face_instance=np.concatenate(finst),
            class_names=CLASS_NAMES,
            instances=tuple(instances),
            human_anchors_w=self.human_anchors_array(),
            robot_start_region_w=np.asarray(self.robot_start_region, np.float32),
            attributes=self.world_attributes(),
        )


def room_kind(room_name: str) -> str:
    """"bedroom_1" -> "bedroom"."""
    return re.sub(r"_\d+$", "", room_name)


def generate_home(name: str, seed: int, config: HomeConfig = HomeConfig()) -> SceneGeometry:
    """The home ``name`` for ``seed`` as SceneGeometry (what loading its written USD gives)."""
    return generate_layout(name, seed, config).scene_geometry()


def generate_layout(name: str, seed: int, config: HomeConfig = HomeConfig()) -> HomeLayout:
    """The home ``name`` for ``seed`` with everything the USD writer needs."""
    for attempt in range(config.max_attempts):
        layout = _Builder(name, seed, config, rng_for(seed, name, attempt)).build()
        if layout is not None:
            return layout
    raise RuntimeError(f"could not generate home {name!r} (seed {seed}) in {config.max_attempts} attempts")


# ---------------------------------------------------------------------------------------------
# Geometry helpers on axis-aligned rectangles (xmin, ymin, xmax, ymax)


def _overlap(a, b, gap: float = 0.0) -> bool:
    return a[0] < b[2] + gap and b[0] < a[2] + gap and a[1] < b[3] + gap and b[1] < a[3] + gap


def _inside(a, b, tol: float = 1e-9) -> bool:
    return a[0] >= b[0] - tol and a[1] >= b[1] - tol and a[2] <= b[2] + tol and a[3] <= b[3] + tol


def _rotate_xy(x, y, yaw):
    c, s = np.cos(yaw), np.sin(yaw)
    return c * x - s * y, s * x + c * y


def _local_rect_to_world(lo, hi, x, y, yaw) -> tuple[float, float, float, float]:
    """World AABB of a local rectangle under a yaw that is a multiple of 90 degrees."""
    cx = np.array([lo[0], hi[0], hi[0], lo[0]])
    cy = np.array([lo[1], lo[1], hi[1], hi[1]])
    wx, wy = _rotate_xy(cx, cy, yaw)
    return (float(np.round(wx.min() + x, 6)), float(np.round(wy.min() + y, 6)),
            float(np.round(wx.max() + x, 6)), float(np.round(wy.max() + y, 6)))


def _rect_distance(px, py, rect):
    """Euclidean distance from points to an axis-aligned rectangle (0 inside)."""
    dx = np.maximum(np.maximum(rect[0] - px, 0.0), px - rect[2])
    dy = np.maximum(np.maximum(rect[1] - py, 0.0), py - rect[3])
    return np.hypot(dx, dy)


def _yaw_facing(direction_xy) -> float:
    """Furniture yaw whose front (local -y) faces ``direction_xy``."""
    return float(np.arctan2(direction_xy[0], -direction_xy[1]))


def _snap_yaw(yaw: float) -> float:
    """Round a yaw to the nearest multiple of 90 degrees in (-pi, pi]."""
    q = int(np.round(yaw / (np.pi / 2))) % 4
    return (0.0, np.pi / 2, np.pi, -np.pi / 2)[q]


@dataclass
class _Item:
    """A placed piece of furniture (receptacle or not) while the home is being built."""

    spec: ReceptacleSpec
    room: int
    x: float
    y: float
    yaw: float
    rect: tuple[float, float, float, float]
    mesh_local: trimesh.Trimesh
    prim: str = ""
    occupied: bool = False  # a person sits here
    viewpoints: list = field(default_factory=list)

    @property
    def is_receptacle(self) -> bool:
        return self.spec.name in RECEPTACLE_BY_NAME


@dataclass
class _Person:
    """A placed person: their spot, world-frame body parts, the rectangle they block on the floor
    (a seated person's lower legs; all of a standing one) and the rectangle their whole body
    spans (arms over a counter included)."""

    spot: HumanAnchor
    parts: list
    foot_rect: tuple
    full_rect: tuple


# ---------------------------------------------------------------------------------------------
# A room-local footprint grid for checking placements as they are made


class _RoomGrid:
    """Footprint rectangles of a room rasterised on 5 cm cells, for fast connectivity checks:
    every doorway in one free component, every receptacle with standing room 0.4-0.9 m away in
    it, every person with a free cell within reach."""

    def __init__(self, room: Room, doors: list[Door], config: HomeConfig):
        self.config = config
        c = GRID_CELL_M
        pad = 0.5
        self.c = c
        self.origin = np.array(room.lo) - pad
        size = np.array(room.hi) - np.array(room.lo) + 2 * pad
        self.w, self.h = int(np.ceil(size[0] / c)), int(np.ceil(size[1] / c))
        xs = self.origin[0] + (np.arange(self.w) + 0.5) * c
        ys = self.origin[1] + (np.arange(self.h) + 0.5) * c
        self.px, self.py = np.meshgrid(xs, ys)  # (h, w) cell centres
        ilo, ihi = room.interior()
        base = np.ones((self.h, self.w), bool)
        self._fill(base, (ilo[0], ilo[1], ihi[0], ihi[1]), False, inner=True)
        self.keypoints = []
        for d in doors:
            hw = d.width / 2
            cx, cy = d.center
            if d.horizontal:
                self._fill(base, (cx - hw, cy - pad, cx + hw, cy + pad), False, inner=True)
                inward = 1.0 if cy < (room.lo[1] + room.hi[1]) / 2 else -1.0
                self.keypoints.append((cx, cy + inward * 0.45))
            else:
                self._fill(base, (cx - pad, cy - hw, cx + pad, cy + hw), False, inner=True)
                inward = 1.0 if cx < (room.lo[0] + room.hi[0]) / 2 else -1.0
                self.keypoints.append((cx + inward * 0.45, cy))
        self.base = base

    def _cells(self, rect, inner: bool):
        """Row/col slices of cells overlapping ``rect`` (or, with ``inner``, lying inside it)."""
        c, o = self.c, self.origin
        if inner:
            c0 = int(np.ceil((rect[0] - o[0]) / c - 1e-9))
            c1 = int(np.floor((rect[2] - o[0]) / c + 1e-9))
            r0 = int(np.ceil((rect[1] - o[1]) / c - 1e-9))
            r1 = int(np.floor((rect[3] - o[1]) / c + 1e-9))
        else:
            c0 = int(np.floor((rect[0] - o[0]) / c))
            c1 = int(np.ceil((rect[2] - o[0]) / c))
            r0 = int(np.floor((rect[1] - o[1]) / c))
            r1 = int(np.ceil((rect[3] - o[1]) / c))
        return slice(max(r0, 0), max(min(r1, self.h), 0)), slice(max(c0, 0), max(min(c1, self.w), 0))

    def _fill(self, grid, rect, value, inner=False):
        rs, cs = self._cells(rect, inner)
        grid[rs, cs] = value

    def ok(self, obstacles, receptacles, people) -> bool:
        """Are doorways, receptacles (rects) and people (points) all served by one component?"""
        blocked = self.base.copy()
        for rect in obstacles:
            self._fill(blocked, rect, True)
        cfg = self.config
        clearance = ndimage.distance_transform_edt(~blocked) * self.c
        free = clearance >= cfg.robot_radius_m + 0.5 * self.c
        labels, _ = ndimage.label(free, structure=np.ones((3, 3), bool))
        ids = set()
        for kx, ky in self.keypoints:
            col = int((kx - self.origin[0]) / self.c)
            row = int((ky - self.origin[1]) / self.c)
            if not (0 <= row < self.h and 0 <= col < self.w) or labels[row, col] == 0:
                return False
            ids.add(int(labels[row, col]))
        if len(ids) != 1:
            return False
        main = labels == ids.pop()
        lo, hi = cfg.viewpoint_distance_m
        for rect in receptacles:
            d = _rect_distance(self.px, self.py, rect)
            if not np.any(main & (d >= lo) & (d <= hi)):
                return False
        for x, y in people:
            d = np.hypot(self.px - x, self.py - y)
            if not np.any(main & (d <= cfg.person_reach_m)):
                return False
        return True


# ---------------------------------------------------------------------------------------------


class _Builder:
    def __init__(self, name: str, seed: int, config: HomeConfig, rng: np.random.Generator):
        self.name, self.seed, self.cfg, self.rng = name, seed, config, rng
        self.rooms: list[Room] = []
        self.doors: list[Door] = []
        self.walls: list[tuple[tuple[float, float], tuple[float, float]]] = []
        self.items: list[_Item] = []
        self.people: list[_Person] = []
        self.mesh_cache: dict[str, trimesh.Trimesh] = {}

    # --- 1. floor plan ------------------------------------------------------------------------

    def _floor_plan(self) -> bool:
        """Rooms as a slicing floor plan: the kinds are split into two groups, the house is cut
        across its longer side in proportion to the groups' target areas, and so on down."""
        cfg, rng = self.cfg, self.rng
        n = int(rng.integers(cfg.min_rooms, cfg.max_rooms + 1))
        kinds = ["living_room", "kitchen", "bedroom", "bathroom"]
        kinds += [str(k) for k in rng.choice(np.array(_EXTRA_ROOMS), size=n - 4, replace=False)]
        kinds = [kinds[i] for i in rng.permutation(n)]
        areas = [_TARGET_AREA[k] * rng.uniform(0.85, 1.2) for k in kinds]
        total = sum(areas)
        aspect = rng.uniform(1.0, 1.5)
        width = round(float(np.sqrt(total * aspect)), 1)
        depth = round(float(total / width), 1)

        def min_side(group) -> float:
            return min(_MIN_SIDE.get(kinds[i], cfg.min_room_side_m) for i in group)

        def cut(rect, group):
            """(leaves, split segments) for ``group`` in ``rect``, or None (backtracking)."""
            x0, y0, x1, y1 = rect
            w, d = x1 - x0, y1 - y0
            if len(group) == 1:
                ok = min(w, d) >= min_side(group) and max(w, d) / min(w, d) <= 2.6
                return ([(rect, kinds[group[0]])], []) if ok else None
            # Each way of splitting the group in two, the most balanced first; the longer side first.
            tries = []
            for k in range(1, len(group)):
                a = sum(areas[i] for i in group[:k]) / sum(areas[i] for i in group)
                tries.append((abs(a - 0.5), k, a))
            for _, k, a in sorted(tries):
                ga, gb = group[:k], group[k:]
                for along_x, stretch in itertools.product(((w >= d), (w < d)), (1.0, 0.85, 1.15, 0.7, 1.3)):
                    length = w if along_x else d
                    base = x0 if along_x else y0
                    # Rooms may end up a little off their target areas rather than not fit.
                    s = round(base + min(0.9, a * stretch) * length, 1)
                    if s - base < min_side(ga) or base + length - s < min_side(gb):
                        continue
                    if along_x:
                        ra, rb, seg = (x0, y0, s, y1), (s, y0, x1, y1), ((s, y0), (s, y1))
                    else:
                        ra, rb, seg = (x0, y0, x1, s), (x0, s, x1, y1), ((x0, s), (x1, s))
                    left = cut(ra, ga)
                    right = cut(rb, gb) if left is not None else None
                    if right is not None:
                        return left[0] + right[0], [seg] + left[1] + right[1]
            return None

        plan = cut((0.0, 0.0, width, depth), list(range(n)))
        if plan is None:
            return False
        leaves, splits = plan
        counts: dict[str, int] = {}
        # Room indices in a fixed spatial order (by y then x of the lower-left corner).
        for i, (r, kind) in enumerate(sorted(leaves, key=lambda e: (e[0][1], e[0][0]))):
            k = counts.get(kind, 0)
            counts[kind] = k + 1
            self.rooms.append(Room(i, f"{kind}_{k}", kind, (r[0], r[1]), (r[2], r[3])))
        h = meshes.WALL_THICKNESS_M / 2
        self.walls = [((-h, 0.0), (width + h, 0.0)), ((-h, depth), (width + h, depth)),
                      ((0.0, 0.0), (0.0, depth)), ((width, 0.0), (width, depth))] + splits
        self.extent = (width, depth)
        return True

    # --- 2. doorways --------------------------------------------------------------------------

    def _doorways(self) -> bool:
        cfg, rng = self.cfg, self.rng
        margin = 0.35
        candidates = []
        for a in self.rooms:
            for b in self.rooms:
                if b.index <= a.index:
                    continue
                for axis in (0, 1):  # 0: shared vertical line x = const
                    o = 1 - axis
                    for sa, sb in ((a.hi, b.lo), (b.hi, a.lo)):
                        if abs(sa[axis] - sb[axis]) < 1e-6:
                            lo = max(a.lo[o], b.lo[o])
                            hi = min(a.hi[o], b.hi[o])
                            if hi - lo >= cfg.door_width_m + 2 * margin:
                                candidates.append((a.index, b.index, axis, sa[axis], lo, hi))
        order = rng.permutation(len(candidates))
        parent = list(range(len(self.rooms)))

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
            else:
                private = {"bathroom", "bedroom"}
                if (self.rooms[a].kind not in private and self.rooms[b].kind not in private
                        and rng.random() < 0.3):
                    chosen.append(candidates[k])
        if len({find(i) for i in range(len(self.rooms))}) != 1:
            return False
        w = cfg.door_width_m
        for a, b, axis, line, lo, hi in sorted(chosen):
            c = round(float(rng.uniform(lo + margin + w / 2, hi - margin - w / 2)), 2)
            center = (line, c) if axis == 0 else (c, line)
            self.doors.append(Door(a, b, center, horizontal=(axis == 1), width=w))
        return True

    def _room_doors(self, room: Room) -> list[Door]:
        return [d for d in self.doors if room.index in (d.a, d.b)]

    def _door_zones(self, room: Room) -> list[tuple]:
        """Rectangles in front of each doorway that furniture must leave clear."""
        zones = []
        for d in self._room_doors(room):
            cx, cy = d.center
            hw = d.width / 2 + 0.25
            if d.horizontal:
                zones.append((cx - hw, cy - 0.95, cx + hw, cy + 0.95))
            else:
                zones.append((cx - 0.95, cy - hw, cx + 0.95, cy + hw))
        return zones

    # --- 3. furniture -------------------------------------------------------------------------

    def _mesh_of(self, spec: ReceptacleSpec) -> trimesh.Trimesh:
        if spec.name not in self.mesh_cache:
            self.mesh_cache[spec.name] = meshes.furniture_mesh(spec)
        return self.mesh_cache[spec.name]

    def _try_item(self, spec, room: Room, grid: _RoomGrid, x, y, yaw) -> _Item | None:
        mesh = self._mesh_of(spec)
        lo, hi = mesh.bounds[0, :2], mesh.bounds[1, :2]
        rect = _local_rect_to_world(lo, hi, x, y, yaw)
        ilo, ihi = room.interior()
        if not _inside(rect, (ilo[0], ilo[1], ihi[0], ihi[1])):
            return None
        if any(_overlap(rect, z) for z in self._door_zones(room)):
            return None
        here = [it for it in self.items if it.room == room.index]
        if any(_overlap(rect, it.rect, gap=0.04) for it in here):
            return None
        item = _Item(spec, room.index, float(x), float(y), float(yaw), rect, mesh)
        obstacles = [it.rect for it in here] + [rect] + [p.foot_rect for p in self.people if p.spot.room == room.index]
        receptacles = [it.rect for it in here + [item] if it.is_receptacle]
        if not grid.ok(obstacles, receptacles, []):
            return None
        return item

    def _against_wall(self, spec, room: Room, grid: _RoomGrid, tries: int = 40, sides=None) -> _Item | None:
        mesh = self._mesh_of(spec)
        (lx0, _ly0), (lx1, ly1) = mesh.bounds[0, :2], mesh.bounds[1, :2]
        ilo, ihi = room.interior()
        rng = self.rng
        for t in range(tries):
            side = int(sides[t % len(sides)]) if sides is not None and t < tries // 2 else int(rng.integers(4))
            # side: 0 north (y max), 1 south, 2 east (x max), 3 west; the front faces inward.
            yaw = (0.0, np.pi, -np.pi / 2, np.pi / 2)[side]
            gap = 0.01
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

    def _free_standing(self, spec, room: Room, grid: _RoomGrid, tries: int = 40, near=None) -> _Item | None:
        ilo, ihi = room.interior()
        rng = self.rng
        for t in range(tries):
            if near is not None and t < tries // 2:
                x, y, yaw = near(t)
            else:
                yaw = float(rng.choice([0.0, np.pi / 2]))
                x = float(np.round(rng.uniform(ilo[0] + 0.5, ihi[0] - 0.5), 2))
                y = float(np.round(rng.uniform(ilo[1] + 0.5, ihi[1] - 0.5), 2))
            item = self._try_item(spec, room, grid, x, y, yaw)
            if item is not None:
                return item
        return None

    def _chairs_at(self, table: _Item, room: Room, grid: _RoomGrid, count: int) -> None:
        """Chairs along the free sides of ``table``, facing it."""
        spec = RECEPTACLE_BY_NAME["chair"]
        cd = spec.size[1]
        x0, y0, x1, y1 = table.rect
        slots = []
        for nx, ny in ((0, -1), (0, 1), (-1, 0), (1, 0)):
            length = (x1 - x0) if ny else (y1 - y0)
            k = max(1, int(length // 0.65))
            for j in range(k):
                s = (j + 0.5) / k
                if ny:
                    x = x0 + s * (x1 - x0)
                    y = (y0 - 0.06 - cd / 2) if ny < 0 else (y1 + 0.06 + cd / 2)
                else:
                    y = y0 + s * (y1 - y0)
                    x = (x0 - 0.06 - cd / 2) if nx < 0 else (x1 + 0.06 + cd / 2)
                slots.append((round(x, 3), round(y, 3), _snap_yaw(_yaw_facing((-nx, -ny)))))
        placed = 0
        for k in self.rng.permutation(len(slots)):
            if placed >= count:
                break
            x, y, yaw = slots[k]
            item = self._try_item(spec, room, grid, x, y, yaw)
            if item is not None:
                self.items.append(item)
                placed += 1

    def _furnish(self, room: Room) -> bool:
        spec_room = ROOM_BY_NAME[room.kind]
        rng = self.rng
        grid = _RoomGrid(room, self._room_doors(room), self.cfg)
        # Chairs come with tables and desks (and one loose chair now and then); the TV with its stand.
        wanted = [n for n in spec_room.required if n not in ("tv", "chair")]
        for n in spec_room.optional:
            if n != "chair" and rng.random() < 0.6:
                wanted.append(n)
        # Against-wall pieces first (largest first), then free-standing ones.
        def size_key(n):
            s = (RECEPTACLE_BY_NAME.get(n) or FURNITURE_BY_NAME[n]).size
            return -s[0] * s[1]
        wall_items = sorted([n for n in wanted if (RECEPTACLE_BY_NAME.get(n) or FURNITURE_BY_NAME[n]).against_wall],
                            key=size_key)
        free_items = [n for n in wanted if n not in wall_items]
        for n in wall_items + free_items:
            spec = RECEPTACLE_BY_NAME.get(n) or FURNITURE_BY_NAME[n]
            item = None
            if n == "tv_stand":
                couch = next((it for it in self.items if it.room == room.index and it.spec.name == "couch"), None)
                sides = None
                if couch is not None:  # the wall the couch faces
                    sides = [{0.0: 1, np.pi: 0, -np.pi / 2: 3, np.pi / 2: 2}[couch.yaw]]
                item = self._against_wall(spec, room, grid, sides=sides)
            elif n == "coffee_table":
                couch = next((it for it in self.items if it.room == room.index and it.spec.name == "couch"), None)
                near = None
                if couch is not None:
                    def near(t, couch=couch, spec=spec):
                        fx, fy = _rotate_xy(0.0, -1.0, couch.yaw)
                        dist = couch.spec.size[1] / 2 + 0.45 + spec.size[1] / 2 + 0.1 * (t % 4)
                        return (round(couch.x + fx * dist, 2), round(couch.y + fy * dist, 2), couch.yaw)
                item = self._free_standing(spec, room, grid, near=near)
            elif n == "nightstand":
                bed = next((it for it in self.items if it.room == room.index and it.spec.name == "bed"), None)
                if bed is not None:  # beside the bed's head, backs flush
                    bl, bh = bed.mesh_local.bounds[:, :2]
                    nl, nh = self._mesh_of(spec).bounds[:, :2]
                    for sx in self.rng.permutation(2):
                        lx = (bh[0] + 0.05 - nl[0]) if sx else (bl[0] - 0.05 - nh[0])
                        wx, wy = _rotate_xy(lx, bh[1] - nh[1], bed.yaw)
                        item = self._try_item(spec, room, grid, round(bed.x + wx, 4), round(bed.y + wy, 4), bed.yaw)
                        if item is not None:
                            break
                if item is None:
                    item = self._against_wall(spec, room, grid)
            elif spec.against_wall:
                item = self._against_wall(spec, room, grid)
            else:
                item = self._free_standing(spec, room, grid)
            if item is None:
                if n in spec_room.required:
                    return False
                continue
            self.items.append(item)
            if n in _TABLES_WITH_CHAIRS:
                count = {"dining_table": int(rng.integers(2, 7)), "kitchen_table": int(rng.integers(1, 4)),
                         "desk": 1}[n]
                self._chairs_at(item, room, grid, count)
        if room.kind in ("dining_room",) and not any(it.room == room.index and it.spec.name == "chair"
                                                      for it in self.items):
            return False
        if "chair" in spec_room.optional and rng.random() < 0.3:
            item = self._free_standing(RECEPTACLE_BY_NAME["chair"], room, grid)
            if item is not None:
                self.items.append(item)
        self.grids[room.index] = grid
        return True

    # --- 4. people ----------------------------------------------------------------------------

    def _activity_spots(self) -> list[HumanAnchor]:
        """Every spot (in every room) where a person could do one of the room's activities."""
        spots = []
        for room in self.rooms:
            here = [it for it in self.items if it.room == room.index]
            for activity in ROOM_BY_NAME[room.kind].activities:
                posture = ACTIVITY_POSTURE[activity]
                if posture == "sitting":
                    for it in here:
                        if it.spec.name not in _SEATS:
                            continue
                        if activity == "watching_tv" and (it.spec.name == "chair" or not _faces_tv(it, here)):
                            continue
                        if activity == "eating" and room.kind == "living_room":
                            continue
                        surf = meshes.surfaces(it.spec)[0]
                        n_spots = 2 if it.spec.size[0] > 1.5 else 1
                        for j in range(n_spots):
                            lx = surf.lo[0] + (j + 0.5) / n_spots * (surf.hi[0] - surf.lo[0])
                            # Hips 0.4 m behind the seat's front edge, the back clear of the torso.
                            ly = min(surf.lo[1] + 0.40, surf.hi[1] - 0.12)
                            wx, wy = _rotate_xy(lx, ly, it.yaw)
                            spots.append(HumanAnchor(round(it.x + wx, 3), round(it.y + wy, 3),
                                                     _wrap(it.yaw - np.pi / 2), room.index, activity, posture,
                                                     surf.z))
                elif posture == "standing_at_counter":
                    for it in here:
                        if it.spec.name not in _COUNTERS:
                            continue
                        if activity == "washing_dishes" and it.spec.name != "sink":
                            continue
                        if activity == "cooking" and it.spec.name == "sink":
                            continue
                        ly = it.mesh_local.bounds[0, 1] - meshes.COUNTER_STAND_OFF_M
                        wx, wy = _rotate_xy(0.0, ly, it.yaw)
                        spots.append(HumanAnchor(round(it.x + wx, 3), round(it.y + wy, 3),
                                                 _wrap(it.yaw + np.pi / 2), room.index, activity, posture))
                else:  # standing: in front of something in the room, or in its middle
                    targets = [it for it in here if it.is_receptacle] or []
                    for it in targets[:2]:
                        ly = it.mesh_local.bounds[0, 1] - 0.45
                        wx, wy = _rotate_xy(0.0, ly, it.yaw)
                        spots.append(HumanAnchor(round(it.x + wx, 3), round(it.y + wy, 3),
                                                 _wrap(it.yaw + np.pi / 2), room.index, activity, "standing"))
                    cx, cy = (room.lo[0] + room.hi[0]) / 2, (room.lo[1] + room.hi[1]) / 2
                    spots.append(HumanAnchor(round(cx, 3), round(cy, 3), 0.0, room.index, activity, "standing"))
        return spots

    def _person_fits(self, spot: HumanAnchor) -> tuple | None:
        """(person, seat) if a person at ``spot`` fits and keeps the room connected, else None."""
        parts = meshes.person_parts(spot.posture, spot.seat_height)
        world = [(n, meshes.transformed(m, spot.x, spot.y, spot.yaw)) for n, m in parts]

        def rect_of(names_ok) -> tuple:
            v = np.concatenate([m.vertices for n, m in world if names_ok(n)])
            return (float(v[:, 0].min()), float(v[:, 1].min()), float(v[:, 0].max()), float(v[:, 1].max()))

        full = rect_of(lambda n: True)
        # Arms may reach over a counter or a table; the body itself may not enter furniture.
        body = rect_of(lambda n: "arm" not in n and "hand" not in n)
        room = self.rooms[spot.room]
        ilo, ihi = room.interior()
        if not _inside(full, (ilo[0], ilo[1], ihi[0], ihi[1])):
            return None
        here = [it for it in self.items if it.room == room.index]
        seat = None
        for it in here:
            if not _overlap(body, it.rect):
                continue
            if spot.posture == "sitting" and it.spec.name in _SEATS and _point_in(spot.x, spot.y, it.rect):
                seat = it
                continue
            # Legs of a seated person may go under a table; nothing else may intersect.
            if spot.posture == "sitting" and it.spec.shape == "table":
                continue
            return None
        if any(_overlap(full, p.full_rect, gap=0.1) for p in self.people):
            return None
        if spot.posture == "sitting" and (seat is None or seat.occupied):
            return None
        # What stands on the floor (a seated person's lower legs) is the footprint.
        foot = rect_of(lambda n: "lower_leg" in n or "foot" in n) if spot.posture == "sitting" else body
        others = [p for p in self.people if p.spot.room == room.index]
        obstacles = [it.rect for it in here] + [p.foot_rect for p in others] + [foot]
        receptacles = [it.rect for it in here if it.is_receptacle]
        people = [(p.spot.x, p.spot.y) for p in others] + [(spot.x, spot.y)]
        if not self.grids[room.index].ok(obstacles, receptacles, people):
            return None
        return _Person(spot, world, foot, full), seat

    def _place_people(self) -> bool:
        rng, cfg = self.rng, self.cfg
        spots = self._activity_spots()
        if not spots:
            return False
        want = int(rng.integers(cfg.min_people, cfg.max_people + 1))
        # Kitchens and TV lounges first, as in the paper's scenes.
        weight = np.array([3.0 if self.rooms[s.room].kind in ("kitchen", "living_room") else 1.0 for s in spots])
        order = rng.choice(len(spots), size=len(spots), replace=False, p=weight / weight.sum())
        used_rooms: set[int] = set()
        for pass_ in (0, 1):
            for k in order:
                if len(self.people) >= want:
                    break
                spot = spots[k]
                if pass_ == 0 and spot.room in used_rooms:
                    continue
                if any(p.spot == spot for p in self.people):
                    continue
                fit = self._person_fits(spot)
                if fit is None:
                    continue
                person, seat = fit
                if seat is not None:
                    seat.occupied = True
                self.people.append(person)
                used_rooms.add(spot.room)
        if not self.people:
            return False
        # Alternative anchors: standing spots (a person can walk to them), one per other room first.
        taken = [p.spot for p in self.people]
        alts: list[HumanAnchor] = []
        standing = [s for s in spots if s.posture != "sitting"]
        for k in rng.permutation(len(standing)):
            s = standing[k]
            if len(alts) >= cfg.num_alternative_anchors:
                break
            if s in taken or any(np.hypot(s.x - a.x, s.y - a.y) < 1.0 for a in alts + taken):
                continue
            alts.append(s)
        self.alternative_anchors = alts
        return True

    # --- 5. free space, start region, viewpoints ----------------------------------------------

    def _structure_instances(self) -> list[PlacedInstance]:
        cfg = self.cfg
        out = []
        for room in self.rooms:
            color = ROOM_BY_NAME[room.kind].floor_color
            m = _tiled_quad(room.lo, room.hi, cfg.floor_tile_m, 0.0, True)
            out.append(_single(f"/World/structure/floor_{room.name}", "floor", m, color, {"room": room.name}))
        door_frames = []
        for k, (start, end) in enumerate(self.walls):
            horizontal = abs(start[1] - end[1]) < 1e-9
            base = min(start[0], end[0]) if horizontal else min(start[1], end[1])
            doors = []
            for d in self.doors:
                if d.horizontal != horizontal:
                    continue
                on_line = abs((d.center[1] - start[1]) if horizontal else (d.center[0] - start[0])) < 1e-6
                along = d.center[0] if horizontal else d.center[1]
                lo, hi = (min(start[0], end[0]), max(start[0], end[0])) if horizontal else \
                    (min(start[1], end[1]), max(start[1], end[1]))
                if on_line and lo < along < hi:
                    doors.append((along - base, d.width))
            m = meshes.wall(start, end, sorted(doors))
            out.append(_single(f"/World/structure/wall_{k:02d}", "wall", m, class_color("wall")))
            for centre, width in sorted(doors):
                door_frames.append(meshes.door_frame(start, end, centre, width))
        for k, m in enumerate(door_frames):
            out.append(_single(f"/World/structure/door_frame_{k:02d}", "door_frame", m, class_color("door_frame")))
        if cfg.ceilings:
            for room in self.rooms:
                m = _tiled_quad(room.lo, room.hi, cfg.floor_tile_m * 2, meshes.WALL_HEIGHT_M, False)
                out.append(_single(f"/World/structure/ceiling_{room.name}", "ceiling", m, class_color("ceiling"),
                                   {"room": room.name}))
        return out

    def _furniture_instances(self) -> list[PlacedInstance]:
        out = []
        counts: dict[tuple[int, str], int] = {}
        for it in self.items:
            room = self.rooms[it.room]
            k = counts.get((it.room, it.spec.name), 0)
            counts[(it.room, it.spec.name)] = k + 1
            it.prim = f"/World/rooms/{room.name}/{it.spec.name}_{k}"
            m = meshes.transformed(it.mesh_local, it.x, it.y, it.yaw)
            attrs = {"room": room.name}
            if it.is_receptacle:
                attrs["viewpoints"] = [list(v) for v in it.viewpoints]
            out.append(_single(it.prim, it.spec.name, m, it.spec.color, attrs))
            if it.spec.name == "tv_stand":
                tv = FURNITURE_BY_NAME["tv"]
                lx, ly, lz = meshes.tv_local_offset(it.spec, tv)
                wx, wy = _rotate_xy(lx, ly, it.yaw)
                tvm = meshes.transformed(self._mesh_of(tv), it.x + wx, it.y + wy, it.yaw, lz)
                out.append(_single(f"/World/rooms/{room.name}/tv_{k}", "tv", tvm, tv.color, {"room": room.name}))
        return out

    def _people_instances(self) -> list[PlacedInstance]:
        out = []
        rng = self.rng
        for k, person in enumerate(self.people):
            spot, world = person.spot, person.parts
            shirt = tuple(float(c) for c in np.round(rng.uniform(0.1, 0.9, 3), 3))
            trousers = tuple(float(c) for c in np.round(rng.uniform(0.1, 0.5, 3), 3))
            parts = []
            for name, m in world:
                color = catalog.PERSON_COLOR if name in ("head", "neck") or name.endswith("hand") else \
                    trousers if ("leg" in name or "foot" in name) else shirt
                parts.append(_part(name, m, color))
            attrs = {"activity": spot.activity, "posture": spot.posture, "room": self.rooms[spot.room].name}
            out.append(PlacedInstance(f"/World/people/person_{k}", PERSON_CLASS, tuple(parts), attrs, grouped=True))
        return out

    def _geometry(self, instances) -> SceneGeometry:
        return HomeLayout(self.name, self.seed, tuple(self.rooms), tuple(self.doors), tuple(instances), (),
                          np.zeros((2, 2), np.float32), 0, self.cfg).scene_geometry()

    def _start_region(self, grid: FreeSpaceGrid) -> np.ndarray | None:
        clearance = ndimage.distance_transform_edt(grid.free) * grid.cell_m
        centers = grid.cell_to_world(np.stack(np.indices(grid.free.shape), -1))
        for kinds in (("hallway",), ("living_room",)):
            mask = np.zeros(grid.free.shape, bool)
            for r in self.rooms:
                if r.kind in kinds:
                    ilo, ihi = r.interior()
                    mask |= ((centers[..., 0] > ilo[0]) & (centers[..., 0] < ihi[0])
                             & (centers[..., 1] > ilo[1]) & (centers[..., 1] < ihi[1]))
            score = np.where(mask & grid.free, clearance, 0.0)
            if score.max() <= 0:
                continue
            row, col = np.unravel_index(int(np.argmax(score)), score.shape)
            cx, cy = grid.cell_to_world(np.array([row, col]))
            half = float(np.clip(score[row, col] / np.sqrt(2.0) - grid.cell_m, 0.1, 0.5))
            return np.array([[cx - half, cy - half], [cx + half, cy + half]], np.float32)
        return None

    def _viewpoints(self, grid: FreeSpaceGrid, reachable: np.ndarray) -> bool:
        cfg = self.cfg
        centers = grid.cell_to_world(np.stack(np.indices(grid.free.shape), -1))
        lo, hi = cfg.viewpoint_near_m, cfg.viewpoint_distance_m[1]
        for it in self.items:
            if not it.is_receptacle:
                continue
            x0, y0, x1, y1 = it.rect
            pad = hi + grid.cell_m
            (r0, c0), (r1, c1) = grid.world_to_cell(np.array([[x0 - pad, y0 - pad], [x1 + pad, y1 + pad]]))
            r0, c0 = max(r0, 0), max(c0, 0)
            sub = centers[r0:r1 + 1, c0:c1 + 1]
            ok = reachable[r0:r1 + 1, c0:c1 + 1]
            d = _rect_distance(sub[..., 0], sub[..., 1], it.rect)
            ilo, ihi = self.rooms[it.room].interior()
            in_room = ((sub[..., 0] > ilo[0]) & (sub[..., 0] < ihi[0])
                       & (sub[..., 1] > ilo[1]) & (sub[..., 1] < ihi[1]))
            rows, cols = np.indices(ok.shape)
            # Viewpoints on a lattice of every other cell (0.1 m at 5 cm cells), fixed to the
            # world grid, so that every free pose in the band lies within ~0.07 m of one: the
            # skills' 0.1 m success test then means "a good pose to see and reach it" (HomeRobot's
            # viewpoints are dense for the same reason), not "find one of a few hidden points".
            on_lattice = (((rows + r0) % cfg.viewpoint_stride_cells) == 0) & (((cols + c0) % cfg.viewpoint_stride_cells) == 0)
            keep = ok & in_room & (d >= lo) & (d <= hi) & on_lattice
            cand = sub[keep]
            cand = cand[_line_of_sight(grid, cand, it.rect)]
            if len(cand) == 0:
                return False
            chosen = list(range(len(cand)))
            if len(cand) > cfg.max_viewpoints:
                # Farthest-point sampling keeps the cap spread evenly round the receptacle.
                dist = _rect_distance(cand[:, 0], cand[:, 1], it.rect)
                chosen = [int(np.argmin(np.abs(dist - 0.6) + 1e-6 * np.arange(len(cand))))]
                gap = np.linalg.norm(cand - cand[chosen[0]], axis=1)
                while len(chosen) < cfg.max_viewpoints:
                    nxt = int(np.argmax(gap))
                    chosen.append(nxt)
                    gap = np.minimum(gap, np.linalg.norm(cand - cand[nxt], axis=1))
            vps = []
            for i in chosen:
                px, py = cand[i]
                qx, qy = np.clip(px, x0, x1), np.clip(py, y0, y1)
                yaw = float(np.arctan2(qy - py, qx - px))
                vps.append([float(np.float32(px)), float(np.float32(py)), float(np.float32(yaw))])
            it.viewpoints = vps
        return True

    # --- 6. objects on surfaces ---------------------------------------------------------------

    def _objects(self) -> list[PlacedInstance]:
        cfg, rng = self.cfg, self.rng
        out = []
        counts: dict[tuple[int, str], int] = {}
        by_receptacle: dict[str, list] = {}
        for o in OBJECTS:
            for rank, r in enumerate(o.found_on):
                by_receptacle.setdefault(r, []).append((o, 1.0 / (rank + 1)))
        for it in self.items:
            if not it.is_receptacle or it.occupied or it.spec.name not in by_receptacle:
                continue
            surfs = [s for s in meshes.surfaces(it.spec) if s.z <= cfg.max_object_surface_m]
            if not surfs:
                continue
            areas = np.array([(s.hi[0] - s.lo[0]) * (s.hi[1] - s.lo[1]) for s in surfs])
            n = min(cfg.max_objects_per_receptacle, int(rng.poisson(cfg.objects_per_m2 * areas.sum())))
            options = by_receptacle[it.spec.name]
            weights = np.array([w for _, w in options])
            placed: list[tuple[int, tuple]] = []
            for _ in range(n):
                spec = options[int(rng.choice(len(options), p=weights / weights.sum()))][0]
                for _try in range(12):
                    si = int(rng.choice(len(surfs), p=areas / areas.sum()))
                    s = surfs[si]
                    if spec.size[2] > s.clearance - 0.01:
                        break
                    yaw_l = float(rng.choice([0.0, np.pi / 2]))
                    hw, hd = (spec.size[0] / 2, spec.size[1] / 2) if yaw_l == 0.0 else (spec.size[1] / 2, spec.size[0] / 2)
                    if s.hi[0] - s.lo[0] < 2 * hw or s.hi[1] - s.lo[1] < 2 * hd:
                        continue
                    lx = round(float(rng.uniform(s.lo[0] + hw, s.hi[0] - hw)), 3)
                    ly = round(float(rng.uniform(s.lo[1] + hd, s.hi[1] - hd)), 3)
                    local_rect = (lx - hw, ly - hd, lx + hw, ly + hd)
                    if any(j == si and _overlap(local_rect, r, gap=0.02) for j, r in placed):
                        continue
                    wx, wy = _rotate_xy(lx, ly, it.yaw)
                    world_rect = _local_rect_to_world(local_rect[:2], local_rect[2:], it.x, it.y, it.yaw)
                    if any(_overlap(world_rect, p.full_rect, gap=0.03) for p in self.people):
                        continue  # clear of a person's hands over a counter or a table
                    placed.append((si, local_rect))
                    room = self.rooms[it.room]
                    k = counts.get((it.room, spec.name), 0)
                    counts[(it.room, spec.name)] = k + 1
                    m = meshes.transformed(self._object_mesh(spec), it.x + wx, it.y + wy, it.yaw + yaw_l, s.z)
                    attrs = {"on_receptacle": it.prim, "room": room.name}
                    out.append(_single(f"/World/rooms/{room.name}/{spec.name}_{k}", spec.name, m, spec.color, attrs))
                    break
        return out

    def _object_mesh(self, spec) -> trimesh.Trimesh:
        key = "object:" + spec.name
        if key not in self.mesh_cache:
            self.mesh_cache[key] = meshes.object_mesh(spec)
        return self.mesh_cache[key]

    # --- all together -------------------------------------------------------------------------

    def build(self) -> HomeLayout | None:
        if not self._floor_plan() or not self._doorways():
            return None
        self.grids: dict[int, _RoomGrid] = {}
        for room in self.rooms:
            if not self._furnish(room):
                return None
        if not self._place_people():
            return None
        structure = self._structure_instances()
        people = self._people_instances()
        furniture = self._furniture_instances()
        obstacles = self._geometry(structure + furniture + people)
        grid = build_free_space(obstacles, self.cfg.robot_radius_m, self.cfg.robot_height_m)
        start = self._start_region(grid)
        if start is None:
            return None
        reachable = grid.reachable_from(start.mean(axis=0, keepdims=True))
        if not self._viewpoints(grid, reachable):
            return None
        roomy = build_free_space(obstacles, self.cfg.route_clearance_m, self.cfg.robot_height_m)
        assert roomy.free.shape == grid.free.shape  # same bounds and cells, another radius
        roomy_reach = roomy.reachable_from(start.mean(axis=0, keepdims=True))
        for it in self.items:
            if it.is_receptacle and not any(roomy_reach[tuple(roomy.world_to_cell(np.array(v[:2])))]
                                            for v in it.viewpoints):
                return None
        centers = grid.cell_to_world(np.stack(np.indices(grid.free.shape), -1))
        reach_pts = centers[reachable & roomy_reach]

        def served(a: HumanAnchor) -> bool:
            return bool(np.any(np.hypot(reach_pts[:, 0] - a.x, reach_pts[:, 1] - a.y) <= self.cfg.person_reach_m))

        if not all(served(p.spot) for p in self.people):
            return None
        # Alternative (standing) anchors must be free for a person and reachable.
        alts = [a for a in self.alternative_anchors if served(a) and grid.is_free_w(np.array([a.x, a.y]))]
        for room in self.rooms:  # every room reachable
            ilo, ihi = room.interior()
            inside = ((reach_pts[:, 0] > ilo[0]) & (reach_pts[:, 0] < ihi[0])
                      & (reach_pts[:, 1] > ilo[1]) & (reach_pts[:, 1] < ihi[1]))
            if not inside.any():
                return None
        furniture = self._furniture_instances()  # now with viewpoints
        objects = self._objects()
        # Stage order: structure, then each room's furniture and objects, then people.
        by_room: dict[str, list[PlacedInstance]] = {}
        for inst in furniture + objects:
            by_room.setdefault(inst.attributes["room"], []).append(inst)
        rooms_part = [inst for room in self.rooms for inst in by_room.get(room.name, [])]
        instances = structure + rooms_part + people
        anchors = tuple(p.spot for p in self.people) + tuple(alts)
        return HomeLayout(self.name, self.seed, tuple(self.rooms), tuple(self.doors), tuple(instances), anchors,
                          start, len(self.people), self.cfg)


# ---------------------------------------------------------------------------------------------


def _line_of_sight(grid: FreeSpaceGrid, points: np.ndarray, rect) -> np.ndarray:
    """(N,) bool: nothing blocks the straight line from each point to the nearest point of
    ``rect`` (the last 8 cm, where the receptacle's own cells begin, excepted)."""
    if len(points) == 0 or grid.blocked is None:
        return np.ones(len(points), bool)
    q = np.stack([np.clip(points[:, 0], rect[0], rect[2]), np.clip(points[:, 1], rect[1], rect[3])], 1)
    seg = q - points
    length = np.linalg.norm(seg, axis=1, keepdims=True)
    t = np.linspace(0.0, 1.0, 24)[None, :, None]
    usable = (length[:, None] * t) <= (length[:, None] - 0.08)  # (N, 24, 1)
    samples = points[:, None] + t * seg[:, None]
    cells = grid.world_to_cell(samples)
    h, w = grid.blocked.shape
    hit = grid.blocked[np.clip(cells[..., 0], 0, h - 1), np.clip(cells[..., 1], 0, w - 1)]
    return ~np.any(hit & usable[..., 0], axis=1)


def _faces_tv(seat: _Item, here: list[_Item]) -> bool:
    """Does the seat face a TV stand in its room (within about 70 degrees)?"""
    fx, fy = _rotate_xy(0.0, -1.0, seat.yaw)  # the seat's front direction
    for it in here:
        if it.spec.name == "tv_stand":
            dx, dy = it.x - seat.x, it.y - seat.y
            if (fx * dx + fy * dy) > 0.35 * np.hypot(dx, dy):
                return True
    return False


def _wrap(a: float) -> float:
    return float(np.round((a + np.pi) % (2 * np.pi) - np.pi, 6))


def _point_in(x, y, rect) -> bool:
    return rect[0] <= x <= rect[2] and rect[1] <= y <= rect[3]


def _part(name: str, mesh: trimesh.Trimesh, color) -> Part:
    return Part(name, np.asarray(mesh.vertices, np.float32), np.asarray(mesh.faces, np.int32),
                tuple(float(c) for c in color))


def _single(prim: str, class_name: str, mesh: trimesh.Trimesh, color, attrs=None) -> PlacedInstance:
    return PlacedInstance(prim, class_name, (_part(prim.rsplit("/", 1)[-1], mesh, color),), dict(attrs or {}))


def _tiled_quad(lo, hi, tile: float, z: float, facing_up: bool) -> trimesh.Trimesh:
    """A rectangle split into ~``tile``-sized squares (shared vertices)."""
    nx = max(1, round((hi[0] - lo[0]) / tile))
    ny = max(1, round((hi[1] - lo[1]) / tile))
    xs = np.linspace(lo[0], hi[0], nx + 1)
    ys = np.linspace(lo[1], hi[1], ny + 1)
    gx, gy = np.meshgrid(xs, ys)
    v = np.column_stack([gx.ravel(), gy.ravel(), np.full(gx.size, z)])
    i, j = np.meshgrid(np.arange(ny), np.arange(nx), indexing="ij")
    a = (i * (nx + 1) + j).ravel()
    b, c, d = a + 1, a + nx + 2, a + nx + 1
    if facing_up:
        f = np.concatenate([np.stack([a, b, c], 1), np.stack([a, c, d], 1)])
    else:
        f = np.concatenate([np.stack([a, c, b], 1), np.stack([a, d, c], 1)])
    return trimesh.Trimesh(vertices=v, faces=f, process=False)
