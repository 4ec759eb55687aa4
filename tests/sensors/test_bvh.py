"""BVH invariants: every triangle in exactly one leaf, every box holds what is under it."""

import numpy as np

from vilabot_warp.sensors.bvh import BINNED_ABOVE, build_bvh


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
