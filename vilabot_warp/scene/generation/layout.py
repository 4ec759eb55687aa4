"""What a generated home is made of: its knobs (``HomeConfig``), rooms, doors, labelled instances,
human anchors, and the finished ``HomeLayout`` that the USD writer writes.

These are plain frozen records; the stages that fill them live beside this module (see the
package docstring). ``HomeLayout.scene_geometry`` gives the same ``SceneGeometry`` that loading the
written ``.usda`` gives.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field

import numpy as np
import trimesh

from vilabot_warp.scene import meshes
from vilabot_warp.scene.catalog import CLASS_ID, CLASS_NAMES
from vilabot_warp.scene.geometry import Instance, SceneGeometry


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


def part_of(name: str, mesh: trimesh.Trimesh, color) -> Part:
    """A ``Part`` from a world-frame mesh."""
    return Part(name, np.asarray(mesh.vertices, np.float32), np.asarray(mesh.faces, np.int32),
                tuple(float(c) for c in color))


def single_instance(prim: str, class_name: str, mesh: trimesh.Trimesh, color, attrs=None) -> PlacedInstance:
    """A one-mesh instance whose part is named after the prim's last element."""
    return PlacedInstance(prim, class_name, (part_of(prim.rsplit("/", 1)[-1], mesh, color),), dict(attrs or {}))
