"""An egocentric top-down semantic map, built from depth and segmentation masks by Warp kernels.

The classical skills see what the policies see: a depth image, per-skill binary mask channels
(goal object, start receptacles, target receptacles, person) and the base pose relative to the
episode start. Nothing privileged: no world map, no object positions.

Map frame: the episode-start base frame (x forward at the start, y left, z up from the floor),
metres. Cell (row, col) covers x in [(col - G/2) * cell, (col - G/2 + 1) * cell) and
y in [(row - G/2) * cell, ...): row follows +y, col follows +x, the start is the centre cell.
Plot with ``origin="lower"``.

Per env the map holds three uint8 layers (0/1):
  obstacle   a depth point between ``obstacle_min_height_m`` and ``obstacle_max_height_m``
             above the floor fell in the cell;
  explored   the cell was seen: a floor point, an obstacle point, a cell crossed by a column's
             free ray (from the camera up to the column's nearest non-floor point), or the
             robot's own footprint;
  semantic   per mask channel, a masked pixel's point fell in the cell (any height).

With ``MapConfig.count_labels`` it also counts, per cell, every point that fell in it
(``point_hits``, (B, G, G) int32) and, per channel, the masked ones (``label_hits``, (B, C, G, G)
int32), over the episode: their ratio is the share of the cell's points that were labelled, so
a cell that only a few of the frames that saw it labelled has a low one.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import warp as wp

from vilabot_warp.conventions import GRID_CELL_M
from vilabot_warp.errors import UserError
from vilabot_warp.sensors.camera import focal_px
from vilabot_warp.sensors.types import CameraIntrinsics
from vilabot_warp.sensors.warp_backend import init_warp


@dataclass(frozen=True)
class MapConfig:
    """Attributes:
    size_cells: G, the map is G x G cells centred on the start.
    cell_m: cell size, m.
    obstacle_min_height_m, obstacle_max_height_m: a point between these heights above the floor
        is an obstacle (below: floor; above: overhanging, ignored for obstacles).
    max_depth_m: depth beyond this is not trusted (ignored).
    robot_radius_m: the footprint marked explored (free) at every update.
    count_labels: also count the points and the labelled points per cell (``SemanticMap.label_hits``).
    """

    size_cells: int = 480
    cell_m: float = GRID_CELL_M
    obstacle_min_height_m: float = 0.10
    obstacle_max_height_m: float = 1.50
    max_depth_m: float = 6.0
    robot_radius_m: float = 0.17
    count_labels: bool = False


@wp.func
def camera_ray(u: int, v: int, cx: float, cy: float, f: float, yaw: float, pitch: float) -> wp.vec3:
    """World direction of pixel (u, v) scaled so its component along the optical axis is 1.

    Pixel centres at (u + 0.5, v + 0.5); row 0 is the top, column 0 the left.
    forward = (cos yaw cos pitch, sin yaw cos pitch, sin pitch), right = (sin yaw, -cos yaw, 0),
    up = right x forward.
    """
    xn = (float(u) + 0.5 - cx) / f
    yn = (cy - (float(v) + 0.5)) / f
    cyaw = wp.cos(yaw)
    syaw = wp.sin(yaw)
    cp = wp.cos(pitch)
    sp = wp.sin(pitch)
    fwd = wp.vec3(cyaw * cp, syaw * cp, sp)
    right = wp.vec3(syaw, -cyaw, 0.0)
    up = wp.vec3(-cyaw * sp, -syaw * sp, cp)
    return fwd + xn * right + yn * up


@wp.kernel
def camera_basis_kernel(camera: wp.array2d(dtype=wp.float32), basis: wp.array2d(dtype=wp.vec3)):
    """One thread per env: the camera's forward, right and up axes (``camera_ray``'s), once per
    frame: the map kernels took half their time in the four sines and cosines of every pixel."""
    b = wp.tid()
    cyaw = wp.cos(camera[b, 3])
    syaw = wp.sin(camera[b, 3])
    cp = wp.cos(camera[b, 4])
    sp = wp.sin(camera[b, 4])
    basis[b, 0] = wp.vec3(cyaw * cp, syaw * cp, sp)
    basis[b, 1] = wp.vec3(syaw, -cyaw, 0.0)
    basis[b, 2] = wp.vec3(-cyaw * sp, -syaw * sp, cp)


@wp.func
def basis_ray(u: int, v: int, cx: float, cy: float, f: float, fwd: wp.vec3, right: wp.vec3, up: wp.vec3) -> wp.vec3:
    """``camera_ray`` from the camera's axes (``camera_basis_kernel``): the same floats, bit for bit."""
    xn = (float(u) + 0.5 - cx) / f
    yn = (cy - (float(v) + 0.5)) / f
    return fwd + xn * right + yn * up


@wp.kernel
def unproject_kernel(
    depth: wp.array3d(dtype=wp.float32),
    camera: wp.array2d(dtype=wp.float32),
    cx: float,
    cy: float,
    f: float,
    points: wp.array4d(dtype=wp.float32),
):
    """One thread per pixel: its point in the map frame (B, H, W, 3), m; NaN where no return."""
    b, v, u = wp.tid()
    d = depth[b, v, u]
    if d <= 0.0:
        for k in range(3):
            points[b, v, u, k] = wp.nan
        return
    ray = camera_ray(u, v, cx, cy, f, camera[b, 3], camera[b, 4])
    points[b, v, u, 0] = camera[b, 0] + d * ray[0]
    points[b, v, u, 1] = camera[b, 1] + d * ray[1]
    points[b, v, u, 2] = camera[b, 2] + d * ray[2]


@wp.kernel
def mark_points_kernel(
    depth: wp.array3d(dtype=wp.float32),
    masks: wp.array4d(dtype=wp.uint8),
    camera: wp.array2d(dtype=wp.float32),
    basis: wp.array2d(dtype=wp.vec3),
    active: wp.array(dtype=wp.int32),
    cx: float,
    cy: float,
    f: float,
    cell_m: float,
    half: int,
    min_h: float,
    max_h: float,
    max_depth: float,
    count: int,
    obstacle: wp.array3d(dtype=wp.uint8),
    explored: wp.array3d(dtype=wp.uint8),
    semantic: wp.array4d(dtype=wp.uint8),
    point_hits: wp.array3d(dtype=wp.int32),
    label_hits: wp.array4d(dtype=wp.int32),
):
    """One thread per (env, image row): unproject each pixel and mark the cell its point falls in
    (with ``count`` 1, count it in ``point_hits`` and, per labelled channel, ``label_hits``).

    camera rows: (x m, y m, z m above floor, yaw rad, pitch rad) in the map frame; basis rows: its
    axes (``camera_basis_kernel``). A thread walks a whole row because on the CPU a thread per
    pixel spent half the kernel starting threads (8.3 against 4.2 ms for 11 cameras at 160x120);
    every write sets a flag, so the maps do not depend on the order.
    """
    b, v = wp.tid()
    if active[b] == 0:
        return
    fwd = basis[b, 0]
    right = basis[b, 1]
    up = basis[b, 2]
    g = obstacle.shape[1]
    for u in range(depth.shape[2]):
        d = depth[b, v, u]
        if d > 0.0 and d <= max_depth:
            ray = basis_ray(u, v, cx, cy, f, fwd, right, up)
            px = camera[b, 0] + d * ray[0]
            py = camera[b, 1] + d * ray[1]
            pz = camera[b, 2] + d * ray[2]
            col = int(wp.floor(px / cell_m)) + half
            row = int(wp.floor(py / cell_m)) + half
            if row >= 0 and row < g and col >= 0 and col < g:
                if pz < max_h:
                    explored[b, row, col] = wp.uint8(1)
                    if pz >= min_h:
                        obstacle[b, row, col] = wp.uint8(1)
                if count != 0:
                    wp.atomic_add(point_hits, b, row, col, 1)
                for ch in range(masks.shape[1]):
                    if masks[b, ch, v, u] != wp.uint8(0):
                        semantic[b, ch, row, col] = wp.uint8(1)
                        if count != 0:
                            wp.atomic_add(label_hits, b, ch, row, col, 1)


@wp.kernel
def mark_free_rays_kernel(
    depth: wp.array3d(dtype=wp.float32),
    camera: wp.array2d(dtype=wp.float32),
    basis: wp.array2d(dtype=wp.vec3),
    active: wp.array(dtype=wp.int32),
    cx: float,
    cy: float,
    f: float,
    cell_m: float,
    half: int,
    min_h: float,
    max_depth: float,
    explored: wp.array3d(dtype=wp.uint8),
):
    """One thread per (env, image column): mark explored the cells along the column's free range.

    The free range is the horizontal distance to the column's nearest non-floor point (anything
    at or above ``min_h``), or to its farthest floor point when it sees only floor. The ray runs
    along the column's azimuth at the camera's horizon.
    """
    b, u = wp.tid()
    if active[b] == 0:
        return
    yaw = camera[b, 3]
    pitch = camera[b, 4]
    ex = camera[b, 0]
    ey = camera[b, 1]
    ez = camera[b, 2]
    fwd = basis[b, 0]
    right = basis[b, 1]
    up = basis[b, 2]
    # float(...) makes these Warp dynamic variables (mutable inside the loop).
    nearest_block = float(1.0e9)  # noqa: UP018
    farthest_floor = float(0.0)  # noqa: UP018
    for v in range(depth.shape[1]):
        d = depth[b, v, u]
        if d > 0.0 and d <= max_depth:
            ray = basis_ray(u, v, cx, cy, f, fwd, right, up)
            hx = d * ray[0]
            hy = d * ray[1]
            pz = ez + d * ray[2]
            r = wp.sqrt(hx * hx + hy * hy)
            if pz < min_h:
                farthest_floor = wp.max(farthest_floor, r)
            else:
                nearest_block = wp.min(nearest_block, r)
    free = wp.min(farthest_floor, nearest_block)
    if nearest_block < 1.0e8:
        free = nearest_block
    xn = (float(u) + 0.5 - cx) / f
    az = yaw + wp.atan2(-xn * wp.cos(pitch), 1.0)
    dx = wp.cos(az)
    dy = wp.sin(az)
    g = explored.shape[1]
    n = int(free / (0.5 * cell_m))
    for k in range(n):
        t = float(k) * 0.5 * cell_m
        col = int(wp.floor((ex + t * dx) / cell_m)) + half
        row = int(wp.floor((ey + t * dy) / cell_m)) + half
        if row >= 0 and row < g and col >= 0 and col < g:
            explored[b, row, col] = wp.uint8(1)


@wp.kernel
def mark_footprint_kernel(
    camera: wp.array2d(dtype=wp.float32),
    active: wp.array(dtype=wp.int32),
    cell_m: float,
    half: int,
    radius_cells: int,
    explored: wp.array3d(dtype=wp.uint8),
    obstacle: wp.array3d(dtype=wp.uint8),
):
    """One thread per (env, dr, dc) in the footprint's box: the base stands on free floor."""
    b, i, j = wp.tid()
    if active[b] == 0:
        return
    dr = i - radius_cells
    dc = j - radius_cells
    if dr * dr + dc * dc > radius_cells * radius_cells:
        return
    g = explored.shape[1]
    col = int(wp.floor(camera[b, 0] / cell_m)) + half + dc
    row = int(wp.floor(camera[b, 1] / cell_m)) + half + dr
    if row >= 0 and row < g and col >= 0 and col < g:
        explored[b, row, col] = wp.uint8(1)
        obstacle[b, row, col] = wp.uint8(0)


def unproject(depth: np.ndarray, camera: np.ndarray, intrinsics: CameraIntrinsics, device: str = "cpu") -> np.ndarray:
    """(B, H, W) z-depth and (B, 5) camera rows -> (B, H, W, 3) map-frame points, m (NaN: no return)."""
    init_warp()  # before Warp's first use: its banner would otherwise go to stdout
    depth = np.ascontiguousarray(depth, dtype=np.float32)
    b, h, w = depth.shape
    out = wp.zeros((b, h, w, 3), dtype=wp.float32, device=device)
    wp.launch(
        unproject_kernel,
        dim=(b, h, w),
        inputs=[wp.array(depth, dtype=wp.float32, device=device),
                wp.array(np.ascontiguousarray(camera, dtype=np.float32), dtype=wp.float32, device=device),
                0.5 * w, 0.5 * h, focal_px(intrinsics)],
        outputs=[out],
        device=device,
    )
    return out.numpy()


class SemanticMap:
    """The maps of ``num_envs`` robots, on one Warp device.

    Attributes:
        obstacle: (B, G, G) uint8 wp.array, 1 = obstacle seen.
        explored: (B, G, G) uint8 wp.array, 1 = seen.
        semantic: (B, C, G, G) uint8 wp.array, 1 = a point of mask channel c fell here.
        point_hits: (B, G, G) int32 wp.array, the points that fell here (``count_labels``; else
            (B, 1, 1), unused).
        label_hits: (B, C, G, G) int32 wp.array, those of them in mask channel c (likewise).
    """

    def __init__(
        self,
        num_envs: int,
        num_channels: int,
        intrinsics: CameraIntrinsics,
        config: MapConfig = MapConfig(),
        device: str = "cpu",
    ):
        if num_envs < 1 or num_channels < 0:
            raise UserError(f"SemanticMap needs num_envs >= 1 and num_channels >= 0, got {num_envs}, {num_channels}")
        init_warp()
        self.num_envs = num_envs
        self.num_channels = num_channels
        self.intrinsics = intrinsics
        self.config = config
        self.device = device
        g = config.size_cells
        self.obstacle = wp.zeros((num_envs, g, g), dtype=wp.uint8, device=device)
        self.explored = wp.zeros((num_envs, g, g), dtype=wp.uint8, device=device)
        self.semantic = wp.zeros((num_envs, max(num_channels, 1), g, g), dtype=wp.uint8, device=device)
        k = g if config.count_labels else 1
        self.point_hits = wp.zeros((num_envs, k, k), dtype=wp.int32, device=device)
        self.label_hits = wp.zeros((num_envs, max(num_channels, 1), k, k), dtype=wp.int32, device=device)

    @property
    def half(self) -> int:
        return self.config.size_cells // 2

    def world_to_cell(self, xy: np.ndarray) -> np.ndarray:
        """(..., 2) map-frame x, y in m -> (..., 2) int (row, col)."""
        xy = np.asarray(xy, dtype=np.float64)
        col = np.floor(xy[..., 0] / self.config.cell_m).astype(np.int64) + self.half
        row = np.floor(xy[..., 1] / self.config.cell_m).astype(np.int64) + self.half
        return np.stack([row, col], axis=-1)

    def cell_to_world(self, rc: np.ndarray) -> np.ndarray:
        """(..., 2) (row, col) -> (..., 2) map-frame x, y of the cell centres, m."""
        rc = np.asarray(rc, dtype=np.float64)
        x = (rc[..., 1] - self.half + 0.5) * self.config.cell_m
        y = (rc[..., 0] - self.half + 0.5) * self.config.cell_m
        return np.stack([x, y], axis=-1)

    def reset(self, env_ids) -> None:
        """Clear the maps of ``env_ids`` (a new episode starts there)."""
        ids = np.asarray(env_ids, dtype=np.int64).reshape(-1)
        if ids.size == 0:
            return
        layers = (self.obstacle, self.explored, self.semantic)
        if self.config.count_labels:
            layers += (self.point_hits, self.label_hits)
        for layer in layers:
            host = layer.numpy()
            host[ids] = 0
            layer.assign(host)

    def clear_cells(self, env: int, cells: np.ndarray) -> None:
        """Forget the obstacle and explored marks of env ``env`` where ``cells`` (G, G) bool is
        True (they read unseen again); the semantic layers keep what was seen."""
        for layer in (self.obstacle, self.explored):
            host = layer.numpy()
            host[env][cells] = 0
            layer.assign(host)

    def update(self, depth: np.ndarray, masks: np.ndarray, camera: np.ndarray, active=None) -> None:
        """Fold one observation per env into the maps.

        Args:
            depth: (B, H, W) float32 z-depth, m; 0 = no return.
            masks: (B, C, H, W) uint8/bool mask channels (C = num_channels).
            camera: (B, 5) float32 rows (x m, y m, z m above floor, yaw rad, pitch rad): the camera
                in the map (episode-start) frame, from the pose sensor and the head joints.
            active: (B,) bool, envs to update (default all).
        """
        b, h, w = self.num_envs, self.intrinsics.height, self.intrinsics.width
        depth = np.ascontiguousarray(depth, dtype=np.float32)
        if depth.shape != (b, h, w):
            raise UserError(f"depth must be {(b, h, w)}, got {depth.shape}")
        masks = np.asarray(masks)
        if self.num_channels == 0:
            masks = np.zeros((b, 1, h, w), np.uint8)
        if masks.shape != (b, self.semantic.shape[1], h, w):
            raise UserError(f"masks must be {(b, self.semantic.shape[1], h, w)}, got {masks.shape}")
        masks = np.ascontiguousarray(masks.astype(np.uint8))
        camera = np.ascontiguousarray(camera, dtype=np.float32)
        if camera.shape != (b, 5) or not np.all(np.isfinite(camera)):
            raise UserError(f"camera must be a finite {(b, 5)} array, got shape {camera.shape}")
        act = np.ones(b, np.int32) if active is None else np.asarray(active).astype(np.int32)
        cfg = self.config
        f = focal_px(self.intrinsics)
        cx, cy = 0.5 * w, 0.5 * h
        dev = self.device
        depth_wp = wp.array(depth, dtype=wp.float32, device=dev)
        masks_wp = wp.array(masks, dtype=wp.uint8, device=dev)
        camera_wp = wp.array(camera, dtype=wp.float32, device=dev)
        active_wp = wp.array(act, dtype=wp.int32, device=dev)
        basis_wp = wp.empty((b, 3), dtype=wp.vec3, device=dev)
        wp.launch(camera_basis_kernel, dim=b, inputs=[camera_wp], outputs=[basis_wp], device=dev)
        wp.launch(
            mark_free_rays_kernel,
            dim=(b, w),
            inputs=[depth_wp, camera_wp, basis_wp, active_wp, cx, cy, f, cfg.cell_m, self.half,
                    cfg.obstacle_min_height_m, cfg.max_depth_m],
            outputs=[self.explored],
            device=dev,
        )
        wp.launch(
            mark_points_kernel,
            dim=(b, h),
            inputs=[depth_wp, masks_wp, camera_wp, basis_wp, active_wp, cx, cy, f, cfg.cell_m, self.half,
                    cfg.obstacle_min_height_m, cfg.obstacle_max_height_m, cfg.max_depth_m, int(cfg.count_labels)],
            outputs=[self.obstacle, self.explored, self.semantic, self.point_hits, self.label_hits],
            device=dev,
        )
        rad = int(np.ceil(cfg.robot_radius_m / cfg.cell_m))
        wp.launch(
            mark_footprint_kernel,
            dim=(b, 2 * rad + 1, 2 * rad + 1),
            inputs=[camera_wp, active_wp, cfg.cell_m, self.half, rad],
            outputs=[self.explored, self.obstacle],
            device=dev,
        )
