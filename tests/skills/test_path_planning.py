"""The native grid Dijkstra against scipy's csgraph on the same 8-connected graph (brute reference)."""

import numpy as np
import pytest
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import dijkstra

from vilabot_warp.skills.classical import path_planning as pp


def _scipy_distances(free: np.ndarray, sources: np.ndarray) -> np.ndarray:
    """Every edge between 8-neighbouring free cells (1 or sqrt 2), then csgraph's Dijkstra."""
    h, w = free.shape
    idx = np.arange(h * w).reshape(h, w)
    rows, cols, costs = [], [], []
    for dr, dc in ((0, 1), (1, 0), (1, 1), (1, -1)):
        r0, r1, c0, c1 = max(0, -dr), h - max(0, dr), max(0, -dc), w - max(0, dc)
        both = free[r0:r1, c0:c1] & free[r0 + dr:r1 + dr, c0 + dc:c1 + dc]
        rows.append(idx[r0:r1, c0:c1][both])
        cols.append(idx[r0 + dr:r1 + dr, c0 + dc:c1 + dc][both])
        costs.append(np.full(int(both.sum()), np.sqrt(2.0) if dr and dc else 1.0))
    graph = coo_matrix((np.concatenate(costs), (np.concatenate(rows), np.concatenate(cols))), shape=(h * w, h * w))
    dist = dijkstra(graph.tocsr(), directed=False, indices=np.flatnonzero(sources & free), min_only=True)
    return dist.reshape(h, w)


@pytest.mark.parametrize("seed", range(6))
def test_distances_match_scipy_and_next_steps_descend(seed):
    rng = np.random.default_rng(seed)
    h, w = rng.integers(8, 70, size=2)
    free = rng.random((h, w)) > rng.uniform(0.0, 0.45)
    sources = rng.random((h, w)) < (0.004 if seed % 2 else 0.0)
    sources[rng.integers(h), rng.integers(w)] = True
    dist, nxt = pp.grid_dijkstra(free, sources)
    ref = _scipy_distances(free, sources)
    assert np.array_equal(np.isfinite(dist), np.isfinite(ref))
    np.testing.assert_allclose(dist[np.isfinite(ref)], ref[np.isfinite(ref)], rtol=0, atol=1e-9)
    # Each reached non-source cell's next step is a free neighbour exactly one edge closer.
    src = sources & free
    rr, cc = np.nonzero(np.isfinite(dist) & ~src)
    assert (nxt[rr, cc] >= 0).all() and (nxt[src] == -1).all() and (nxt[~np.isfinite(dist)] == -1).all()
    nr, nc = nxt[rr, cc] // w, nxt[rr, cc] % w
    assert (np.maximum(abs(nr - rr), abs(nc - cc)) == 1).all() and free[nr, nc].all()
    edge = np.where((nr != rr) & (nc != cc), np.sqrt(2.0), 1.0)
    np.testing.assert_allclose(dist[rr, cc], dist[nr, nc] + edge, atol=1e-9)


def test_no_free_source_reaches_nothing():
    free = np.ones((5, 6), bool)
    free[2, 3] = False
    sources = np.zeros_like(free)
    sources[2, 3] = True  # the only source is blocked
    dist, nxt = pp.grid_dijkstra(free, sources)
    assert np.isinf(dist).all() and (nxt == -1).all()


def test_ties_are_broken_the_same_way_every_call():
    free = np.ones((30, 30), bool)
    sources = np.zeros_like(free)
    sources[15, 15] = True
    first = pp.grid_dijkstra(free, sources)[1]
    assert all(np.array_equal(first, pp.grid_dijkstra(free, sources)[1]) for _ in range(3))
