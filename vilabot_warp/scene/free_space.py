"""The 2-D free-space grid of a robot footprint, and geodesic distance over it.

``build_free_space`` works for any ``SceneGeometry`` (ours or loaded from anyone's USD): every
triangle whose z-range meets the slab (floor + 0.02 m, floor + robot height) blocks the cells its
xy projection covers; triangles lying on the floor mark where the floor is. A cell is free when
there is floor under it and its centre is at least ``robot_radius + cell/2`` from the centre of
every blocked cell, i.e. the robot's *centre* may be there (obstacles inflated by the radius,
rounded towards caution by half a cell).

Cells are indexed (row, col): row along +y, col along +x; cell (0, 0) has its lower-left corner
at ``origin_w``.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np
from scipy import ndimage
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import dijkstra

from vilabot_warp.conventions import GRID_CELL_M
from vilabot_warp.scene.geometry import SceneGeometry

#: Triangles this close above the floor are floor, not obstacles (m).
FLOOR_TOLERANCE_M = 0.02


@dataclass(frozen=True, eq=False)
class FreeSpaceGrid:
    """Where a robot's centre may be, on a regular grid over the home.

    Attributes:
        free: (H, W) bool, True where the robot centre fits (row = y, col = x).
        origin_w: (2,) float64 world (x, y) of the lower-left corner of cell (0, 0), m.
        cell_m: cell size, m.
        robot_radius_m: the footprint radius the obstacles were inflated by, m.
        blocked: (H, W) bool, cells an obstacle touches (not inflated).
        floor_z_m: height of the floor the slab was measured from, m.
    """

    free: np.ndarray
    origin_w: np.ndarray
    cell_m: float = GRID_CELL_M
    robot_radius_m: float = 0.17
    blocked: np.ndarray | None = None
    floor_z_m: float = 0.0

    @property
    def shape(self) -> tuple[int, int]:
        return self.free.shape

    def world_to_cell(self, points_w: np.ndarray) -> np.ndarray:
        """(..., 2) world xy (m) -> (..., 2) int64 (row, col); may lie outside the grid."""
        p = np.asarray(points_w, np.float64)
        col = np.floor((p[..., 0] - self.origin_w[0]) / self.cell_m)
        row = np.floor((p[..., 1] - self.origin_w[1]) / self.cell_m)
        return np.stack([row, col], axis=-1).astype(np.int64)

    def cell_to_world(self, cells: np.ndarray) -> np.ndarray:
        """(..., 2) (row, col) -> (..., 2) world xy of the cell centres, m."""
        c = np.asarray(cells, np.float64)
        x = self.origin_w[0] + (c[..., 1] + 0.5) * self.cell_m
        y = self.origin_w[1] + (c[..., 0] + 0.5) * self.cell_m
        return np.stack([x, y], axis=-1)

    def in_grid(self, cells: np.ndarray) -> np.ndarray:
        c = np.asarray(cells)
        h, w = self.free.shape
        return (c[..., 0] >= 0) & (c[..., 0] < h) & (c[..., 1] >= 0) & (c[..., 1] < w)

    def is_free_w(self, points_w: np.ndarray) -> np.ndarray:
        """(..., 2) world xy -> (...) bool: may the robot centre be there (False off the grid)."""
        cells = self.world_to_cell(points_w)
        inside = self.in_grid(cells)
        h, w = self.free.shape
        r = np.clip(cells[..., 0], 0, h - 1)
        c = np.clip(cells[..., 1], 0, w - 1)
        return inside & self.free[r, c]

    def reachable_from(self, points_w: np.ndarray) -> np.ndarray:
        """(H, W) bool: free cells connected (8-neighbours) to any free cell under ``points_w``."""
        labels = self._components
        cells = self.world_to_cell(np.asarray(points_w, np.float64).reshape(-1, 2))
        cells = cells[self.in_grid(cells)]
        ids = np.unique(labels[cells[:, 0], cells[:, 1]])
        ids = ids[ids > 0]
        return np.isin(labels, ids)

    # --- geodesic distance -------------------------------------------------------------------

    @cached_property
    def _components(self) -> np.ndarray:
        labels, _ = ndimage.label(self.free, structure=np.ones((3, 3), bool))
        return labels

    @cached_property
    def _graph(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """CSR arrays (indptr, indices, data) of the 8-connected free-cell graph and the
        node id of every cell (-1 where not free). Diagonal moves need both side cells free,
        so paths never cut an obstacle's corner."""
        free = self.free
        h, w = free.shape
        node = np.full((h, w), -1, np.int64)
        node[free] = np.arange(int(free.sum()))
        moves = ((0, 1), (1, 0), (1, 1), (1, -1), (0, -1), (-1, 0), (-1, -1), (-1, 1))
        ok = np.empty((h, w, 8), bool)
        dst_all = np.empty((h, w, 8), np.int64)
        for k, (dr, dc) in enumerate(moves):
            # ok[r, c, k]: (r, c) and (r + dr, c + dc) both free (and, diagonally, both side cells).
            ok[..., k] = free & _shifted(free, dr, dc)
            if dr and dc:
                ok[..., k] &= _shifted(free, dr, 0) & _shifted(free, 0, dc)
            dst_all[..., k] = _shifted_int(node, dr, dc)
        step = self.cell_m * np.array([np.sqrt(2.0) if dr and dc else 1.0 for dr, dc in moves])
        ok_f, dst_f = ok[free], dst_all[free]  # (N, 8), rows in node order: already CSR order
        dst = dst_f[ok_f]
        cost = np.broadcast_to(step, ok_f.shape)[ok_f]
        n = len(ok_f)
        indptr = np.zeros(n + 2, np.int64)  # one extra row: the per-call super source
        indptr[1:n + 1] = np.cumsum(ok_f.sum(axis=1))
        indptr[n + 1] = indptr[n]
        return indptr, dst, cost, node

    @cached_property
    def _nearest_free(self) -> tuple[np.ndarray, np.ndarray]:
        """For every cell, the (row, col) of the nearest free cell."""
        _, idx = ndimage.distance_transform_edt(~self.free, return_indices=True)
        return idx[0], idx[1]

    def geodesic_distance(self, goals_w: np.ndarray) -> np.ndarray:
        """(H, W) float32 shortest 8-connected path length (m) from each free cell to the nearest
        of ``goals_w`` (N, 2) world xy; inf where not free or unreachable.

        A goal on a non-free cell (an object on a table, a person) starts from its nearest free
        cell, with the straight-line distance to that cell added.
        """
        goals = np.asarray(goals_w, np.float64).reshape(-1, 2)
        h, w = self.free.shape
        out = np.full((h, w), np.inf, np.float32)
        if len(goals) == 0 or not self.free.any():
            return out
        indptr, indices, data, node = self._graph
        cells = self.world_to_cell(goals)
        cells[:, 0] = np.clip(cells[:, 0], 0, h - 1)
        cells[:, 1] = np.clip(cells[:, 1], 0, w - 1)
        nr, nc = self._nearest_free
        sr, sc = nr[cells[:, 0], cells[:, 1]], nc[cells[:, 0], cells[:, 1]]
        on_free = self.free[cells[:, 0], cells[:, 1]]
        offset = np.where(on_free, 0.0, np.linalg.norm(self.cell_to_world(np.stack([sr, sc], 1)) - goals, axis=1))
        n = len(indptr) - 2
        targets = node[sr, sc]
        # The super source (node n) reaches each goal's cell at the goal's offset.
        order = np.argsort(targets, kind="stable")
        graph = csr_matrix((np.concatenate([data, offset[order] + 1e-9]),
                            np.concatenate([indices, targets[order]]),
                            np.concatenate([indptr[:-1], [indptr[-2] + len(targets)]])),
                           shape=(n + 1, n + 1))
        dist = dijkstra(graph, directed=True, indices=n, min_only=True)
        out[self.free] = dist[:n].astype(np.float32)
        return out


def _shifted(a: np.ndarray, dr: int, dc: int) -> np.ndarray:
    """b[r, c] = a[r + dr, c + dc], False outside."""
    h, w = a.shape
    b = np.zeros_like(a)
    rs, re = max(0, -dr), min(h, h - dr)
    cs, ce = max(0, -dc), min(w, w - dc)
    b[rs:re, cs:ce] = a[rs + dr:re + dr, cs + dc:ce + dc]
    return b


def _shifted_int(a: np.ndarray, dr: int, dc: int) -> np.ndarray:
    """b[r, c] = a[r + dr, c + dc], -1 outside."""
    h, w = a.shape
    b = np.full_like(a, -1)
    rs, re = max(0, -dr), min(h, h - dr)
    cs, ce = max(0, -dc), min(w, w - dc)
    b[rs:re, cs:ce] = a[rs + dr:re + dr, cs + dc:ce + dc]
    return b


def rasterize_triangles_xy(tri_xy: np.ndarray, origin_w: np.ndarray, cell_m: float,
                           shape: tuple[int, int]) -> np.ndarray:
    """(H, W) bool: cells touched by the xy projections of (T, 3, 2) triangles.

    Each triangle is sampled on a barycentric lattice finer than half a cell (its edges alone
    where it projects to a sliver, as a vertical wall does), so no touched cell is missed by more
    than a sliver of a corner.
    """
    h, w = shape
    out = np.zeros((h, w), bool)
    if len(tri_xy) == 0:
        return out
    tri_xy = np.asarray(tri_xy, np.float64)
    step = 0.5 * cell_m
    edges = np.linalg.norm(tri_xy[:, [1, 2, 0]] - tri_xy, axis=2)
    n = np.maximum(1, np.ceil(edges.max(axis=1) / step)).astype(np.int64)
    e1, e2 = tri_xy[:, 1] - tri_xy[:, 0], tri_xy[:, 2] - tri_xy[:, 0]
    area = 0.5 * np.abs(e1[:, 0] * e2[:, 1] - e1[:, 1] * e2[:, 0])
    sliver = area < 0.5 * step * edges.max(axis=1)  # thinner than half a sample step

    def mark(points: np.ndarray) -> None:
        col = np.floor((points[..., 0] - origin_w[0]) / cell_m).astype(np.int64).ravel()
        row = np.floor((points[..., 1] - origin_w[1]) / cell_m).astype(np.int64).ravel()
        ok = (row >= 0) & (row < h) & (col >= 0) & (col < w)
        out[row[ok], col[ok]] = True

    for k in np.unique(n):
        group = n == k
        t = np.linspace(0.0, 1.0, k + 1)
        # Edges (always), as k + 1 points per edge.
        for a, b in ((0, 1), (1, 2), (2, 0)):
            pa, pb = tri_xy[group, a], tri_xy[group, b]
            mark(pa[:, None] + t[None, :, None] * (pb - pa)[:, None])
        solid = group & ~sliver
        if k >= 2 and solid.any():
            i, j = np.meshgrid(np.arange(k + 1), np.arange(k + 1), indexing="ij")
            keep = (i + j) <= k
            bary = np.stack([i[keep], j[keep]], 1) / k  # weights of vertices 1 and 2
            v0 = tri_xy[solid, 0]
            pts = v0[:, None] + bary[None, :, :1] * e1[solid][:, None] + bary[None, :, 1:] * e2[solid][:, None]
            mark(pts)
    return out


def _floor_z(scene: SceneGeometry) -> float:
    if "floor" in scene.class_names:
        fid = scene.class_names.index("floor")
        mask = scene.face_class == fid
        if mask.any():
            return float(np.median(scene.vertices_w[scene.triangles[mask]][:, :, 2].max(axis=1)))
    return float(scene.vertices_w[:, 2].min())


def build_free_space(scene: SceneGeometry, robot_radius_m: float = 0.17, robot_height_m: float = 1.4,
                     cell_m: float = GRID_CELL_M, ignore_classes: tuple[str, ...] = ()) -> FreeSpaceGrid:
    """The free-space grid of ``scene`` for a cylindrical robot of the given radius and height.

    ``ignore_classes`` (e.g. ``("person",)``) leaves those classes out of the obstacles, for
    things the caller moves itself and collides with separately.
    """
    tri = scene.vertices_w[scene.triangles].astype(np.float64)  # (T, 3, 3)
    ignored = np.isin(scene.face_class, [scene.class_names.index(c) for c in ignore_classes if c in scene.class_names])
    floor_z = _floor_z(scene)
    zmin, zmax = tri[:, :, 2].min(axis=1), tri[:, :, 2].max(axis=1)
    lo = scene.vertices_w[:, :2].min(axis=0).astype(np.float64)
    hi = scene.vertices_w[:, :2].max(axis=0).astype(np.float64)
    origin = np.floor(lo / cell_m) * cell_m - cell_m
    w = int(np.ceil((hi[0] - origin[0]) / cell_m)) + 1
    h = int(np.ceil((hi[1] - origin[1]) / cell_m)) + 1
    obstacle = (zmax > floor_z + FLOOR_TOLERANCE_M) & (zmin < floor_z + robot_height_m) & ~ignored
    on_floor = zmax <= floor_z + FLOOR_TOLERANCE_M
    blocked = rasterize_triangles_xy(tri[obstacle][:, :, :2], origin, cell_m, (h, w))
    floor = rasterize_triangles_xy(tri[on_floor][:, :, :2], origin, cell_m, (h, w))
    if not on_floor.any():
        floor[:] = True  # a stage with no floor: treat the whole extent as floor
    clearance = ndimage.distance_transform_edt(~blocked) * cell_m if blocked.any() else np.full((h, w), np.inf)
    free = floor & (clearance >= robot_radius_m + 0.5 * cell_m)
    return FreeSpaceGrid(free=free, origin_w=origin, cell_m=cell_m, robot_radius_m=robot_radius_m,
                         blocked=blocked, floor_z_m=floor_z)
