"""The native grid Dijkstra against scipy's csgraph on the same 8-connected graph (brute reference),
and the run-based dilation against scipy's binary dilation and distance transform."""

import numpy as np
import pytest
from scipy import ndimage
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


def _random_masks(seed: int, count: int):
    rng = np.random.default_rng(seed)
    for _ in range(count):
        h, w = (int(v) for v in rng.integers(1, 90, 2))
        yield rng.random((h, w)) < rng.choice([0.0, 0.002, 0.03, 0.3, 0.8])


@pytest.mark.parametrize("radius", [0.5, 1, 3.5, 4, 7.3, 16])
def test_dilate_by_a_disk_equals_scipy(radius):
    structure = pp.disk(radius)
    for mask in _random_masks(int(radius * 10), 40):
        want = ndimage.binary_dilation(mask, structure=structure)
        np.testing.assert_array_equal(pp.dilate(mask, structure), want)


def test_dilate_by_the_cross_equals_scipy_and_a_lone_cell_becomes_the_structure():
    cross = ndimage.generate_binary_structure(2, 1)
    for mask in _random_masks(1, 40):
        np.testing.assert_array_equal(pp.dilate(mask, cross), ndimage.binary_dilation(mask, structure=cross))
    one = np.zeros((41, 41), bool)
    one[20, 20] = True
    np.testing.assert_array_equal(pp.dilate(one, pp.disk(6))[14:27, 14:27], pp.disk(6))
    assert pp.dilate(one, pp.disk(6)).sum() == pp.disk(6).sum()


@pytest.mark.parametrize(("radius_m", "cell_m"), [(0.3, 0.05), (0.9, 0.05), (0.25, 0.05), (0.07, 0.05), (1.0, 0.1)])
def test_within_equals_the_distance_transform_threshold(radius_m, cell_m):
    for mask in _random_masks(7, 40):
        if not mask.any():  # the transform of a mask with nothing in it has no meaning
            continue
        want = ndimage.distance_transform_edt(~mask) * cell_m <= radius_m
        np.testing.assert_array_equal(pp.within(mask, radius_m, cell_m), want)


def test_dilate_refuses_structures_it_would_get_wrong():
    with pytest.raises(ValueError, match="odd"):
        pp.dilate(np.ones((4, 4), bool), np.ones((2, 3), bool))
    with pytest.raises(ValueError, match="centred"):
        pp.dilate(np.ones((4, 4), bool), np.array([[0, 0, 1], [1, 1, 1], [0, 0, 1]], bool))
    with pytest.raises(ValueError, match="symmetric"):
        pp.dilate(np.ones((4, 4), bool), np.array([[0, 1, 0], [1, 1, 1], [0, 0, 0]], bool))


@pytest.mark.parametrize("seed", range(4))
def test_a_search_stopped_at_the_nearest_goal_finds_the_full_searchs_goal_distance_and_path(seed):
    rng = np.random.default_rng(100 + seed)
    for _ in range(25):
        h, w = (int(v) for v in rng.integers(2, 70, 2))
        free = rng.random((h, w)) < rng.choice([0.55, 0.8, 0.97])
        src = np.zeros((h, w), bool)
        src[int(rng.integers(h)), int(rng.integers(w))] = True
        free |= src
        goals = rng.random((h, w)) < rng.choice([0.0, 0.002, 0.02, 0.2])
        full, full_next = pp.grid_dijkstra(free, src)
        part, part_next = pp.grid_dijkstra(free, src, stop_at=goals)
        cand_full, cand_part = goals & np.isfinite(full), goals & np.isfinite(part)
        assert cand_full.any() == cand_part.any()
        if not cand_full.any():  # nothing to stop at: the search ran to the end
            np.testing.assert_array_equal(part, full)
            continue
        g_full = np.unravel_index(np.argmin(np.where(cand_full, full, np.inf)), full.shape)
        g_part = np.unravel_index(np.argmin(np.where(cand_part, part, np.inf)), part.shape)
        assert g_part == g_full and part[g_part] == full[g_full]
        np.testing.assert_array_equal(pp.trace_path(part_next, g_part), pp.trace_path(full_next, g_full))
        # What it did settle is exact; the rest is unreached or no nearer than the goal's bucket.
        settled = part < np.floor(full[g_full]) + 1
        np.testing.assert_array_equal(part[settled], full[settled])
        assert np.all(part[~settled] >= np.floor(full[g_full]) + 1)
