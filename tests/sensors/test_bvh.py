"""BVH invariants: every triangle in exactly one leaf, every box holds what is under it."""

import numpy as np

from vilabot_warp.sensors.bvh import BINNED_ABOVE, CACHE_ABOVE, build_bvh, cached_bvh


def random_triangles(n, seed=0):
    rng = np.random.default_rng(seed)
    centres = rng.uniform(0, 10, (n, 1, 3))
    return centres + rng.normal(0, 0.2, (n, 3, 3))


def test_leaves_partition_triangles_and_boxes_nest():
    corners = random_triangles(3 * BINNED_ABOVE + 7)  # big enough to use the binned splits
    bvh = build_bvh(corners)
    lo, hi = corners.min(axis=1), corners.max(axis=1)
    seen = np.zeros(corners.shape[0], int)
    stack = [0]
    while stack:
        n = stack.pop()
        first, count = bvh.node_index[n]
        if count > 0:
            tris = bvh.order[first:first + count]
            seen[tris] += 1
            assert (lo[tris] >= bvh.node_lo[n] - 1e-5).all() and (hi[tris] <= bvh.node_hi[n] + 1e-5).all()
        else:
            for c in (first, first + 1):
                assert (bvh.node_lo[c] >= bvh.node_lo[n] - 1e-5).all()
                assert (bvh.node_hi[c] <= bvh.node_hi[n] + 1e-5).all()
                stack.append(c)
    assert (seen == 1).all()
    assert sorted(bvh.order.tolist()) == list(range(corners.shape[0]))


def test_single_triangle_is_one_leaf():
    bvh = build_bvh(random_triangles(1))
    assert bvh.num_nodes == 1 and tuple(bvh.node_index[0]) == (0, 1)


def _same(a, b):
    return all(np.array_equal(getattr(a, k), getattr(b, k)) for k in ("node_lo", "node_hi", "node_index", "order"))


def test_cached_bvh_is_the_built_one_and_is_read_back(tmp_path):
    corners = random_triangles(CACHE_ABOVE + 5, seed=3)
    built = build_bvh(corners)
    first = cached_bvh(corners, cache_dir=tmp_path)
    files = list(tmp_path.glob("*.npz"))
    assert _same(first, built) and len(files) == 1
    # Read back, not rebuilt: a tree planted under the key is what comes out.
    planted = dict(node_lo=built.node_lo + 1.0, node_hi=built.node_hi, node_index=built.node_index, order=built.order)
    np.savez(files[0], **planted)
    assert np.array_equal(cached_bvh(corners, cache_dir=tmp_path).node_lo, built.node_lo + 1.0)
    # Other triangles, another key; a damaged entry is rebuilt and rewritten.
    other = corners + 0.5
    assert _same(cached_bvh(other, cache_dir=tmp_path), build_bvh(other)) and len(list(tmp_path.glob("*.npz"))) == 2
    files[0].write_bytes(b"not a zip")
    assert _same(cached_bvh(corners, cache_dir=tmp_path), built)


def test_small_meshes_are_not_cached(tmp_path):
    corners = random_triangles(CACHE_ABOVE - 1)
    assert _same(cached_bvh(corners, cache_dir=tmp_path), build_bvh(corners))
    assert not list(tmp_path.iterdir())
