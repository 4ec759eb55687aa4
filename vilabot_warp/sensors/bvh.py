"""A bounding-volume hierarchy built in numpy (full-sweep SAH), flattened for a traversal kernel.

Layout (what ``taichi_backend`` traverses): node ``n`` has its box ``node_lo[n], node_hi[n]``
and ``node_index[n] = (a, count)``: ``count == 0`` is an inner node with children ``a`` and
``a + 1``; ``count > 0`` is a leaf over triangles ``a .. a + count - 1`` of the reordered
triangle list ``order``. Node 0 is the root.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

#: Leaves hold at most this many triangles.
MAX_LEAF = 4
#: SAH cost of one node visit relative to one triangle test.
TRAVERSAL_COST = 1.0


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
    """Full SAH sweep over the three axes: (cost, split count, index order) for n > 1 boxes."""
    n = lo.shape[0]
    best = (np.inf, 0, None)
    for axis in range(3):
        idx = np.argsort(cen[:, axis], kind="stable")
        l, h = lo[idx], hi[idx]
        left = _area(np.minimum.accumulate(l, axis=0), np.maximum.accumulate(h, axis=0))[:-1]
        right = _area(np.minimum.accumulate(l[::-1], axis=0), np.maximum.accumulate(h[::-1], axis=0))[::-1][1:]
        counts = np.arange(1, n)
        cost = left * counts + right * (n - counts)
        k = int(np.argmin(cost))
        if cost[k] < best[0]:
            best = (float(cost[k]), k + 1, idx)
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
