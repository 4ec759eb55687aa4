"""A bounding-volume hierarchy built in numpy (SAH: binned for big nodes, a full sweep for small
ones), flattened for a traversal kernel.

Layout (what ``taichi_backend`` traverses): node ``n`` has its box ``node_lo[n], node_hi[n]``
and ``node_index[n] = (a, count)``: ``count == 0`` is an inner node with children ``a`` and
``a + 1``; ``count > 0`` is a leaf over triangles ``a .. a + count - 1`` of the reordered
triangle list ``order``. Node 0 is the root.
"""

from __future__ import annotations

import hashlib
import os
import zipfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np

#: Leaves hold at most this many triangles.
MAX_LEAF = 4
#: SAH cost of one node visit relative to one triangle test.
TRAVERSAL_COST = 1.0
#: Nodes with more triangles than this are split by binned SAH (BINS bins per axis).
BINNED_ABOVE = 128
BINS = 32
#: Meshes with fewer triangles than this are built, never cached: the build is quicker than a file.
CACHE_ABOVE = 2048


@dataclass(frozen=True)
class Bvh:
    """A flattened BVH over T triangles.

    Attributes:
        node_lo, node_hi: (N, 3) float32 node boxes, m.
        node_index: (N, 2) int32 (first child or first triangle, triangle count; 0 = inner).
        order: (T,) int32 original triangle index of each reordered triangle.
    """

    node_lo: np.ndarray
    node_hi: np.ndarray
    node_index: np.ndarray
    order: np.ndarray

    @property
    def num_nodes(self) -> int:
        return int(self.node_index.shape[0])


def _area(lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    e = np.maximum(hi - lo, 0.0)
    return 2.0 * (e[..., 0] * e[..., 1] + e[..., 1] * e[..., 2] + e[..., 2] * e[..., 0])


def _best_split(lo: np.ndarray, hi: np.ndarray, cen: np.ndarray) -> tuple[float, int, np.ndarray]:
    """Full SAH sweep over the three axes at once: (cost, split count, index order), n > 1 boxes."""
    n = lo.shape[0]
    idx = np.argsort(cen, axis=0, kind="stable")          # (n, 3): the order along each axis
    l, h = lo[idx], hi[idx]                                 # (n, axis, 3)
    left = _area(np.minimum.accumulate(l, axis=0), np.maximum.accumulate(h, axis=0))[:-1]
    right = _area(np.minimum.accumulate(l[::-1], axis=0), np.maximum.accumulate(h[::-1], axis=0))[::-1][1:]
    counts = np.arange(1, n)[:, None]
    cost = left * counts + right * (n - counts)             # (n - 1, axis)
    k, axis = np.unravel_index(int(np.argmin(cost)), cost.shape)
    return float(cost[k, axis]), int(k) + 1, idx[:, axis]


def _binned_split(lo: np.ndarray, hi: np.ndarray, cen: np.ndarray) -> tuple[float, np.ndarray | None]:
    """Binned SAH over the three axes: (cost, left-side mask) or (inf, None) if no bin split works."""
    n = lo.shape[0]
    best = (np.inf, None)
    c_lo, c_hi = cen.min(axis=0), cen.max(axis=0)
    for axis in range(3):
        extent = c_hi[axis] - c_lo[axis]
        if extent <= 0.0:
            continue
        b = np.minimum(((cen[:, axis] - c_lo[axis]) * (BINS / extent)).astype(np.int64), BINS - 1)
        counts = np.bincount(b, minlength=BINS)
        bl = np.full((BINS, 3), np.inf)
        bh = np.full((BINS, 3), -np.inf)
        np.minimum.at(bl, b, lo)
        np.maximum.at(bh, b, hi)
        left = _area(np.minimum.accumulate(bl, axis=0), np.maximum.accumulate(bh, axis=0))[:-1]
        right = _area(np.minimum.accumulate(bl[::-1], axis=0), np.maximum.accumulate(bh[::-1], axis=0))[::-1][1:]
        nl = np.cumsum(counts)[:-1]
        cost = np.where((nl > 0) & (nl < n), np.nan_to_num(left, posinf=0.0) * nl
                        + np.nan_to_num(right, posinf=0.0) * (n - nl), np.inf)
        k = int(np.argmin(cost))
        if cost[k] < best[0]:
            best = (float(cost[k]), b <= k)
    return best


def build_bvh(corners: np.ndarray, max_leaf: int = MAX_LEAF) -> Bvh:
    """BVH over (T, 3, 3) triangle corners (T >= 1)."""
    corners = np.asarray(corners, np.float64)
    tri_lo = corners.min(axis=1)
    tri_hi = corners.max(axis=1)
    cen = 0.5 * (tri_lo + tri_hi)
    t = corners.shape[0]
    # Preallocate the worst case: 2T - 1 nodes.
    node_lo = np.zeros((max(1, 2 * t - 1), 3))
    node_hi = np.zeros((max(1, 2 * t - 1), 3))
    node_index = np.zeros((max(1, 2 * t - 1), 2), np.int64)
    order = np.arange(t)
    count = 1
    stack = [(0, 0, t)]  # (node, start, end) over ``order``
    while stack:
        node, start, end = stack.pop()
        ids = order[start:end]
        lo, hi = tri_lo[ids], tri_hi[ids]
        node_lo[node], node_hi[node] = lo.min(axis=0), hi.max(axis=0)
        n = end - start
        if n > BINNED_ABOVE:
            cost, left = _binned_split(lo, hi, cen[ids])
            if left is not None:
                k = int(left.sum())
                order[start:end] = np.concatenate([ids[left], ids[~left]])
                a = count
                count += 2
                node_index[node] = (a, 0)
                stack.append((a + 1, start + k, end))
                stack.append((a, start, start + k))
                continue
        if n > 1:
            cost, k, idx = _best_split(lo, hi, cen[ids])
            leaf_cost = n * _area(node_lo[node], node_hi[node])
            split_cost = TRAVERSAL_COST * _area(node_lo[node], node_hi[node]) + cost
            if n > max_leaf or split_cost < leaf_cost:
                order[start:end] = ids[idx]
                a = count
                count += 2
                node_index[node] = (a, 0)
                stack.append((a + 1, start + k, end))
                stack.append((a, start, start + k))
                continue
        node_index[node] = (start, n)
    return Bvh(node_lo=node_lo[:count].astype(np.float32), node_hi=node_hi[:count].astype(np.float32),
               node_index=node_index[:count].astype(np.int32), order=order.astype(np.int32))


def _source_key() -> bytes:
    """What a BVH depends on besides its triangles: this file (the algorithm and its constants)."""
    return hashlib.sha256(Path(__file__).read_bytes()).digest()


def cached_bvh(corners: np.ndarray, cache_dir: Path | None = None) -> Bvh:
    """``build_bvh(corners)``, kept in ``cache_dir`` (default ``paths.cache_dir() / "bvh"``) by
    content: a key of the triangles' bytes and this file's source, so a changed home or a changed
    builder never gets a stale tree. A home's tree takes seconds to build in numpy and is built by
    every process that renders it (each eval worker, each test module); the same home's tree read
    back is the same arrays, so renders do not change. Small meshes are built directly; an
    unreadable or unwritable cache is skipped (the tree is built, the run goes on)."""
    from vilabot_warp.paths import cache_dir as default_dir

    corners = np.ascontiguousarray(corners, np.float64)
    if corners.shape[0] < CACHE_ABOVE:
        return build_bvh(corners)
    key = hashlib.sha256(_source_key() + str(corners.shape).encode() + corners.tobytes()).hexdigest()[:32]
    path = Path(cache_dir if cache_dir is not None else default_dir() / "bvh") / f"{key}.npz"
    try:
        with np.load(path) as f:
            return Bvh(node_lo=f["node_lo"], node_hi=f["node_hi"], node_index=f["node_index"], order=f["order"])
    except (OSError, KeyError, ValueError, EOFError, zipfile.BadZipFile):
        pass  # not there yet, or a damaged entry: build it (again)
    bvh = build_bvh(corners)
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        tmp = path.with_name(f"{key}.tmp{os.getpid()}.npz")
        np.savez(tmp, node_lo=bvh.node_lo, node_hi=bvh.node_hi, node_index=bvh.node_index, order=bvh.order)
        tmp.replace(path)  # atomic: a parallel process never reads half a file
    except OSError:
        pass
    return bvh
