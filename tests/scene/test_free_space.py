"""Free-space grid and geodesic distance, against hand-worked rooms and a brute-force Dijkstra."""

from __future__ import annotations

import heapq

import numpy as np
import pytest
from scipy.spatial import ConvexHull

from vilabot_warp.scene import meshes
from vilabot_warp.scene.catalog import CLASS_ID, CLASS_NAMES
from vilabot_warp.scene.free_space import FreeSpaceGrid, build_free_space, rasterize_triangles_xy
from vilabot_warp.scene.geometry import Instance, SceneGeometry

R = 0.17  # robot radius used throughout
CELL = 0.05


def scene_from(parts: list[tuple[str, object]]) -> SceneGeometry:
    """A SceneGeometry from (class name, trimesh) pairs, one instance each."""
    verts, tris, fclass, finst, insts = [], [], [], [], []
    offset = 0
    for iid, (cls, m) in enumerate(parts, start=1):
        v = np.asarray(m.vertices, np.float32)
        verts.append(v)
        tris.append(np.asarray(m.faces, np.int32) + offset)
        fclass.append(np.full(len(m.faces), CLASS_ID[cls], np.int32))
        finst.append(np.full(len(m.faces), iid, np.int32))
        offset += len(v)
        insts.append(Instance(iid, f"/World/{cls}_{iid}", cls, CLASS_ID[cls], v.min(0).astype(float), v.max(0).astype(float)))
    return SceneGeometry("hand", np.concatenate(verts), np.concatenate(tris), np.concatenate(fclass),
                         np.concatenate(finst), CLASS_NAMES, tuple(insts))


def square_room(size: float = 10.0, inner_wall_to: float | None = None) -> SceneGeometry:
    """An empty size x size room (walls 0.1 m thick centred on its edges); optionally a wall
    along x = size/2 from y = 0 up to ``inner_wall_to``."""
    t = meshes.WALL_THICKNESS_M / 2
    parts = [("floor", meshes.floor_quad((0, 0), (size, size))),
             ("wall", meshes.wall((-t, 0), (size + t, 0))), ("wall", meshes.wall((-t, size), (size + t, size))),
             ("wall", meshes.wall((0, 0), (0, size))), ("wall", meshes.wall((size, 0), (size, size)))]
    if inner_wall_to is not None:
        parts.append(("wall", meshes.wall((size / 2, 0), (size / 2, inner_wall_to))))
    return scene_from(parts)


@pytest.fixture(scope="module")
def room_with_wall():
    scene = square_room(10.0, inner_wall_to=6.0)
    return scene, build_free_space(scene, robot_radius_m=R)


def test_cells_round_trip():
    grid = FreeSpaceGrid(free=np.ones((20, 30), bool), origin_w=np.array([-1.0, 2.0]))
    cells = np.array([[0, 0], [19, 29], [5, 7]])
    np.testing.assert_array_equal(grid.world_to_cell(grid.cell_to_world(cells)), cells)
    # (x, y) = (-1 + 0.05 * 7.5, 2 + 0.05 * 5.5) lies in row 5, column 7.
    np.testing.assert_array_equal(grid.world_to_cell(np.array([-1 + 0.375, 2 + 0.275])), [5, 7])
    assert not grid.is_free_w(np.array([-5.0, 0.0]))  # off the grid


def test_inflation_keeps_the_robot_radius_from_walls(room_with_wall):
    _, grid = room_with_wall
    # Wall faces: the outer walls' inner faces at 0.05 and 9.95; the inner wall's at 4.95 / 5.05.
    assert grid.is_free_w(np.array([3.0, 3.0]))
    assert not grid.is_free_w(np.array([0.05 + R - 0.03, 3.0]))  # closer than the radius
    assert grid.is_free_w(np.array([0.05 + R + 0.08, 3.0]))
    assert not grid.is_free_w(np.array([5.0, 3.0]))  # in the inner wall
    assert not grid.is_free_w(np.array([-0.5, 3.0]))  # outside: no floor
    # No free cell centre is closer to a wall face than the radius (minus float slack).
    centres = grid.cell_to_world(np.argwhere(grid.free))
    gap_x = np.minimum.reduce([centres[:, 0] - 0.05, 9.95 - centres[:, 0]])
    gap_y = np.minimum(centres[:, 1] - 0.05, 9.95 - centres[:, 1])
    assert min(gap_x.min(), gap_y.min()) >= R - 1e-6
    near_inner = centres[centres[:, 1] < 6.0]
    assert np.abs(near_inner[:, 0] - 5.0).min() >= 0.05 + R - 1e-6


def test_geodesic_matches_hand_worked_paths(room_with_wall):
    _, grid = room_with_wall
    dist = grid.geodesic_distance(np.array([[7.025, 3.025]]))

    def at(x, y):
        r, c = grid.world_to_cell(np.array([x, y]))
        return float(dist[r, c])

    assert at(7.025, 3.025) == pytest.approx(0.0, abs=1e-6)
    # Straight along x, no obstacle: exactly |dx| on the grid.
    assert at(9.025, 3.025) == pytest.approx(2.0, abs=1e-4)
    # A 45-degree diagonal: |dx| * sqrt(2).
    assert at(8.025, 4.025) == pytest.approx(np.sqrt(2.0), abs=1e-4)
    # Around the wall's end, from (3, 3) to (7, 3): the Euclidean shortest path hugs the wall
    # inflated by the clearance rho, i.e. the hull of A, B and the inflated wall top, less the
    # straight bottom edge |AB|. The grid inflates by rho = R + cell/2 measured between cell
    # centres (up to one more cell of geometry), and an 8-connected path is longer than the
    # Euclidean one by at most 1 / cos(22.5 deg) - 1 = 8.24 %.
    got = at(3.025, 3.025)
    assert euclid_around_wall_tip(R + CELL / 2) <= got <= 1.0824 * euclid_around_wall_tip(R + CELL / 2 + CELL)
    assert got > 4.0 + 3.0  # far more than the 4 m straight through the wall


def euclid_around_wall_tip(rho: float) -> float:
    """Shortest Euclidean path (3, 3) -> (7, 3) over the top of the wall [4.95, 5.05] x [0, 6]
    inflated by ``rho``: the convex hull's perimeter minus the straight edge A-B."""
    a = np.deg2rad(np.arange(0, 181))
    top = [(4.95 + rho * np.cos(t), 6.0 + rho * np.sin(t)) for t in a if np.cos(t) <= 0]
    top += [(5.05 + rho * np.cos(t), 6.0 + rho * np.sin(t)) for t in a if np.cos(t) >= 0]
    pts = np.array(top + [(4.95 - rho, 3.0), (5.05 + rho, 3.0), (3.0, 3.0), (7.0, 3.0)])
    hull = pts[ConvexHull(pts).vertices]
    return float(np.linalg.norm(hull - np.roll(hull, 1, axis=0), axis=1).sum() - 4.0)


def reference_dijkstra(free: np.ndarray, sources: list[tuple[int, int]], cell: float) -> np.ndarray:
    """Plain heapq Dijkstra with the same moves: 4 straight, 4 diagonal that cut no corner."""
    h, w = free.shape
    out = np.full((h, w), np.inf)
    heap = [(0.0, r, c) for r, c in sources]
    for _, r, c in heap:
        out[r, c] = 0.0
    while heap:
        d, r, c = heapq.heappop(heap)
        if d > out[r, c]:
            continue
        for dr in (-1, 0, 1):
            for dc in (-1, 0, 1):
                if dr == dc == 0:
                    continue
                rr, cc = r + dr, c + dc
                if not (0 <= rr < h and 0 <= cc < w and free[rr, cc]):
                    continue
                if dr and dc and not (free[r + dr, c] and free[r, c + dc]):
                    continue
                nd = d + cell * (np.sqrt(2.0) if dr and dc else 1.0)
                if nd < out[rr, cc] - 1e-12:
                    out[rr, cc] = nd
                    heapq.heappush(heap, (nd, rr, cc))
    return out


def test_geodesic_equals_brute_force_dijkstra():
    rng = np.random.default_rng(7)
    free = rng.random((40, 50)) > 0.3  # a maze of random obstacles, several components
    grid = FreeSpaceGrid(free=free, origin_w=np.array([0.0, 0.0]))
    cells = [tuple(c) for c in np.argwhere(free)[[3, 400]]]
    goals = grid.cell_to_world(np.array(cells))
    got = grid.geodesic_distance(goals)
    want = reference_dijkstra(free, cells, CELL)
    np.testing.assert_allclose(got, want.astype(np.float32), rtol=1e-5, atol=1e-6)
    assert np.isinf(got[~free]).all()
    assert np.isinf(got).any() and np.isfinite(got).sum() > 100


def test_goal_inside_an_obstacle_starts_from_the_nearest_free_cell():
    free = np.ones((20, 20), bool)
    free[8:12, 8:12] = False  # a 20 cm block
    grid = FreeSpaceGrid(free=free, origin_w=np.array([0.0, 0.0]))
    goal = grid.cell_to_world(np.array([9, 9]))  # inside the block
    dist = grid.geodesic_distance(goal[None])
    # The nearest free cell is (9, 7) or (7, 9), 2 cells away: it reads 2 cells.
    assert dist.min() == pytest.approx(2 * CELL, abs=1e-6)
    assert np.isfinite(dist[free]).all()


def test_sealed_room_is_unreachable():
    t = meshes.WALL_THICKNESS_M / 2
    closet = [("wall", meshes.wall((6.0 - t, 6.0), (8.0 + t, 6.0))), ("wall", meshes.wall((6.0 - t, 8.0), (8.0 + t, 8.0))),
              ("wall", meshes.wall((6.0, 6.0), (6.0, 8.0))), ("wall", meshes.wall((8.0, 6.0), (8.0, 8.0)))]
    base = [("floor", meshes.floor_quad((0, 0), (10, 10))),
            ("wall", meshes.wall((-t, 0), (10 + t, 0))), ("wall", meshes.wall((-t, 10), (10 + t, 10))),
            ("wall", meshes.wall((0, 0), (0, 10))), ("wall", meshes.wall((10, 0), (10, 10)))]
    grid = build_free_space(scene_from(base + closet), robot_radius_m=R)
    dist = grid.geodesic_distance(np.array([[2.0, 2.0]]))
    inside = grid.world_to_cell(np.array([7.0, 7.0]))
    outside = grid.world_to_cell(np.array([4.0, 9.0]))
    assert grid.free[inside[0], inside[1]]
    assert np.isinf(dist[inside[0], inside[1]])
    assert np.isfinite(dist[outside[0], outside[1]])
    reach = grid.reachable_from(np.array([[2.0, 2.0]]))
    assert reach[outside[0], outside[1]] and not reach[inside[0], inside[1]]


def test_heights_outside_the_robot_slab_do_not_block():
    shelf_above = meshes.box((2.0, 2.0, 1.5), (3.0, 3.0, 1.6))  # above a 1.4 m robot
    rug = meshes.box((5.0, 5.0, 0.0), (6.0, 6.0, 0.01))  # flatter than 2 cm
    table = meshes.box((7.0, 2.0, 0.7), (8.0, 3.0, 0.75))  # a table top: the robot can't pass
    scene = scene_from([("floor", meshes.floor_quad((0, 0), (10, 10))), ("shelf", shelf_above), ("floor", rug),
                        ("dining_table", table)])
    grid = build_free_space(scene, robot_radius_m=R, robot_height_m=1.4)
    assert grid.is_free_w(np.array([2.5, 2.5]))
    assert grid.is_free_w(np.array([5.5, 5.5]))
    assert not grid.is_free_w(np.array([7.5, 2.5]))
    low = build_free_space(scene, robot_radius_m=R, robot_height_m=1.55)
    assert not low.is_free_w(np.array([2.5, 2.5]))


def test_rasterize_marks_a_vertical_wall_and_a_diagonal_sliver():
    tri = np.array([[[0.0, 0.0], [1.0, 1.0], [1.0, 1.0]]])  # degenerate: a 45-degree segment
    grid = rasterize_triangles_xy(tri, np.array([0.0, 0.0]), CELL, (20, 20))
    assert all(grid[i, i] for i in range(20))
    assert grid.sum() < 3 * 20  # a thin line, not its bounding box


def test_geodesic_on_a_20_m_home_reaches_every_free_cell():
    # Speed is measured in kernels/ (a benchmark figure), not asserted here.
    free = np.ones((400, 400), bool)
    free[:380, 200:204] = False
    grid = FreeSpaceGrid(free=free, origin_w=np.array([0.0, 0.0]))
    grid.geodesic_distance(np.array([[1.0, 1.0]]))  # builds and caches the graph
    dist = grid.geodesic_distance(np.array([[1.0, 1.0], [15.0, 3.0]]))
    assert np.isfinite(dist[free]).all()
