"""Homes made of axis-aligned boxes: analytic test scenes and a stand-in benchmark home.

Not a scene generator (that is ``vilabot_warp.scene.generator``): just enough labelled geometry,
with exact answers, to test and benchmark the sensors on.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from vilabot_warp.scene.catalog import CLASS_ID, CLASS_NAMES
from vilabot_warp.scene.geometry import Instance, SceneGeometry

#: The 12 outward, counter-clockwise triangles of a unit box, as corner indices (bit 0 = x, 1 = y, 2 = z).
_BOX_TRIANGLES = np.array([
    [0, 2, 3], [0, 3, 1],  # z-
    [4, 5, 7], [4, 7, 6],  # z+
    [0, 1, 5], [0, 5, 4],  # y-
    [2, 6, 7], [2, 7, 3],  # y+
    [0, 4, 6], [0, 6, 2],  # x-
    [1, 3, 7], [1, 7, 5],  # x+
], np.int32)


@dataclass(frozen=True)
class Box:
    """One labelled box: class name, (3,) min and max corner, m; ``subdivide`` splits each face n x n."""

    class_name: str
    lo: tuple[float, float, float]
    hi: tuple[float, float, float]
    subdivide: int = 1


def box_mesh(lo, hi, subdivide: int = 1) -> tuple[np.ndarray, np.ndarray]:
    """(V, 3) float32 vertices and (T, 3) int32 outward triangles of a box."""
    lo = np.asarray(lo, np.float64)
    hi = np.asarray(hi, np.float64)
    if subdivide <= 1:
        corners = np.array([[hi[0] if i & 1 else lo[0], hi[1] if i & 2 else lo[1], hi[2] if i & 4 else lo[2]]
                            for i in range(8)])
        return corners.astype(np.float32), _BOX_TRIANGLES.copy()
    verts, tris = [], []
    n = subdivide
    g = np.linspace(0.0, 1.0, n + 1)
    for axis in range(3):
        a, b = (axis + 1) % 3, (axis + 2) % 3
        for side in (0, 1):
            uu, vv = np.meshgrid(g, g, indexing="ij")
            p = np.zeros((n + 1, n + 1, 3))
            p[..., axis] = hi[axis] if side else lo[axis]
            p[..., a] = lo[a] + uu * (hi[a] - lo[a])
            p[..., b] = lo[b] + vv * (hi[b] - lo[b])
            base = sum(v.shape[0] for v in verts)
            verts.append(p.reshape(-1, 3))
            idx = np.arange((n + 1) * (n + 1)).reshape(n + 1, n + 1) + base
            q0, q1, q2, q3 = idx[:-1, :-1], idx[1:, :-1], idx[1:, 1:], idx[:-1, 1:]
            # (a, b, axis) is right-handed: CCW in (a, b) faces +axis.
            t = np.stack([np.stack([q0, q1, q2], -1), np.stack([q0, q2, q3], -1)], 0).reshape(-1, 3)
            tris.append(t if side else t[:, [0, 2, 1]])
    return np.concatenate(verts).astype(np.float32), np.concatenate(tris).astype(np.int32)


def box_scene(boxes: Sequence[Box], name: str = "boxes",
              class_names: tuple[str, ...] = CLASS_NAMES) -> SceneGeometry:
    """A SceneGeometry with one instance per box (ids 1..N in order)."""
    verts, tris, fcls, finst, instances = [], [], [], [], []
    offset = 0
    for i, box in enumerate(boxes):
        v, t = box_mesh(box.lo, box.hi, box.subdivide)
        cid = class_names.index(box.class_name) if box.class_name in class_names else CLASS_ID["unlabeled"]
        verts.append(v)
        tris.append(t + offset)
        offset += v.shape[0]
        fcls.append(np.full(t.shape[0], cid, np.int32))
        finst.append(np.full(t.shape[0], i + 1, np.int32))
        instances.append(Instance(id=i + 1, prim=f"/World/{box.class_name}_{i}", class_name=box.class_name,
                                  class_id=cid, aabb_min=np.asarray(box.lo, np.float64),
                                  aabb_max=np.asarray(box.hi, np.float64)))
    if not boxes:
        verts, tris = [np.zeros((0, 3), np.float32)], [np.zeros((0, 3), np.int32)]
        fcls, finst = [np.zeros(0, np.int32)], [np.zeros(0, np.int32)]
    return SceneGeometry(name=name, vertices_w=np.concatenate(verts), triangles=np.concatenate(tris),
                         face_class=np.concatenate(fcls), face_instance=np.concatenate(finst),
                         class_names=class_names, instances=tuple(instances))


def room_boxes(size=(6.0, 5.0, 2.6), wall=0.1) -> list[Box]:
    """A closed room: floor, ceiling, four walls (inner faces at 0..size)."""
    sx, sy, sz = size
    return [
        Box("floor", (-wall, -wall, -wall), (sx + wall, sy + wall, 0.0)),
        Box("ceiling", (-wall, -wall, sz), (sx + wall, sy + wall, sz + wall)),
        Box("wall", (-wall, 0.0, 0.0), (0.0, sy, sz)),
        Box("wall", (sx, 0.0, 0.0), (sx + wall, sy, sz)),
        Box("wall", (0.0, -wall, 0.0), (sx, 0.0, sz)),
        Box("wall", (0.0, sy, 0.0), (sx, sy + wall, sz)),
    ]


def furnished_room(seed: int = 0, num_objects: int = 6) -> SceneGeometry:
    """A room with furniture boxes, objects on them, and a person: structure for tests."""
    rng = np.random.default_rng(seed)
    boxes = room_boxes()
    boxes += [
        Box("counter", (0.0, 0.0, 0.0), (1.8, 0.6, 0.9)),
        Box("couch", (3.5, 4.1, 0.0), (5.5, 5.0, 0.85)),
        Box("dining_table", (2.0, 2.0, 0.7), (3.8, 2.9, 0.75)),
        Box("shelf", (5.6, 1.0, 0.0), (6.0, 2.2, 1.8)),
        Box("bed", (0.2, 3.0, 0.0), (2.2, 4.9, 0.55)),
    ]
    tops = [((0.1, 0.05), (1.7, 0.5), 0.9), ((2.1, 2.1), (3.7, 2.8), 0.75)]
    objects = ("apple", "cup", "book", "bowl", "banana", "bottle")
    objects = tuple(o for o in objects if o in CLASS_NAMES) or ("unlabeled",)
    for k in range(num_objects):
        (x0, y0), (x1, y1), z = tops[k % len(tops)]
        x = rng.uniform(x0, x1 - 0.12)
        y = rng.uniform(y0, y1 - 0.12)
        boxes.append(Box(objects[k % len(objects)], (x, y, z), (x + 0.1, y + 0.08, z + rng.uniform(0.06, 0.2))))
    boxes.append(Box("person", (4.3, 1.0, 0.0), (4.75, 1.3, 1.75)))
    return box_scene(boxes, name=f"furnished_room_{seed}")


def synthetic_home(seed: int = 0, rooms=(3, 2), room_size=(5.0, 4.0), subdivide: int = 5) -> SceneGeometry:
    """A stand-in home: a grid of box rooms with walls (door gaps), furniture, objects, people.

    Faces are split ``subdivide`` x ``subdivide`` so the triangle count is like a meshed home's
    (about 30k with the defaults). Used by the benchmark when no generated home is at hand.
    """
    rng = np.random.default_rng(seed)
    nx, ny = rooms
    sx, sy = room_size
    h, t = 2.6, 0.1
    boxes = [Box("floor", (0, 0, -t), (nx * sx, ny * sy, 0), subdivide * 2),
             Box("ceiling", (0, 0, h), (nx * sx, ny * sy, h + t), subdivide * 2)]
    # Walls on the grid lines, each with a 1 m door gap in the middle of interior walls.
    for i in range(nx + 1):
        for j in range(ny):
            y0, y1 = j * sy, (j + 1) * sy
            x = i * sx
            if 0 < i < nx:
                m = 0.5 * (y0 + y1)
                boxes += [Box("wall", (x - t / 2, y0, 0), (x + t / 2, m - 0.5, h), subdivide),
                          Box("wall", (x - t / 2, m + 0.5, 0), (x + t / 2, y1, h), subdivide),
                          Box("door_frame", (x - t / 2, m - 0.5, 2.0), (x + t / 2, m + 0.5, h), subdivide)]
            else:
                boxes.append(Box("wall", (x - t / 2, y0, 0), (x + t / 2, y1, h), subdivide))
    for j in range(ny + 1):
        for i in range(nx):
            x0, x1 = i * sx, (i + 1) * sx
            y = j * sy
            if 0 < j < ny:
                m = 0.5 * (x0 + x1)
                boxes += [Box("wall", (x0, y - t / 2, 0), (m - 0.5, y + t / 2, h), subdivide),
                          Box("wall", (m + 0.5, y - t / 2, 0), (x1, y + t / 2, h), subdivide),
                          Box("door_frame", (m - 0.5, y - t / 2, 2.0), (m + 0.5, y + t / 2, h), subdivide)]
            else:
                boxes.append(Box("wall", (x0, y - t / 2, 0), (x1, y + t / 2, h), subdivide))
    furniture = ("counter", "couch", "dining_table", "shelf", "bed", "cabinet", "chair", "fridge")
    furniture = tuple(f for f in furniture if f in CLASS_NAMES)
    objects = tuple(o for o in ("apple", "cup", "book", "bowl", "banana", "mug", "soda_can") if o in CLASS_NAMES)
    for i in range(nx):
        for j in range(ny):
            ox, oy = i * sx, j * sy
            for k in range(6):
                w, d, hh = rng.uniform(0.4, 1.8), rng.uniform(0.4, 0.9), rng.uniform(0.4, 1.9)
                x, y = ox + rng.uniform(0.2, sx - w - 0.2), oy + rng.uniform(0.2, sy - d - 0.2)
                boxes.append(Box(furniture[k % len(furniture)], (x, y, 0), (x + w, y + d, hh), subdivide))
                # Table-like legs under every other piece: thin boxes, many small triangles.
                for lx, ly in ((x, y), (x + w - 0.05, y), (x, y + d - 0.05), (x + w - 0.05, y + d - 0.05)):
                    if k % 2:
                        boxes.append(Box(furniture[k % len(furniture)], (lx, ly, -0.0), (lx + 0.05, ly + 0.05, 0.02),
                                         max(1, subdivide // 2)))
                for _ in range(2):
                    px, py = x + rng.uniform(0, w - 0.1), y + rng.uniform(0, d - 0.1)
                    boxes.append(Box(objects[rng.integers(len(objects))], (px, py, hh),
                                     (px + 0.08, py + 0.08, hh + rng.uniform(0.05, 0.25)), max(1, subdivide // 2)))
            px, py = ox + rng.uniform(1, sx - 1), oy + rng.uniform(1, sy - 1)
            boxes.append(Box("person", (px, py, 0), (px + 0.45, py + 0.3, 1.7), subdivide))
    return box_scene(boxes, name=f"synthetic_home_{seed}")


def tile_scene(scene: SceneGeometry, copies_x: int, copies_y: int = 1) -> SceneGeometry:
    """The home repeated on a grid (for bigger benchmark meshes); instance ids renumbered."""
    lo, hi = scene.bounds_w()
    step = hi - lo
    verts, tris, fcls, finst, instances = [], [], [], [], []
    n_inst = scene.num_instances
    for k, (i, j) in enumerate((i, j) for i in range(copies_x) for j in range(copies_y)):
        shift = np.array([i * step[0], j * step[1], 0.0], np.float32)
        verts.append(scene.vertices_w + shift)
        tris.append(scene.triangles + k * scene.vertices_w.shape[0])
        fcls.append(scene.face_class)
        finst.append(np.where(scene.face_instance > 0, scene.face_instance + k * n_inst, 0))
        for inst in scene.instances:
            instances.append(Instance(id=inst.id + k * n_inst, prim=f"{inst.prim}_{k}", class_name=inst.class_name,
                                      class_id=inst.class_id, aabb_min=inst.aabb_min + shift,
                                      aabb_max=inst.aabb_max + shift))
    return SceneGeometry(name=f"{scene.name}_x{copies_x * copies_y}", vertices_w=np.concatenate(verts),
                         triangles=np.concatenate(tris).astype(np.int32), face_class=np.concatenate(fcls),
                         face_instance=np.concatenate(finst).astype(np.int32), class_names=scene.class_names,
                         instances=tuple(instances))
