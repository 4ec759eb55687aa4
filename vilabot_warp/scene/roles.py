"""Roles for the labelled prims of a home that was not written by us.

Our homes label every prim with a catalogue class and author each receptacle's viewpoints and
each object's ``on_receptacle``. A home from elsewhere labels its prims in its own words
("table", "horizontal shelving", "woman") and authors neither. ``assign_roles`` gives such a
home what the skills need to draw episodes in it:

- people by their labels (person, human, man, woman, child, ...) -> class ``person``;
- a label that is a catalogue name in other spelling ("Couch", "chairs", "Kitchen Table") -> that
  class;
- a **receptacle** where a prim offers a surface the robot can reach: upward-facing triangles
  0.3-1.1 m above the floor covering at least ``min_surface_area_m2`` (a table top, a seat, a
  shelf board), whatever it is called;
- an **object** where a prim is small (no side over ``object_max_size_m``) and rests on a
  receptacle's surface (its bottom within ``rest_gap_m`` of that surface, its centre over it):
  ``on_receptacle`` is set to that receptacle's prim;
- structure that spells one of our structure classes ("Floor", "Walls") -> that class, role
  ``structure``; other structure (doors, windows, ...) and everything else keeps its label and
  no role.

A prim that gets a role under a label the catalogue does not know takes the catalogue class of
that role nearest in meaning (the sentence model's cosine of the label to the class's words;
for a receptacle, less ``height_weight`` x the gap between its surface height and the class's),
so every skill, the semantic channels and the goal embeddings work on it as on our own homes;
its own label stays in ``attributes["label"]`` and its role in ``attributes["role"]`` (the
planner plans with the home's own labels). Receptacles without viewpoints get them from the
free-space grid: free cells within ``viewpoint_far_m`` of the receptacle's footprint, on a
lattice of every other cell, reachable from the largest free region, with a clear line of
sight, facing the receptacle (as the generator makes ours).
"""

from __future__ import annotations

import dataclasses
import re
from dataclasses import dataclass

import numpy as np

from vilabot_warp.scene.catalog import (
    CLASS_ID,
    FURNITURE_BY_NAME,
    OBJECT_BY_NAME,
    OBJECTS,
    PERSON_CLASS,
    RECEPTACLE_BY_NAME,
    RECEPTACLES,
    STRUCTURE_CLASSES,
)
from vilabot_warp.scene.geometry import Instance, SceneGeometry

PERSON_WORDS = frozenset({"person", "people", "human", "humans", "man", "men", "woman", "women", "child",
                          "children", "kid", "kids", "boy", "girl", "baby", "toddler", "adult", "pedestrian",
                          "resident", "character", "mother", "father", "grandmother", "grandfather", "elder"})
STRUCTURE_WORDS = frozenset({"wall", "walls", "floor", "floors", "ceiling", "door", "doors", "doorway", "window",
                             "windows", "roof", "stair", "stairs", "staircase", "ground", "room", "beam", "frame",
                             "baseboard", "skirting", "rug", "carpet", "mat", "curtain", "curtains", "light",
                             "ceiling_light", "building", "house", "terrain", "sky"})
OBJECT, RECEPTACLE, PERSON = "object", "receptacle", "person"


@dataclass(frozen=True)
class RoleConfig:
    """Attributes (m, m^2):
        surface_min_m, surface_max_m: heights above the floor of a surface the arm reaches.
        min_surface_area_m2, min_surface_side_m: the least surface that makes a receptacle.
        object_max_size_m: the largest side of an object; rest_gap_m: how far its bottom may be
            from the surface it rests on.
        height_weight: a receptacle class's cosine less this x its surface-height gap (per m).
        robot_radius_m: the base radius the free-space grid is inflated by (robot.base).
        viewpoint_far_m, viewpoint_stride_cells, max_viewpoints: the viewpoint band.
    """

    surface_min_m: float = 0.3
    surface_max_m: float = 1.1
    min_surface_area_m2: float = 0.08
    min_surface_side_m: float = 0.2
    object_max_size_m: float = 0.75
    rest_gap_m: float = 0.08
    height_weight: float = 0.5
    robot_radius_m: float = 0.17
    viewpoint_far_m: float = 0.9
    viewpoint_stride_cells: int = 2
    max_viewpoints: int = 1024


def label_words(label: str) -> list[str]:
    """Lower-case words of a label ("HorizontalShelving_01" -> ["horizontal", "shelving"])."""
    spaced = re.sub(r"(?<=[a-z])(?=[A-Z])", " ", str(label))
    return [w for w in re.split(r"[^a-z]+", spaced.lower()) if w]


def catalogue_spelling(label: str) -> str | None:
    """The catalogue class a label spells in other words ("Couch", "chairs", "Kitchen Table")."""
    words = label_words(label)
    for candidate in ("_".join(words), "_".join(words[:-1] + [w[:-1] for w in words[-1:] if w.endswith("s")])):
        if candidate in CLASS_ID:
            return candidate
    return None


def _floor_z(scene: SceneGeometry) -> float:
    if "floor" in scene.class_names:
        mask = scene.face_class == scene.class_names.index("floor")
        if mask.any():
            return float(np.median(scene.vertices_w[scene.triangles[mask]][:, :, 2].max(axis=1)))
    return float(scene.vertices_w[:, 2].min())


def top_surface(scene: SceneGeometry, instance_id: int, floor_z: float, cfg: RoleConfig):
    """(height above the floor m, (xmin, ymin, xmax, ymax)) of the instance's largest reachable
    upward-facing surface, or None when it has none big enough."""
    tri = scene.vertices_w[scene.triangles[scene.face_instance == instance_id]].astype(np.float64)
    if len(tri) == 0:
        return None
    normal = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    area = 0.5 * np.linalg.norm(normal, axis=1)
    up = (normal[:, 2] > 0.9 * 2.0 * np.maximum(area, 1e-12))
    height = tri[:, :, 2].mean(axis=1) - floor_z
    keep = up & (height >= cfg.surface_min_m) & (height <= cfg.surface_max_m)
    if not keep.any():
        return None
    bands = np.round(height[keep] / 0.02).astype(int)
    best = max(set(bands.tolist()), key=lambda b: (area[keep][bands == b].sum(), b))
    chosen = tri[keep][bands == best]
    lo, hi = chosen[:, :, :2].reshape(-1, 2).min(axis=0), chosen[:, :, :2].reshape(-1, 2).max(axis=0)
    if area[keep][bands == best].sum() < cfg.min_surface_area_m2 or (hi - lo).min() < cfg.min_surface_side_m:
        return None
    return float(chosen[:, :, 2].mean() - floor_z), (float(lo[0]), float(lo[1]), float(hi[0]), float(hi[1]))


def _role_by_label(label: str) -> str | None:
    words = set(label_words(label))
    if words & PERSON_WORDS:
        return PERSON
    return "structure" if words & STRUCTURE_WORDS else None


def assign_roles(scene: SceneGeometry, cfg: RoleConfig = RoleConfig()) -> SceneGeometry:
    """``scene`` with roles, catalogue classes, viewpoints and supports filled in where the home
    lacks them (see the module docstring); a home of ours comes back unchanged."""
    floor_z = _floor_z(scene)
    known = set(CLASS_ID) - {PERSON_CLASS}
    renamed: dict[int, tuple[str, str]] = {}  # instance id -> (class, role)
    surfaces: dict[int, tuple[float, tuple]] = {}
    for inst in scene.instances:
        if inst.class_name in known or inst.class_name == PERSON_CLASS:
            continue
        role = _role_by_label(inst.class_name)
        spelled = catalogue_spelling(inst.class_name)
        if role == PERSON:
            renamed[inst.id] = (PERSON_CLASS, PERSON)
        elif spelled in STRUCTURE_CLASSES:
            # "Floor", "Walls": our own structure class in other words, so that what keys on it
            # (the floor's height, the materials of the rendered RGB, a segmenter's answers) finds it.
            renamed[inst.id] = (spelled, "structure")
        elif spelled is not None and role != "structure":
            renamed[inst.id] = (spelled, RECEPTACLE if spelled in RECEPTACLE_BY_NAME else
                                OBJECT if spelled in OBJECT_BY_NAME else "furniture")
        elif role is None:
            surface = top_surface(scene, inst.id, floor_z, cfg)
            if surface is not None:
                surfaces[inst.id] = surface
                renamed[inst.id] = ("", RECEPTACLE)
    for inst in scene.instances:
        if inst.class_name in RECEPTACLE_BY_NAME or renamed.get(inst.id, ("", ""))[1] == RECEPTACLE:
            surfaces.setdefault(inst.id, top_surface(scene, inst.id, floor_z, cfg))
    supports = _supports(scene, surfaces, floor_z, cfg)
    for inst in scene.instances:
        if inst.id in supports and inst.id not in renamed and inst.class_name not in known \
                and _role_by_label(inst.class_name) is None:
            renamed[inst.id] = ("", OBJECT)
    _name_by_meaning(scene, renamed, surfaces, cfg)
    return _apply(scene, renamed, supports, floor_z, cfg)


def _supports(scene, surfaces, floor_z, cfg) -> dict[int, int]:
    """Object candidate id -> the receptacle id it rests on (small things on a surface)."""
    out = {}
    for inst in scene.instances:
        if inst.id in surfaces and surfaces[inst.id] is not None or inst.class_name in RECEPTACLE_BY_NAME \
                or "on_receptacle" in inst.attributes:
            continue
        size = inst.aabb_max - inst.aabb_min
        if size.max() > cfg.object_max_size_m or inst.class_name in STRUCTURE_CLASSES \
                or inst.class_name == PERSON_CLASS or inst.class_name in FURNITURE_BY_NAME:
            continue
        centre = 0.5 * (inst.aabb_min + inst.aabb_max)
        best, gap = 0, cfg.rest_gap_m
        for rid, surface in surfaces.items():
            if surface is None:
                continue
            height, (x0, y0, x1, y1) = surface
            d = abs(inst.aabb_min[2] - floor_z - height)
            if x0 <= centre[0] <= x1 and y0 <= centre[1] <= y1 and d <= gap:
                best, gap = rid, d
        if best:
            out[inst.id] = best
    return out


def _name_by_meaning(scene, renamed, surfaces, cfg: RoleConfig) -> None:
    """Fill in the catalogue class of each role given to a label the catalogue does not know."""
    todo = [i for i, (name, _) in renamed.items() if not name]
    if not todo:
        return
    from vilabot_warp.text.embedding import embed_texts

    labels = [" ".join(label_words(scene.instance(i).class_name)) or "thing" for i in todo]
    recs = [r.name.replace("_", " ") for r in RECEPTACLES]
    objs = [o.name.replace("_", " ") for o in OBJECTS]
    vectors = embed_texts(labels + recs + objs)
    label_v, rec_v, obj_v = vectors[:len(todo)], vectors[len(todo):len(todo) + len(recs)], vectors[len(todo) + len(recs):]
    for k, i in enumerate(todo):
        role = renamed[i][1]
        if role == RECEPTACLE:
            sims = rec_v @ label_v[k]
            height = surfaces[i][0] if surfaces.get(i) else 0.0
            gaps = np.array([min(abs(height - h) for h in r.surface_heights) for r in RECEPTACLES])
            name = RECEPTACLES[int(np.argmax(sims - cfg.height_weight * gaps))].name
        else:
            name = OBJECTS[int(np.argmax(obj_v @ label_v[k]))].name
        renamed[i] = (name, role)


def _apply(scene, renamed, supports, floor_z, cfg) -> SceneGeometry:
    if not renamed and not supports and all(len(i.viewpoints_w) for i in scene.instances
                                            if i.class_name in RECEPTACLE_BY_NAME):
        return scene
    names = list(scene.class_names)
    class_of = {n: k for k, n in enumerate(names)}
    face_class = scene.face_class.copy()
    instances = []
    for inst in scene.instances:
        attributes = dict(inst.attributes)
        name = inst.class_name
        if inst.id in renamed:
            name, role = renamed[inst.id]
            attributes.update(label=inst.class_name, role=role)
        if inst.id in supports and "on_receptacle" not in attributes:
            attributes["on_receptacle"] = scene.instance(supports[inst.id]).prim
        if name not in class_of:
            class_of[name] = len(names)
            names.append(name)
        face_class[scene.face_instance == inst.id] = class_of[name]
        instances.append(dataclasses.replace(inst, class_name=name, class_id=class_of[name], attributes=attributes))
    out = dataclasses.replace(scene, instances=tuple(instances), class_names=tuple(names), face_class=face_class)
    return _with_viewpoints(out, cfg)


def _with_viewpoints(scene: SceneGeometry, cfg: RoleConfig) -> SceneGeometry:
    """Viewpoints for every receptacle that has none (see the module docstring)."""
    lacking = [i for i in scene.instances if i.class_name in RECEPTACLE_BY_NAME and len(i.viewpoints_w) == 0]
    if not lacking:
        return scene
    from scipy import ndimage

    from vilabot_warp.scene.free_space import build_free_space

    grid = build_free_space(scene, robot_radius_m=cfg.robot_radius_m, ignore_classes=(PERSON_CLASS,))
    labels, count = ndimage.label(grid.free, structure=np.ones((3, 3), bool))
    if count == 0:
        return scene
    largest = labels == (1 + int(np.argmax(ndimage.sum(grid.free, labels, range(1, count + 1)))))
    rows, cols = np.nonzero(largest)
    lattice = (rows % cfg.viewpoint_stride_cells == 0) & (cols % cfg.viewpoint_stride_cells == 0)
    cells = np.stack([rows[lattice], cols[lattice]], axis=1)
    centres = grid.cell_to_world(cells)
    replaced = {}
    for inst in lacking:
        replaced[inst.id] = _viewpoints_of(inst, grid, centres, cfg)
    return dataclasses.replace(scene, instances=tuple(
        dataclasses.replace(i, viewpoints_w=replaced[i.id]) if i.id in replaced else i for i in scene.instances))


def _viewpoints_of(inst: Instance, grid, centres: np.ndarray, cfg: RoleConfig) -> np.ndarray:
    """(K, 3) free poses (x, y, yaw facing the receptacle) in its band, with a clear view."""
    x0, y0 = inst.aabb_min[:2]
    x1, y1 = inst.aabb_max[:2]
    nearest = np.stack([np.clip(centres[:, 0], x0, x1), np.clip(centres[:, 1], y0, y1)], axis=1)
    dist = np.linalg.norm(centres - nearest, axis=1)
    keep = (dist > 0) & (dist <= cfg.viewpoint_far_m)
    points, targets = centres[keep], nearest[keep]
    if len(points) and grid.blocked is not None:
        # Nothing blocks the line to the receptacle but the receptacle's own edge (last 8 cm).
        t = np.linspace(0.0, 1.0, 24)[None, :, None]
        seg = targets - points
        length = np.linalg.norm(seg, axis=1)[:, None, None]
        samples = points[:, None] + t * seg[:, None]
        rc = grid.world_to_cell(samples)
        h, w = grid.blocked.shape
        hit = grid.blocked[np.clip(rc[..., 0], 0, h - 1), np.clip(rc[..., 1], 0, w - 1)]
        clear = ~np.any(hit & ((length * t)[..., 0] <= length[..., 0] - 0.08), axis=1)
        points, targets = points[clear], targets[clear]
    points, targets = points[: cfg.max_viewpoints], targets[: cfg.max_viewpoints]
    yaw = np.arctan2(targets[:, 1] - points[:, 1], targets[:, 0] - points[:, 0])
    return np.concatenate([points, yaw[:, None]], axis=1).astype(np.float32).reshape(-1, 3)
