"""Shortest paths on a 2-D occupancy map and turning them into the paper's discrete actions.

Grids are (rows, cols) numpy arrays in the semantic map's convention (row follows +y, col +x).
Distances are in cells (8-connected, diagonal steps cost sqrt 2); multiply by the cell size for
metres.
"""

from __future__ import annotations

import functools

import numpy as np
import warp as wp

from vilabot_warp.conventions import TURN_STEP_RAD, wrap_angle
from vilabot_warp.sensors.warp_backend import init_warp

#: Discrete navigation actions (the paper's four).
STOP, MOVE_FORWARD, TURN_LEFT, TURN_RIGHT = 0, 1, 2, 3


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
    return dilate(obstacle, disk(radius_cells))


def _row_runs(structure: np.ndarray) -> tuple[tuple[int, int], ...]:
    """(row offset, half-width) of each non-empty row of an up-down symmetric structure whose rows
    are single runs centred on the middle column; anything else is refused (``dilate`` would be
    wrong for it)."""
    structure = np.asarray(structure, dtype=bool)
    return _row_runs_of(structure.shape, structure.tobytes())


@functools.lru_cache(maxsize=256)
def _row_runs_of(shape: tuple[int, int], data: bytes) -> tuple[tuple[int, int], ...]:
    """``_row_runs`` of the structure with these bytes, worked out once (a few structures recur
    every step, and reading one took a third of ``dilate``)."""
    structure = np.frombuffer(data, dtype=bool).reshape(shape)
    h, w = shape
    if h % 2 == 0 or w % 2 == 0:
        raise ValueError(f"structure must have odd sides, got {structure.shape}")
    if not np.array_equal(structure, structure[::-1]):
        raise ValueError("the structure must be symmetric top to bottom")
    runs = []
    for k, row in enumerate(structure):
        cols = np.flatnonzero(row)
        if cols.size == 0:
            continue
        half = w // 2 - int(cols[0])
        if half < 0 or int(cols[-1]) != w // 2 + half or cols.size != 2 * half + 1:
            raise ValueError("each row of the structure must be one run centred on the middle column")
        runs.append((k - h // 2, half))
    return tuple(runs)


def dilate(mask: np.ndarray, structure: np.ndarray) -> np.ndarray:
    """``scipy.ndimage.binary_dilation(mask, structure)`` cell for cell (cells outside the grid
    count as False), for a structure whose rows are runs centred on the middle column (a disk, a
    cross): per row of the structure, a horizontal run test from prefix sums, shifted by the row's
    offset. The planners inflate a ~200^2 window by a 9^2 disk every plan; scipy's generic
    dilation took 1.8 ms there and this 0.3 ms, and 22 against 1 ms for the 37^2 stand-off disk
    (2-core VM); ``tests/skills/test_path_planning.py`` checks it against scipy."""
    mask = np.asarray(mask, dtype=bool)
    h, w = mask.shape
    out = np.zeros((h, w), bool)
    runs = _row_runs(structure)
    if not runs or mask.size == 0:
        return out
    pad = max(half for _, half in runs)
    # count[:, j] = the trues in mask[:, : j - pad] (0 left of the grid, the row's total right of
    # it), so the run of columns [x - k, x + k] holds count[x + k + pad + 1] - count[x - k + pad].
    count = np.zeros((h, w + 2 * pad + 1), np.int32)
    np.cumsum(mask, axis=1, out=count[:, pad + 1 : pad + 1 + w])
    count[:, pad + 1 + w :] = count[:, pad + w : pad + w + 1]
    hit: dict[int, np.ndarray] = {}
    for dy, half in runs:
        if abs(dy) >= h:
            continue
        if half not in hit:
            hit[half] = (count[:, pad + 1 + half : pad + 1 + half + w] - count[:, pad - half : pad - half + w]) > 0
        row_hit = hit[half]
        # Rows dy and -dy are alike (the structure is symmetric), so the shift's sign is moot.
        if dy >= 0:
            out[: h - dy] |= row_hit[dy:]
        else:
            out[-dy:] |= row_hit[: h + dy]
    return out


def within(mask: np.ndarray, radius_m: float, cell_m: float) -> np.ndarray:
    """Cells whose centre lies within ``radius_m`` of a True cell's centre: for a mask with a True
    cell, ``ndimage.distance_transform_edt(~mask) * cell_m <= radius_m`` bit for bit (the same
    float64 sqrt of the same integer offsets, compared the same way), by ``dilate``; 0.3-1 ms
    where the transform took 2-4 ms on a planning window."""
    return dilate(mask, _within_structure(float(radius_m), float(cell_m)))


@functools.lru_cache(maxsize=64)
def _within_structure(radius_m: float, cell_m: float) -> np.ndarray:
    """The offsets (cells) whose centre distance times ``cell_m`` is at most ``radius_m``."""
    r = int(radius_m / cell_m) + 1
    yy, xx = np.mgrid[-r : r + 1, -r : r + 1]
    structure = np.sqrt((yy * yy + xx * xx).astype(np.float64)) * cell_m <= radius_m
    structure.flags.writeable = False  # shared by every call
    return structure


@wp.kernel
def grid_dijkstra_kernel(
    free: wp.array2d(dtype=wp.uint8),
    sources: wp.array(dtype=wp.int32),
    bucket_head: wp.array(dtype=wp.int32),
    entry_next: wp.array(dtype=wp.int32),
    entry_cell: wp.array(dtype=wp.int32),
    stop_at: wp.array2d(dtype=wp.uint8),
    use_stop: int,
    dist: wp.array(dtype=wp.float64),
    next_cell: wp.array(dtype=wp.int64),
    done: wp.array(dtype=wp.uint8),
):
    """One thread: Dijkstra over the 8-connected free cells from ``sources`` (flat indices), with
    the queue as buckets one cell wide (Dinitz): every edge costs at least 1, so the cells of bucket
    k (distance in [k, k + 1)) are final when it is reached and may leave it in any order, and a
    relaxation only ever lands in a later bucket. O(cells), no heap.

    ``dist`` must start at +inf, ``next_cell`` at -1, ``done`` at 0, ``bucket_head`` at -1; each
    bucket is a stack of entries (``entry_next`` links them), one entry per improvement.

    With ``use_stop`` set, the search ends with the bucket in which the first ``stop_at`` cell is
    finalised (see ``grid_dijkstra``); the order of the work before is the same."""
    h = free.shape[0]
    w = free.shape[1]
    used = int(0)
    for s in range(sources.shape[0]):
        c = sources[s]
        if dist[c] > wp.float64(0.0):
            dist[c] = wp.float64(0.0)
            entry_cell[used] = c
            entry_next[used] = bucket_head[0]
            bucket_head[0] = used
            used += 1
    diag = wp.sqrt(wp.float64(2.0))
    left = used  # entries not yet taken out
    k = int(0)
    found = int(0)
    while left > 0 and k < bucket_head.shape[0]:
        e = bucket_head[k]
        if e < 0:
            if found != 0:
                break  # every cell nearer than k + 1 is final, the nearest stop cell among them
            k += 1
            continue
        bucket_head[k] = entry_next[e]
        left -= 1
        c = int(entry_cell[e])
        if done[c] != wp.uint8(0):
            continue  # an older entry of a cell improved since
        done[c] = wp.uint8(1)
        d = dist[c]
        row = c // w
        col = c - row * w
        if use_stop != 0 and stop_at[row, col] != wp.uint8(0):
            found = 1
        for dr in range(-1, 2):
            for dc in range(-1, 2):
                rr = row + dr
                cc = col + dc
                if (dr == 0 and dc == 0) or rr < 0 or rr >= h or cc < 0 or cc >= w:
                    continue
                v = rr * w + cc
                if free[rr, cc] == wp.uint8(0) or done[v] != wp.uint8(0):
                    continue
                step = wp.float64(1.0)
                if dr != 0 and dc != 0:
                    step = diag
                nd = d + step
                if nd < dist[v]:
                    dist[v] = nd
                    next_cell[v] = wp.int64(c)
                    kb = int(wp.floor(nd))
                    entry_cell[used] = v
                    entry_next[used] = bucket_head[kb]
                    bucket_head[kb] = used
                    used += 1
                    left += 1


class DijkstraScratch:
    """``grid_dijkstra``'s work arrays, kept from call to call and grown to the largest grid
    seen: a planner calls it several times a step, and allocating and filling fresh arrays (and
    the page faults of touching them) cost about a tenth of each call."""

    def __init__(self):
        self.cells = 0

    def arrays(self, n: int) -> dict[str, np.ndarray]:
        """Views of the work arrays for a grid of ``n`` cells (contents undefined)."""
        if n > self.cells:
            self.cells = n
            self._dist = np.empty(n, np.float64)
            self._next = np.empty(n, np.int64)
            self._done = np.empty(n, np.uint8)
            self._buckets = np.empty(_bucket_count(n), np.int32)
            self._entry_next = np.empty(9 * n, np.int32)  # 8 improvements a cell, plus the sources
            self._entry_cell = np.empty(9 * n, np.int32)
        return {"dist": self._dist[:n], "next_cell": self._next[:n], "done": self._done[:n],
                "buckets": self._buckets[: _bucket_count(n)], "entry_next": self._entry_next,
                "entry_cell": self._entry_cell}


def _cpu_view(a: np.ndarray, dtype) -> wp.array:
    """A Warp array over ``a``'s memory (CPU: no copy)."""
    return wp.array(a, dtype=dtype, device="cpu", copy=False)


def _bucket_count(n: int) -> int:
    """Buckets a grid of ``n`` cells needs: a distance is at most sqrt 2 per cell of the path
    (a path visits each cell once)."""
    return int(np.sqrt(2.0) * n) + 2


def grid_dijkstra(free: np.ndarray, sources: np.ndarray, stop_at: np.ndarray | None = None,
                  scratch: DijkstraScratch | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Geodesic distance from the nearest source over free cells, and each cell's next step.

    Args:
        free: (h, w) bool, cells that may be entered.
        sources: (h, w) bool, where the distance is 0 (only free sources count).
        stop_at: optional (h, w) bool, the cells the caller wants the nearest of (an explorer's
            frontier). The search then ends once the first of them to be reached is final, with
            its distance bucket [k, k + 1): every cell nearer than k + 1 holds its final distance
            and next step, every other cell inf or a distance of at least k + 1. So the nearest
            reachable ``stop_at`` cell (ties: the lowest flat index, as ``np.argmin`` takes it),
            its distance and its path are those of the full search, at a fraction of the work
            (the nearest frontier is usually a few metres off in a window of the whole home).
            When no ``stop_at`` cell is reachable the search runs to the end.
        scratch: work arrays to reuse (a caller that plans often keeps one); None: fresh ones.
    Returns:
        dist: (h, w) float64 distance in cells to the nearest source; inf where unreachable.
        next_cell: (h, w) int64 flat index of the neighbour one step closer to that source
            (-1 at sources and unreachable cells).

    A native bucket-queue Dijkstra (``grid_dijkstra_kernel``, one Warp thread): scipy's csgraph
    on a graph rebuilt each call took 13.4 ms on a 200 x 200 window, the planners' usual size, and
    was a fifth of a composed run; ``tests/skills/test_path_planning.py`` checks it against scipy.
    """
    init_warp()
    free = np.ascontiguousarray(free, dtype=bool)
    h, w = free.shape
    src = np.flatnonzero(sources & free).astype(np.int32)
    if src.size == 0:
        return np.full((h, w), np.inf), np.full((h, w), -1, np.int64)
    n = h * w
    if stop_at is not None and np.shape(stop_at) != (h, w):
        raise ValueError(f"stop_at must have the grid's shape {(h, w)}, got {np.shape(stop_at)}")
    stop = np.zeros((1, 1), bool) if stop_at is None else np.ascontiguousarray(stop_at, dtype=bool)
    work = (scratch or DijkstraScratch()).arrays(n)
    work["dist"].fill(np.inf)
    work["next_cell"].fill(-1)
    work["done"].fill(0)
    work["buckets"].fill(-1)
    # Each improvement of a cell's distance (at most 8, one per neighbour) takes one entry.
    wrap = _cpu_view
    wp.launch(grid_dijkstra_kernel, dim=1,
              inputs=[wrap(free.view(np.uint8), wp.uint8), wrap(src, wp.int32), wrap(work["buckets"], wp.int32),
                      wrap(work["entry_next"], wp.int32), wrap(work["entry_cell"], wp.int32),
                      wrap(stop.view(np.uint8), wp.uint8), int(stop_at is not None)],
              outputs=[wrap(work["dist"], wp.float64), wrap(work["next_cell"], wp.int64), wrap(work["done"], wp.uint8)],
              device="cpu")
    dist, next_cell = work["dist"].reshape(h, w), work["next_cell"].reshape(h, w)
    if scratch is None:
        return dist, next_cell
    return dist.copy(), next_cell.copy()  # the next call overwrites the scratch; the caller may keep these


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
