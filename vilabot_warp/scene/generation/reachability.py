"""Stage 4: the robot start region, receptacle viewpoints, and the whole-home reachability check.

On the finished obstacle triangles (structure, furniture, people) the free-space grid is built
(``free_space.build_free_space``); the robot start region is the roomiest free spot of the first
``placement_rules.START_ROOMS`` kind the home has; every receptacle gets viewpoints on free cells
reachable from there, in its room, with a clear line to it. Then, on a grid with the roomier
``HomeConfig.route_clearance_m``, every receptacle, person and room must still be reachable. No
random draws: an attempt that fails here is thrown away.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import ndimage

from vilabot_warp.scene.free_space import FreeSpaceGrid, build_free_space
from vilabot_warp.scene.generation.layout import HomeConfig, HumanAnchor
from vilabot_warp.scene.generation.people import People
from vilabot_warp.scene.generation.rects import rect_distance
from vilabot_warp.scene.geometry import SceneGeometry
from vilabot_warp.scene.placement_rules import START_ROOMS

#: Farthest-point sampling starts from the candidate nearest this distance (m) to the receptacle.
_FPS_START_M = 0.6
#: The line of sight ignores its last stretch (m), where the receptacle's own cells begin.
_SIGHT_END_M = 0.08
_SIGHT_SAMPLES = 24


@dataclass(frozen=True, eq=False)
class Survey:
    """What the reachability stage found: the start region ((2, 2) float32, m), viewpoints
    (item index -> [[x, y, yaw], ...] float32-rounded) and the reachable alternative anchors."""

    start_region: np.ndarray
    viewpoints: dict[int, list]
    alternatives: tuple[HumanAnchor, ...]


def survey(obstacles: SceneGeometry, rooms, items, people: People, cfg: HomeConfig) -> Survey | None:
    """Start region, viewpoints and reachable anchors, or None when anything is unreachable."""
    grid = build_free_space(obstacles, cfg.robot_radius_m, cfg.robot_height_m)
    start = start_region(grid, rooms)
    if start is None:
        return None
    reachable = grid.reachable_from(start.mean(axis=0, keepdims=True))
    viewpoints = receptacle_viewpoints(grid, reachable, rooms, items, cfg)
    if viewpoints is None:
        return None
    roomy = build_free_space(obstacles, cfg.route_clearance_m, cfg.robot_height_m)
    assert roomy.free.shape == grid.free.shape  # same bounds and cells, another radius
    roomy_reach = roomy.reachable_from(start.mean(axis=0, keepdims=True))
    for i, it in enumerate(items):
        if it.is_receptacle and not any(roomy_reach[tuple(roomy.world_to_cell(np.array(v[:2])))]
                                        for v in viewpoints[i]):
            return None
    centers = grid.cell_to_world(np.stack(np.indices(grid.free.shape), -1))
    reach_pts = centers[reachable & roomy_reach]

    def served(a: HumanAnchor) -> bool:
        return bool(np.any(np.hypot(reach_pts[:, 0] - a.x, reach_pts[:, 1] - a.y) <= cfg.person_reach_m))

    if not all(served(p.spot) for p in people.persons):
        return None
    # Alternative (standing) anchors must be free for a person and reachable.
    alts = tuple(a for a in people.alternatives if served(a) and grid.is_free_w(np.array([a.x, a.y])))
    for room in rooms:  # every room reachable
        ilo, ihi = room.interior()
        inside = ((reach_pts[:, 0] > ilo[0]) & (reach_pts[:, 0] < ihi[0])
                  & (reach_pts[:, 1] > ilo[1]) & (reach_pts[:, 1] < ihi[1]))
        if not inside.any():
            return None
    return Survey(start, viewpoints, alts)


def start_region(grid: FreeSpaceGrid, rooms) -> np.ndarray | None:
    """A square around the roomiest free cell of the first ``START_ROOMS`` kind with free floor."""
    clearance = ndimage.distance_transform_edt(grid.free) * grid.cell_m
    centers = grid.cell_to_world(np.stack(np.indices(grid.free.shape), -1))
    for kind in START_ROOMS:
        mask = np.zeros(grid.free.shape, bool)
        for r in rooms:
            if r.kind == kind:
                ilo, ihi = r.interior()
                mask |= ((centers[..., 0] > ilo[0]) & (centers[..., 0] < ihi[0])
                         & (centers[..., 1] > ilo[1]) & (centers[..., 1] < ihi[1]))
        score = np.where(mask & grid.free, clearance, 0.0)
        if score.max() <= 0:
            continue
        row, col = np.unravel_index(int(np.argmax(score)), score.shape)
        cx, cy = grid.cell_to_world(np.array([row, col]))
        half = float(np.clip(score[row, col] / np.sqrt(2.0) - grid.cell_m, 0.1, 0.5))
        return np.array([[cx - half, cy - half], [cx + half, cy + half]], np.float32)
    return None


def receptacle_viewpoints(grid: FreeSpaceGrid, reachable: np.ndarray, rooms, items,
                          cfg: HomeConfig) -> dict[int, list] | None:
    """Viewpoints of every receptacle (item index -> rows), or None when one has none."""
    centers = grid.cell_to_world(np.stack(np.indices(grid.free.shape), -1))
    out = {}
    for i, it in enumerate(items):
        if not it.is_receptacle:
            continue
        cand = _candidates(grid, reachable, centers, it.rect, rooms[it.room], cfg)
        if len(cand) == 0:
            return None
        x0, y0, x1, y1 = it.rect
        vps = []
        for k in _spread(cand, it.rect, cfg.max_viewpoints):
            px, py = cand[k]
            qx, qy = np.clip(px, x0, x1), np.clip(py, y0, y1)
            yaw = float(np.arctan2(qy - py, qx - px))  # facing the nearest point of the footprint
            vps.append([float(np.float32(px)), float(np.float32(py)), float(np.float32(yaw))])
        out[i] = vps
    return out


def _candidates(grid: FreeSpaceGrid, reachable, centers, rect, room, cfg: HomeConfig) -> np.ndarray:
    """(N, 2) reachable lattice cells in the room, in the band around ``rect``, with a clear line."""
    lo, hi = cfg.viewpoint_near_m, cfg.viewpoint_distance_m[1]
    x0, y0, x1, y1 = rect
    pad = hi + grid.cell_m
    (r0, c0), (r1, c1) = grid.world_to_cell(np.array([[x0 - pad, y0 - pad], [x1 + pad, y1 + pad]]))
    r0, c0 = max(r0, 0), max(c0, 0)
    sub = centers[r0:r1 + 1, c0:c1 + 1]
    ok = reachable[r0:r1 + 1, c0:c1 + 1]
    d = rect_distance(sub[..., 0], sub[..., 1], rect)
    ilo, ihi = room.interior()
    in_room = ((sub[..., 0] > ilo[0]) & (sub[..., 0] < ihi[0])
               & (sub[..., 1] > ilo[1]) & (sub[..., 1] < ihi[1]))
    rows, cols = np.indices(ok.shape)
    # Viewpoints on a lattice of every other cell (0.1 m at 5 cm cells), fixed to the world grid,
    # so that every free pose in the band lies within ~0.07 m of one: the skills' 0.1 m success
    # test then means "a good pose to see and reach it" (HomeRobot's viewpoints are dense for the
    # same reason), not "find one of a few hidden points".
    stride = cfg.viewpoint_stride_cells
    on_lattice = (((rows + r0) % stride) == 0) & (((cols + c0) % stride) == 0)
    keep = ok & in_room & (d >= lo) & (d <= hi) & on_lattice
    cand = sub[keep]
    return cand[_line_of_sight(grid, cand, rect)]


def _spread(cand: np.ndarray, rect, cap: int) -> list[int]:
    """Indices of at most ``cap`` candidates: all of them, or a farthest-point sample that keeps
    the cap spread evenly round the receptacle."""
    if len(cand) <= cap:
        return list(range(len(cand)))
    dist = rect_distance(cand[:, 0], cand[:, 1], rect)
    chosen = [int(np.argmin(np.abs(dist - _FPS_START_M) + 1e-6 * np.arange(len(cand))))]
    gap = np.linalg.norm(cand - cand[chosen[0]], axis=1)
    while len(chosen) < cap:
        nxt = int(np.argmax(gap))
        chosen.append(nxt)
        gap = np.minimum(gap, np.linalg.norm(cand - cand[nxt], axis=1))
    return chosen


def _line_of_sight(grid: FreeSpaceGrid, points: np.ndarray, rect) -> np.ndarray:
    """(N,) bool: nothing blocks the straight line from each point to the nearest point of
    ``rect`` (the last 8 cm, where the receptacle's own cells begin, excepted)."""
    if len(points) == 0 or grid.blocked is None:
        return np.ones(len(points), bool)
    q = np.stack([np.clip(points[:, 0], rect[0], rect[2]), np.clip(points[:, 1], rect[1], rect[3])], 1)
    seg = q - points
    length = np.linalg.norm(seg, axis=1, keepdims=True)
    t = np.linspace(0.0, 1.0, _SIGHT_SAMPLES)[None, :, None]
    usable = (length[:, None] * t) <= (length[:, None] - _SIGHT_END_M)  # (N, samples, 1)
    samples = points[:, None] + t * seg[:, None]
    cells = grid.world_to_cell(samples)
    h, w = grid.blocked.shape
    hit = grid.blocked[np.clip(cells[..., 0], 0, h - 1), np.clip(cells[..., 1], 0, w - 1)]
    return ~np.any(hit & usable[..., 0], axis=1)
