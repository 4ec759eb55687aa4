"""Warp ray-cast backend: ``wp.Mesh`` + ``wp.mesh_query_ray``, CPU or CUDA.

Per home there are two meshes: the static one and the movable instances where the stage put
them (a moved instance is skipped there by re-casting just past it; only movable instances can
touch it, so the re-cast cannot step through the table an object rests on). Each occupied
``DynamicInstances`` slot casts that instance's own mesh, the ray brought into its local frame.

Warp's CPU backend runs a launch on one core; ``wp.launch`` releases the GIL, so on the CPU the
batch is split over one Python thread per core.
"""

from __future__ import annotations

import logging
import os
from concurrent.futures import ThreadPoolExecutor

import numpy as np
import warp as wp

from vilabot_warp import runtime
from vilabot_warp.sensors.scene_set import SceneSet, TriangleSet

#: How many moved instances one ray may pass through in the movable mesh before giving up.
MAX_RECAST = 8
#: Step past a skipped hit, in ray lengths (m): far below any object's thickness.
RECAST_EPS = 1.0e-5


@wp.func
def rot_z(v: wp.vec3, c: float, s: float):
    return wp.vec3(c * v[0] - s * v[1], s * v[0] + c * v[1], v[2])


@wp.kernel
def cast_kernel(
    static_ids: wp.array(dtype=wp.uint64),
    movable_ids: wp.array(dtype=wp.uint64),
    static_face_offset: wp.array(dtype=wp.int32),
    movable_face_offset: wp.array(dtype=wp.int32),
    static_face_class: wp.array(dtype=wp.int32),
    static_face_instance: wp.array(dtype=wp.int32),
    movable_face_class: wp.array(dtype=wp.int32),
    movable_face_instance: wp.array(dtype=wp.int32),
    inst_mesh_ids: wp.array(dtype=wp.uint64),
    inst_centre: wp.array(dtype=wp.vec3),
    inst_class: wp.array(dtype=wp.int32),
    inst_instance: wp.array(dtype=wp.int32),
    rays_c: wp.array2d(dtype=wp.vec3),
    eye_w: wp.array(dtype=wp.vec3),
    yaw: wp.array(dtype=wp.float32),
    pitch: wp.array(dtype=wp.float32),
    scene_index: wp.array(dtype=wp.int32),
    slot_instance: wp.array2d(dtype=wp.int32),
    slot_mesh: wp.array2d(dtype=wp.int32),
    slot_motion: wp.array2d(dtype=wp.vec4),
    num_slots: int,
    cam_offset: int,
    max_range: float,
    depth: wp.array3d(dtype=wp.float32),
    class_id: wp.array3d(dtype=wp.int32),
    instance_id: wp.array3d(dtype=wp.int32),
    normal_w: wp.array3d(dtype=wp.vec3),
):
    bl, r, c = wp.tid()
    b = bl + cam_offset
    cy = wp.cos(yaw[b])
    sy = wp.sin(yaw[b])
    cp = wp.cos(pitch[b])
    sp = wp.sin(pitch[b])
    fwd = wp.vec3(cy * cp, sy * cp, sp)
    left = wp.vec3(-sy, cy, 0.0)
    up = wp.vec3(-cy * sp, -sy * sp, cp)
    dc = rays_c[r, c]
    d = dc[0] * fwd + dc[1] * left + dc[2] * up
    o = eye_w[b]
    s = scene_index[b]
    # max_range is a z-depth; along this ray that is a length of max_range / cos.
    best_t = max_range / dc[0]
    hit = int(0)  # noqa: UP018, RUF046 - Warp types a loop-mutated variable by its constructor
    best_cls = int(0)  # noqa: UP018, RUF046 - Warp types a loop-mutated variable by its constructor
    best_inst = int(0)  # noqa: UP018, RUF046 - Warp types a loop-mutated variable by its constructor
    best_n = wp.vec3(0.0, 0.0, 0.0)

    sid = static_ids[s]
    if sid != wp.uint64(0):
        q = wp.mesh_query_ray(sid, o, d, best_t)
        if q.result:
            f = q.face + static_face_offset[s]
            best_t = q.t
            hit = 1
            best_cls = static_face_class[f]
            best_inst = static_face_instance[f]
            best_n = q.normal

    mid = movable_ids[s]
    if mid != wp.uint64(0):
        start = o
        travelled = float(0.0)  # noqa: UP018 - Warp types a loop-mutated variable by its constructor
        it = int(0)  # noqa: UP018, RUF046 - Warp types a loop-mutated variable by its constructor
        while it < MAX_RECAST:
            it += 1
            q = wp.mesh_query_ray(mid, start, d, best_t - travelled)
            if not q.result:
                break
            f = q.face + movable_face_offset[s]
            iid = movable_face_instance[f]
            moved = int(0)  # noqa: UP018, RUF046 - Warp types a loop-mutated variable by its constructor
            for k in range(num_slots):
                if slot_instance[b, k] == iid:
                    moved = 1
            if moved == 0:
                best_t = travelled + q.t
                hit = 1
                best_cls = movable_face_class[f]
                best_inst = iid
                best_n = q.normal
                break
            step = q.t + RECAST_EPS
            start = start + step * d
            travelled = travelled + step

    for k in range(num_slots):
        m = slot_mesh[b, k]
        if m >= 0:
            mo = slot_motion[b, k]
            ca = wp.cos(mo[3])
            sa = wp.sin(mo[3])
            o_l = rot_z(o - inst_centre[m] - wp.vec3(mo[0], mo[1], mo[2]), ca, -sa)
            d_l = rot_z(d, ca, -sa)
            q = wp.mesh_query_ray(inst_mesh_ids[m], o_l, d_l, best_t)
            if q.result:
                best_t = q.t
                hit = 1
                best_cls = inst_class[m]
                best_inst = inst_instance[m]
                best_n = rot_z(q.normal, ca, sa)

    if hit == 1:
        if wp.dot(best_n, d) > 0.0:
            best_n = -best_n
        depth[bl + cam_offset, r, c] = best_t * dc[0]
        class_id[b, r, c] = best_cls
        instance_id[b, r, c] = best_inst
        normal_w[b, r, c] = best_n
    else:
        depth[b, r, c] = 0.0
        class_id[b, r, c] = 0
        instance_id[b, r, c] = 0
        normal_w[b, r, c] = wp.vec3(0.0, 0.0, 0.0)


def _mesh(tris: TriangleSet, device: str) -> wp.Mesh | None:
    if tris.num_triangles == 0:
        return None
    return wp.Mesh(points=wp.array(tris.vertices, dtype=wp.vec3, device=device),
                   indices=wp.array(tris.triangles.reshape(-1), dtype=wp.int32, device=device))


def _concat_faces(parts: tuple[TriangleSet, ...]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    counts = np.array([p.num_triangles for p in parts], np.int64)
    offsets = np.concatenate([[0], np.cumsum(counts)[:-1]]).astype(np.int32)
    cls = np.concatenate([p.face_class for p in parts] + [np.zeros(1, np.int32)])
    inst = np.concatenate([p.face_instance for p in parts] + [np.zeros(1, np.int32)])
    return offsets, cls.astype(np.int32), inst.astype(np.int32)


def init_warp() -> None:
    """``wp.init`` with Warp's banner and module-load lines off: stdout carries results (--json).

    Its native "Could not find or load the NVIDIA CUDA driver" warning (a CPU-only machine, the
    usual case here) is hidden too, unless ``--verbose``.
    """
    wp.config.log_level = logging.WARNING
    with runtime.quiet_native_stderr():
        wp.init()


class WarpBackend:
    """Holds the device meshes and launches ``cast_kernel``; see ``RayCaster``."""

    def __init__(self, scene_set: SceneSet, rays_c: np.ndarray, max_range: float, device: str,
                 num_threads: int | None = None):
        init_warp()
        # Compile (or load from the cache) once here, not in two launch threads at once.
        wp.load_module(__name__, device=device)
        self.device = device
        self.max_range = float(max_range)
        self._meshes = []  # keep wp.Mesh objects alive: the kernel sees only their ids
        static_ids, movable_ids = [], []
        for st, mv in zip(scene_set.static, scene_set.movable):
            for tris, ids in ((st, static_ids), (mv, movable_ids)):
                mesh = _mesh(tris, device)
                self._meshes.append(mesh)
                ids.append(0 if mesh is None else mesh.id)
        inst_ids = []
        for mm in scene_set.movable_meshes:
            mesh = _mesh(mm.mesh, device)
            self._meshes.append(mesh)
            inst_ids.append(mesh.id)
        arr = lambda a, dt: wp.array(np.asarray(a), dtype=dt, device=device)
        so, sc, si = _concat_faces(scene_set.static)
        mo, mc, mi = _concat_faces(scene_set.movable)
        n_inst = max(1, len(inst_ids))
        self._const = {
            "static_ids": arr(np.array(static_ids, np.uint64), wp.uint64),
            "movable_ids": arr(np.array(movable_ids, np.uint64), wp.uint64),
            "static_face_offset": arr(so, wp.int32),
            "movable_face_offset": arr(mo, wp.int32),
            "static_face_class": arr(sc, wp.int32),
            "static_face_instance": arr(si, wp.int32),
            "movable_face_class": arr(mc, wp.int32),
            "movable_face_instance": arr(mi, wp.int32),
            "inst_mesh_ids": arr(np.array(inst_ids + [0] * (n_inst - len(inst_ids)), np.uint64), wp.uint64),
            "inst_centre": arr(np.array([m.centre_w for m in scene_set.movable_meshes] or [[0, 0, 0]],
                                     np.float32), wp.vec3),
            "inst_class": arr(np.array([m.class_id for m in scene_set.movable_meshes] or [0], np.int32),
                           wp.int32),
            "inst_instance": arr(np.array([m.instance_id for m in scene_set.movable_meshes] or [0],
                                       np.int32), wp.int32),
        }
        self.rays_c = wp.array(rays_c, dtype=wp.vec3, device=device)
        self.height, self.width = rays_c.shape[:2]
        is_cpu = wp.get_device(device).is_cpu
        self.num_threads = (num_threads or os.cpu_count() or 1) if is_cpu else 1
        self._pool = ThreadPoolExecutor(self.num_threads) if self.num_threads > 1 else None
        self._capacity = 0

    def _ensure_outputs(self, b: int) -> None:
        if b <= self._capacity:
            return
        h, w, dev = self.height, self.width, self.device
        self._depth = wp.zeros((b, h, w), dtype=wp.float32, device=dev)
        self._class = wp.zeros((b, h, w), dtype=wp.int32, device=dev)
        self._inst = wp.zeros((b, h, w), dtype=wp.int32, device=dev)
        self._normal = wp.zeros((b, h, w), dtype=wp.vec3, device=dev)
        self._capacity = b

    def cast(self, eye, yaw, pitch, scene_index, slot_instance, slot_mesh, slot_motion):
        """Numpy in, numpy out: depth (B,H,W), class (B,H,W), instance (B,H,W), normal (B,H,W,3)."""
        b = eye.shape[0]
        dev = self.device
        self._ensure_outputs(b)
        d = slot_instance.shape[1]
        inputs = dict(
            self._const,
            rays_c=self.rays_c,
            eye_w=wp.array(eye, dtype=wp.vec3, device=dev),
            yaw=wp.array(yaw, dtype=wp.float32, device=dev),
            pitch=wp.array(pitch, dtype=wp.float32, device=dev),
            scene_index=wp.array(scene_index, dtype=wp.int32, device=dev),
            slot_instance=wp.array(slot_instance, dtype=wp.int32, device=dev),
            slot_mesh=wp.array(slot_mesh, dtype=wp.int32, device=dev),
            slot_motion=wp.array(slot_motion.reshape(b, d, 4), dtype=wp.vec4, device=dev),
            num_slots=d,
            max_range=self.max_range,
            depth=self._depth, class_id=self._class, instance_id=self._inst, normal_w=self._normal,
        )

        def launch(lo: int, hi: int) -> None:
            wp.launch(cast_kernel, dim=(hi - lo, self.height, self.width),
                      inputs=list(dict(inputs, cam_offset=lo).values()), device=dev)

        order = list(cast_kernel.adj.args)
        inputs = {a.label: inputs[a.label] if a.label != "cam_offset" else 0 for a in order}
        if self._pool is None or b == 1:
            launch(0, b)
        else:
            # Contiguous camera ranges, one per core; each launch writes only its own rows.
            bounds = np.linspace(0, b, min(self.num_threads, b) + 1).astype(int)
            list(self._pool.map(lambda k: launch(bounds[k], bounds[k + 1]), range(len(bounds) - 1)))
        wp.synchronize_device(dev)
        return (self._depth.numpy()[:b].copy(), self._class.numpy()[:b].copy(),
                self._inst.numpy()[:b].copy(), self._normal.numpy()[:b].copy())
