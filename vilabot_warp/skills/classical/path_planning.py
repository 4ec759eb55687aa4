"""Shortest paths on a 2-D occupancy map and turning them into the paper's discrete actions.

Grids are (rows, cols) numpy arrays in the semantic map's convention (row follows +y, col +x).
Distances are in cells (8-connected, diagonal steps cost sqrt 2); multiply by the cell size for
metres.
"""

from __future__ import annotations

import numpy as np
from scipy import ndimage
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import dijkstra

from vilabot_warp.conventions import TURN_STEP_RAD, wrap_angle

#: Discrete navigation actions (the paper's four).
STOP, MOVE_FORWARD, TURN_LEFT, TURN_RIGHT = 0, 1, 2, 3

_NEIGHBOURS = ((0, 1, 1.0), (1, 0, 1.0), (1, 1, float(np.sqrt(2.0))), (1, -1, float(np.sqrt(2.0))))


def disk(radius_cells: float) -> np.ndarray:
    """A (2r+1, 2r+1) bool disk structuring element, r = ceil(radius_cells): the cells whose
    centres lie within ``radius_cells`` (which may be fractional) of the middle one."""
    r = int(np.ceil(radius_cells))
    yy, xx = np.mgrid[-r : r + 1, -r : r + 1]
    return xx * xx + yy * yy <= radius_cells * radius_cells


def inflate(obstacle: np.ndarray, radius_cells: int) -> np.ndarray:
    """Obstacles grown by the robot's radius: the cells the base centre must not enter."""
    obstacle = np.asarray(obstacle, dtype=bool)
    if radius_cells <= 0:
        return obstacle.copy()
    return ndimage.binary_dilation(obstacle, structure=disk(radius_cells))


def grid_dijkstra(free: np.ndarray, sources: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Geodesic distance from the nearest source over free cells, and each cell's next step.

    Args:
        free: (h, w) bool, cells that may be entered.
        sources: (h, w) bool, where the distance is 0 (only free sources count).
    Returns:
        dist: (h, w) float64 distance in cells to the nearest source; inf where unreachable.
        next_cell: (h, w) int64 flat index of the neighbour one step closer to that source
            (-1 at sources and unreachable cells).
    """
    free = np.asarray(free, dtype=bool)
    h, w = free.shape
    idx = np.arange(h * w).reshape(h, w)
    rows, cols, weights = [], [], []
    for dr, dc, cost in _NEIGHBOURS:
        r0, r1 = max(0, -dr), h - max(0, dr)
        c0, c1 = max(0, -dc), w - max(0, dc)
        a = free[r0:r1, c0:c1]
        b = free[r0 + dr : r1 + dr, c0 + dc : c1 + dc]
        both = a & b
        rows.append(idx[r0:r1, c0:c1][both])
        cols.append(idx[r0 + dr : r1 + dr, c0 + dc : c1 + dc][both])
        weights.append(np.full(int(both.sum()), cost))
    graph = coo_matrix(
        (np.concatenate(weights), (np.concatenate(rows), np.concatenate(cols))), shape=(h * w, h * w)
    ).tocsr()
    src = np.flatnonzero(sources & free)
    if src.size == 0:
        return np.full((h, w), np.inf), np.full((h, w), -1, np.int64)
    dist, pred, _ = dijkstra(graph, directed=False, indices=src, min_only=True, return_predecessors=True)
    pred = np.where(pred < 0, -1, pred).astype(np.int64)
    return dist.reshape(h, w), pred.reshape(h, w)


def trace_path(next_cell: np.ndarray, start_rc: tuple[int, int], max_cells: int = 100000) -> np.ndarray:
    """(n, 2) cells from ``start_rc`` to its source following ``next_cell`` (start included)."""
    w = next_cell.shape[1]
    flat = next_cell.reshape(-1)
    cur = int(start_rc[0]) * w + int(start_rc[1])
    path = [cur]
    for _ in range(max_cells):
        nxt = int(flat[cur])
        if nxt < 0:
            break
        path.append(nxt)
        cur = nxt
    path = np.asarray(path, dtype=np.int64)
    return np.stack([path // w, path % w], axis=-1)


def line_is_free(free: np.ndarray, a_rc, b_rc) -> bool:
    """True when every cell on the straight segment from a to b is free."""
    a = np.asarray(a_rc, dtype=np.float64)
    b = np.asarray(b_rc, dtype=np.float64)
    n = int(np.ceil(2.0 * np.max(np.abs(b - a)))) + 1
    t = np.linspace(0.0, 1.0, n)[:, None]
    pts = np.rint(a + t * (b - a)).astype(np.int64)
    return bool(np.all(free[pts[:, 0], pts[:, 1]]))


def waypoint_on_path(path_rc: np.ndarray, free: np.ndarray, lookahead_cells: int) -> np.ndarray:
    """The farthest path cell within ``lookahead_cells`` steps that the robot sees in a straight line."""
    last = min(len(path_rc) - 1, lookahead_cells)
    for k in range(last, 0, -1):
        if line_is_free(free, path_rc[0], path_rc[k]):
            return path_rc[k]
    return path_rc[min(1, len(path_rc) - 1)]


def heading_action(yaw: float, from_xy, to_xy, tolerance_rad: float = 0.6 * TURN_STEP_RAD) -> int:
    """Turn toward ``to_xy`` until within ``tolerance_rad``, then move forward."""
    d = np.asarray(to_xy, dtype=np.float64) - np.asarray(from_xy, dtype=np.float64)
    err = float(wrap_angle(np.arctan2(d[1], d[0]) - yaw))
    if abs(err) <= tolerance_rad:
        return MOVE_FORWARD
    return TURN_LEFT if err > 0.0 else TURN_RIGHT


def turn_toward(yaw: float, target_yaw: float, tolerance_rad: float = 0.6 * TURN_STEP_RAD) -> int:
    """TURN_LEFT/TURN_RIGHT toward ``target_yaw``, or STOP once within tolerance."""
    err = float(wrap_angle(target_yaw - yaw))
    if abs(err) <= tolerance_rad:
        return STOP
    return TURN_LEFT if err > 0.0 else TURN_RIGHT
