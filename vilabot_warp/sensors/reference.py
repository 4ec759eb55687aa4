"""Brute-force numpy ray cast (Moller-Trumbore against every triangle): the tests' ground truth.

Slow (O(rays x triangles)); meant for small meshes and small images. Dynamic instances are
applied the literal way: per camera, the moved instances' triangles are taken out and put back
transformed, then everything is cast.
"""

from __future__ import annotations

import numpy as np

from vilabot_warp.scene.geometry import SceneGeometry
from vilabot_warp.sensors.camera import validate_poses, world_rays
from vilabot_warp.sensors.types import CameraIntrinsics, CameraPoses, DynamicInstances, SensorImages


def intersect_all(origin: np.ndarray, dirs: np.ndarray, corners: np.ndarray, t_max: np.ndarray,
                  eps: float = 1e-12) -> tuple[np.ndarray, np.ndarray]:
    """Closest hit of rays (N, 3) from one origin against triangles (T, 3, 3), float64.

    Returns (N,) ray length (inf for none within t_max) and (N,) triangle index (-1 for none).
    """
    o = origin.astype(np.float64)
    v0 = corners[:, 0].astype(np.float64)
    e1 = corners[:, 1].astype(np.float64) - v0
    e2 = corners[:, 2].astype(np.float64) - v0
    best_t = np.full(dirs.shape[0], np.inf)
    best_f = np.full(dirs.shape[0], -1, np.int64)
    for lo in range(0, dirs.shape[0], 256):
        d = dirs[lo:lo + 256].astype(np.float64)
        p = np.cross(d[:, None, :], e2[None])                    # (n, T, 3)
        det = np.einsum("tk,ntk->nt", e1, p)
        ok = np.abs(det) > eps
        inv = np.where(ok, 1.0 / np.where(ok, det, 1.0), 0.0)
        s = o[None, None, :] - v0[None]                          # (1, T, 3)
        u = np.einsum("ntk,ntk->nt", np.broadcast_to(s, p.shape), p) * inv
        q = np.cross(np.broadcast_to(s, p.shape), e1[None])
        v = np.einsum("nk,ntk->nt", d, q) * inv
        t = np.einsum("tk,ntk->nt", e2, q) * inv
        hit = ok & (u >= 0) & (v >= 0) & (u + v <= 1) & (t > 0) & (t <= t_max[lo:lo + 256, None])
        t = np.where(hit, t, np.inf)
        f = np.argmin(t, axis=1)
        best_t[lo:lo + 256] = t[np.arange(t.shape[0]), f]
        best_f[lo:lo + 256] = np.where(np.isfinite(best_t[lo:lo + 256]), f, -1)
    return best_t, best_f


def _rz(a: float) -> np.ndarray:
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def reference_render(scenes: list[SceneGeometry], intrinsics: CameraIntrinsics, poses: CameraPoses,
                     dynamic: DynamicInstances | None = None) -> tuple[SensorImages, np.ndarray]:
    """Depth, class and instance images, plus (B, H, W, 3) camera-facing world normals."""
    poses = validate_poses(poses, len(scenes))
    rays = world_rays(intrinsics, poses).astype(np.float64)
    b, h, w = rays.shape[:3]
    depth = np.zeros((b, h, w), np.float32)
    cls = np.zeros((b, h, w), np.int32)
    inst = np.zeros((b, h, w), np.int32)
    normal = np.zeros((b, h, w, 3), np.float32)
    for cam in range(b):
        scene = scenes[int(poses.scene_index[cam])]
        corners = scene.vertices_w[scene.triangles].astype(np.float64)
        fcls, finst = scene.face_class, scene.face_instance
        if dynamic is not None:
            keep = np.ones(scene.num_triangles, bool)
            extra_c, extra_cls, extra_inst = [], [], []
            for iid, (dx, dy, dz, dyaw) in zip(dynamic.instance_id[cam], dynamic.motion[cam]):
                if iid == 0:
                    continue
                mask = finst == iid
                keep &= ~mask
                ins = scene.instance(int(iid))
                c = np.array([0.5 * (ins.aabb_min[0] + ins.aabb_max[0]), 0.5 * (ins.aabb_min[1] + ins.aabb_max[1]), 0.0])
                moved = (corners[mask] - c) @ _rz(float(dyaw)).T + c + np.array([dx, dy, dz])
                extra_c.append(moved)
                extra_cls.append(fcls[mask])
                extra_inst.append(finst[mask])
            corners = np.concatenate([corners[keep]] + extra_c)
            fcls = np.concatenate([fcls[keep]] + extra_cls)
            finst = np.concatenate([finst[keep]] + extra_inst)
        d = rays[cam].reshape(-1, 3)
        fwd = np.array([np.cos(poses.yaw[cam]) * np.cos(poses.pitch[cam]),
                        np.sin(poses.yaw[cam]) * np.cos(poses.pitch[cam]), np.sin(poses.pitch[cam])])
        cos_axis = d @ fwd
        t, f = intersect_all(poses.eye_w[cam].astype(np.float64), d, corners,
                             intrinsics.max_range_m / cos_axis)
        hit = f >= 0
        z = np.where(hit, t * cos_axis, 0.0)
        depth[cam] = z.reshape(h, w)
        cls[cam] = np.where(hit, fcls[np.maximum(f, 0)], 0).reshape(h, w)
        inst[cam] = np.where(hit, finst[np.maximum(f, 0)], 0).reshape(h, w)
        tri = corners[np.maximum(f, 0)]
        n = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
        n /= np.maximum(np.linalg.norm(n, axis=1, keepdims=True), 1e-30)
        n = np.where((np.einsum("nk,nk->n", n, d) > 0)[:, None], -n, n)
        normal[cam] = np.where(hit[:, None], n, 0.0).reshape(h, w, 3)
    return SensorImages(depth=depth, class_id=cls, instance_id=inst), normal
