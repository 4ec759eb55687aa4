"""The camera model every backend shares: pinhole rays, validation of intrinsics and poses.

Camera frame, built from yaw (about +Z, CCW from +X) and pitch (positive looking up), no roll:

- forward (the optical axis) f = (cos(yaw) cos(pitch), sin(yaw) cos(pitch), sin(pitch))
- left l = (-sin(yaw), cos(yaw), 0)
- up u = f x ... = (-cos(yaw) sin(pitch), -sin(yaw) sin(pitch), cos(pitch))

Pixel (row r, column c), row 0 at the top and column 0 at the left, looks along
``f + x (-l) + y (-u)`` with ``x = (c + 0.5 - W / 2) / focal`` and ``y = (r + 0.5 - H / 2) / focal``,
``focal = (W / 2) / tan(hfov / 2)`` (square pixels, so the vertical field of view follows from the
aspect). Depth is z-depth: the hit's distance along f, i.e. the ray length times
``cos_to_axis = 1 / |(1, x, y)|``. A ray whose z-depth exceeds ``max_range_m`` (or that hits
nothing) reads depth 0, class 0 and instance 0.
"""

from __future__ import annotations

import numpy as np

from vilabot_warp.errors import UserError
from vilabot_warp.sensors.types import CameraIntrinsics, CameraPoses

MAX_WIDTH = 640
MAX_HEIGHT = 480


def validate_intrinsics(intrinsics: CameraIntrinsics) -> None:
    """UserError unless the image size is 1..640 x 1..480 and hfov, range are sane."""
    w, h = intrinsics.width, intrinsics.height
    if not (isinstance(w, (int, np.integer)) and isinstance(h, (int, np.integer))):
        raise UserError(f"image size must be integers, got {w!r} x {h!r}")
    if not (1 <= w <= MAX_WIDTH and 1 <= h <= MAX_HEIGHT):
        raise UserError(f"image size {w}x{h} is outside 1..{MAX_WIDTH} x 1..{MAX_HEIGHT}")
    if not (np.isfinite(intrinsics.hfov_deg) and 0.0 < intrinsics.hfov_deg < 180.0):
        raise UserError(f"hfov must be in (0, 180) degrees, got {intrinsics.hfov_deg}")
    if not (np.isfinite(intrinsics.max_range_m) and intrinsics.max_range_m > 0.0):
        raise UserError(f"max range must be a positive number of metres, got {intrinsics.max_range_m}")


def focal_px(intrinsics: CameraIntrinsics) -> float:
    """Focal length, pixels (the same both ways)."""
    return 0.5 * intrinsics.width / np.tan(0.5 * np.deg2rad(intrinsics.hfov_deg))


def pixel_rays_c(intrinsics: CameraIntrinsics) -> np.ndarray:
    """(H, W, 3) float32 unit ray directions in the camera frame (forward, left, up).

    Component 0 is the cosine between the ray and the optical axis (z-depth = ray length x it).
    """
    f = focal_px(intrinsics)
    x = (np.arange(intrinsics.width, dtype=np.float64) + 0.5 - 0.5 * intrinsics.width) / f
    y = (np.arange(intrinsics.height, dtype=np.float64) + 0.5 - 0.5 * intrinsics.height) / f
    xx, yy = np.meshgrid(x, y)
    d = np.stack([np.ones_like(xx), -xx, -yy], axis=-1)
    d /= np.linalg.norm(d, axis=-1, keepdims=True)
    return d.astype(np.float32)


def camera_axes_w(yaw: np.ndarray, pitch: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(B, 3) forward, left and up axes in the world frame."""
    yaw = np.asarray(yaw, np.float64)
    pitch = np.asarray(pitch, np.float64)
    cy, sy, cp, sp = np.cos(yaw), np.sin(yaw), np.cos(pitch), np.sin(pitch)
    forward = np.stack([cy * cp, sy * cp, sp], axis=-1)
    left = np.stack([-sy, cy, np.zeros_like(cy)], axis=-1)
    up = np.stack([-cy * sp, -sy * sp, cp], axis=-1)
    return forward, left, up



def project_points(points_w: np.ndarray, eye_w: np.ndarray, yaw: float, pitch: float,
                   intrinsics: CameraIntrinsics) -> np.ndarray:
    """(P, 3) world points -> (P, 2) float64 continuous image coordinates (u, v), pixels, of one
    camera at ``eye_w`` (3,) m with ``yaw`` and ``pitch`` rad; NaN where a point lies behind the
    camera (z-depth <= 1 mm).

    The inverse of the pixel rays above: pixel (row r, column c) covers [c, c + 1) x [r, r + 1),
    so a point on pixel (r, c)'s centre ray projects to (c + 0.5, r + 0.5).
    """
    f = focal_px(intrinsics)
    forward, left, up = camera_axes_w(yaw, pitch)
    d = np.asarray(points_w, np.float64) - np.asarray(eye_w, np.float64)
    z = d @ forward
    with np.errstate(divide="ignore", invalid="ignore"):
        u = 0.5 * intrinsics.width - f * (d @ left) / z
        v = 0.5 * intrinsics.height - f * (d @ up) / z
    uv = np.stack([u, v], axis=1)
    uv[z <= 1e-3] = np.nan
    return uv

def world_rays(intrinsics: CameraIntrinsics, poses: CameraPoses) -> np.ndarray:
    """(B, H, W, 3) float32 unit world ray directions (numpy; the reference uses this)."""
    d_c = pixel_rays_c(intrinsics).astype(np.float64)
    f, l, u = camera_axes_w(poses.yaw, poses.pitch)
    rays = (d_c[None, ..., 0:1] * f[:, None, None, :] + d_c[None, ..., 1:2] * l[:, None, None, :]
            + d_c[None, ..., 2:3] * u[:, None, None, :])
    return rays.astype(np.float32)


def validate_poses(poses: CameraPoses, num_scenes: int) -> CameraPoses:
    """The poses as contiguous float32/int32 arrays, or UserError (shape, NaN, bad scene index)."""
    eye = np.ascontiguousarray(poses.eye_w, dtype=np.float32)
    yaw = np.ascontiguousarray(poses.yaw, dtype=np.float32).reshape(-1)
    pitch = np.ascontiguousarray(poses.pitch, dtype=np.float32).reshape(-1)
    scene = np.ascontiguousarray(poses.scene_index, dtype=np.int32).reshape(-1)
    if eye.ndim != 2 or eye.shape[1] != 3:
        raise UserError(f"eye_w must be (B, 3), got shape {eye.shape}")
    b = eye.shape[0]
    if b == 0:
        raise UserError("no cameras: the pose batch is empty")
    if yaw.shape[0] != b or pitch.shape[0] != b or scene.shape[0] != b:
        raise UserError(f"pose arrays disagree on B: eye {b}, yaw {yaw.shape[0]}, "
                        f"pitch {pitch.shape[0]}, scene_index {scene.shape[0]}")
    if not (np.isfinite(eye).all() and np.isfinite(yaw).all() and np.isfinite(pitch).all()):
        bad = np.flatnonzero(~(np.isfinite(eye).all(1) & np.isfinite(yaw) & np.isfinite(pitch)))
        raise UserError(f"camera pose has NaN or inf (camera {int(bad[0])})")
    if (scene < 0).any() or (scene >= num_scenes).any():
        raise UserError(f"scene_index must be in 0..{num_scenes - 1}, got {scene.min()}..{scene.max()}")
    return CameraPoses(eye_w=eye, yaw=yaw, pitch=pitch, scene_index=scene)
