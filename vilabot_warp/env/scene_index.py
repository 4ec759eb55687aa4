"""SceneIndex: one home's lookup tables for drawing episodes (numpy; used at reset, not per step).

Wraps a ``SceneGeometry`` and its ``FreeSpaceGrid`` (``vilabot_warp.scene.free_space``): who the
people are, which objects rest on which receptacles, the receptacles' viewpoints, free start
cells, and geodesic distance maps (cached by key, since many episodes share a goal).
"""

from __future__ import annotations

import numpy as np

from vilabot_warp.env.task import NoEpisode
from vilabot_warp.scene.catalog import (
    CLASS_ID,
    FURNITURE_BY_NAME,
    OBJECT_BY_NAME,
    PERSON_CLASS,
    RECEPTACLE_BY_NAME,
)
from vilabot_warp.scene.geometry import SceneGeometry

#: Classes an arm motion may not push the gripper point into.
ARM_BLOCKING = frozenset(RECEPTACLE_BY_NAME) | frozenset(FURNITURE_BY_NAME) | {PERSON_CLASS}


def part_boxes(scene: SceneGeometry, instance_id: int) -> np.ndarray:
    """(K, 2, 3) min/max corners of each connected piece of an instance's mesh (a person's
    limbs, torso, head), m: a person's one bounding box spans their outstretched arms and
    knees, and would refuse a hand-over anywhere near them."""
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import connected_components

    tris = scene.triangles[scene.face_instance == instance_id]
    if len(tris) == 0:
        return np.zeros((0, 2, 3), np.float32)
    verts, local = np.unique(tris.reshape(-1), return_inverse=True)
    local = local.reshape(-1, 3)
    rows = np.concatenate([local[:, 0], local[:, 1]])
    cols = np.concatenate([local[:, 1], local[:, 2]])
    graph = coo_matrix((np.ones(len(rows)), (rows, cols)), shape=(len(verts), len(verts)))
    count, label = connected_components(graph, directed=False)
    pts = scene.vertices_w[verts]
    return np.stack([np.stack([pts[label == k].min(axis=0), pts[label == k].max(axis=0)])
                     for k in range(count)]).astype(np.float32)


def grid_arrays(grid) -> tuple[np.ndarray, np.ndarray, float]:
    """(free (H, W) bool, origin (2,) world xy of cell (0, 0)'s corner, cell size m) of a grid."""
    free = np.asarray(grid.free, bool)
    origin = np.asarray(grid.origin_w, np.float64).reshape(-1)[:2]
    return free, origin, float(grid.cell_m)


class SceneIndex:
    """Lookup tables of one home.

    Args:
        scene: the home.
        grid: its free-space grid (``free``, ``origin_w``, ``cell_m``, ``geodesic_distance``).
        index: the home's position in the env's scene list.
    """

    def __init__(self, scene: SceneGeometry, grid, index: int):
        self.scene = scene
        self.grid = grid
        self.index = index
        self.free, self.origin, self.cell_m = grid_arrays(grid)
        n = scene.num_instances + 1
        self.center = np.zeros((n, 3), np.float32)
        self.aabb = np.zeros((n, 2, 3), np.float32)
        self.class_of = np.zeros(n, np.int64)
        self.arm_blocking = np.zeros(n, bool)
        for inst in scene.instances:
            self.center[inst.id] = 0.5 * (inst.aabb_min + inst.aabb_max)
            self.aabb[inst.id] = (inst.aabb_min, inst.aabb_max)
            self.class_of[inst.id] = CLASS_ID.get(inst.class_name, CLASS_ID["unlabeled"])
            self.arm_blocking[inst.id] = inst.class_name in ARM_BLOCKING
        self.people = np.array([i.id for i in scene.instances if i.class_name == PERSON_CLASS], np.int64)
        # What the gripper point may not enter: arm-blocking furniture by its box, people by
        # the boxes of their body parts.
        people = set(self.people.tolist())
        boxes = [self.aabb[i][None] for i in range(n) if self.arm_blocking[i] and i not in people]
        boxes += [part_boxes(scene, int(p)) for p in self.people]
        self.arm_boxes = np.concatenate(boxes) if boxes else np.zeros((0, 2, 3), np.float32)
        self.receptacles = np.array([i.id for i in scene.instances
                                     if i.class_name in RECEPTACLE_BY_NAME and len(i.viewpoints_w)], np.int64)
        by_prim = {i.prim: i.id for i in scene.instances}
        self.objects, self.object_on = [], {}
        for inst in scene.instances:
            if inst.class_name not in OBJECT_BY_NAME:
                continue
            rec = by_prim.get(str(inst.attributes.get("on_receptacle", "")), 0) or self._support_of(inst)
            if rec and len(scene.instance(rec).viewpoints_w):
                self.objects.append(inst.id)
                self.object_on[inst.id] = rec
        self.objects = np.array(self.objects, np.int64)
        self.anchors = np.asarray(scene.human_anchors_w, np.float32).reshape(-1, 4)
        self._start_cells = self._free_cells_in(scene.robot_start_region_w)
        self._all_cells = np.argwhere(self.free)
        self._geo_cache: dict[str, np.ndarray] = {}

    # ---- lookups -------------------------------------------------------------------------------
    def class_name(self, instance_id: int) -> str:
        return self.scene.instance(int(instance_id)).class_name

    def viewpoints(self, instance_id: int) -> np.ndarray:
        """(K, 3) rows (x, y, yaw) of a receptacle's viewpoints."""
        return np.asarray(self.scene.instance(int(instance_id)).viewpoints_w, np.float32).reshape(-1, 3)

    def instances_of_class(self, class_name: str) -> np.ndarray:
        return np.array([i.id for i in self.scene.instances if i.class_name == class_name], np.int64)

    def cell_center(self, rc: np.ndarray) -> np.ndarray:
        """(..., 2) world xy of cell centres ``rc`` (..., 2) rows (row, col)."""
        return np.stack([self.origin[0] + (rc[..., 1] + 0.5) * self.cell_m,
                         self.origin[1] + (rc[..., 0] + 0.5) * self.cell_m], axis=-1)

    def is_free(self, xy: np.ndarray) -> np.ndarray:
        rc = np.floor((np.asarray(xy)[..., ::-1] - self.origin[::-1]) / self.cell_m).astype(np.int64)
        h, w = self.free.shape
        inside = (rc[..., 0] >= 0) & (rc[..., 0] < h) & (rc[..., 1] >= 0) & (rc[..., 1] < w)
        rc = np.clip(rc, 0, [h - 1, w - 1])
        return inside & self.free[rc[..., 0], rc[..., 1]]

    def geodesic(self, goals_w: np.ndarray, key: str) -> np.ndarray:
        """(H, W) float32 geodesic distance (m) to the nearest of ``goals_w`` (G, 2); cached by key."""
        if key not in self._geo_cache:
            if len(self._geo_cache) > 256:
                self._geo_cache.clear()
            goals = np.asarray(goals_w, np.float64).reshape(-1, 2)
            self._geo_cache[key] = np.asarray(self.grid.geodesic_distance(goals), np.float32)
        return self._geo_cache[key]

    def distance_at(self, geo: np.ndarray, xy: np.ndarray) -> float:
        rc = np.floor((np.asarray(xy)[::-1] - self.origin[::-1]) / self.cell_m).astype(np.int64)
        h, w = geo.shape
        if not (0 <= rc[0] < h and 0 <= rc[1] < w):
            return float("inf")
        return float(geo[rc[0], rc[1]])

    # ---- sampling ------------------------------------------------------------------------------
    def sample_start(self, rng: np.random.Generator, geo: np.ndarray | None = None,
                     min_distance_m: float = 0.0, tries: int = 64) -> tuple[np.ndarray, float]:
        """A free base pose (xy (2,), yaw) in the start region (anywhere free if that is empty),
        from which the goal of ``geo`` is reachable and at least ``min_distance_m`` away."""
        cells = self._start_cells if len(self._start_cells) else self._all_cells
        if len(cells) == 0:
            raise RuntimeError(f"home {self.scene.name!r} has no free cell for the robot")
        best = None
        for _ in range(tries):
            rc = cells[rng.integers(len(cells))]
            xy = self.cell_center(rc.astype(np.float64))
            yaw = float(rng.uniform(-np.pi, np.pi))
            if geo is None:
                return xy.astype(np.float32), yaw
            d = self.distance_at(geo, xy)
            if np.isfinite(d) and d >= min_distance_m:
                return xy.astype(np.float32), yaw
            if np.isfinite(d) and best is None:
                best = (xy.astype(np.float32), yaw)
        if best is not None:
            return best
        raise NoEpisode(f"home {self.scene.name!r}: no start cell reaches the goal")

    def _free_cells_in(self, region: np.ndarray) -> np.ndarray:
        region = np.asarray(region, np.float64).reshape(2, 2)
        cells = np.argwhere(self.free)
        if not np.any(region[1] > region[0]) or len(cells) == 0:
            return cells
        xy = self.cell_center(cells.astype(np.float64))
        keep = np.all((xy >= region[0]) & (xy <= region[1]), axis=1)
        return cells[keep]

    def _support_of(self, inst) -> int:
        """The receptacle under an object without an ``on_receptacle`` attribute (0 if none)."""
        c = 0.5 * (inst.aabb_min + inst.aabb_max)
        best, best_gap = 0, 0.15
        for r in self.scene.instances:
            if r.class_name not in RECEPTACLE_BY_NAME:
                continue
            if r.aabb_min[0] <= c[0] <= r.aabb_max[0] and r.aabb_min[1] <= c[1] <= r.aabb_max[1]:
                gap = abs(inst.aabb_min[2] - r.aabb_max[2])
                if gap < best_gap:
                    best, best_gap = r.id, gap
        return best
