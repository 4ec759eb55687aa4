"""Taichi ray-cast backend: a numpy-built SAH BVH (``bvh.py``) traversed in a Taichi kernel.

One BVH per home over all its triangles (moved instances are masked out during the static
traversal: the exact "no longer seen where it was"), plus one small BVH per movable instance for
the ``DynamicInstances`` slots; all live in one set of flat arrays, addressed by root node.
The trees are walked by packets of camera rays (``taichi_kernels``: interval-culled 8x8
packets, seeded with the previous packet's hits); on the CPU the packets spread over every core.
``ti.init`` runs once per process (``init_taichi``), for the CPU or CUDA.
"""

from __future__ import annotations

import numpy as np

from vilabot_warp import runtime
from vilabot_warp.errors import UserError
from vilabot_warp.sensors.bvh import cached_bvh
from vilabot_warp.sensors.scene_set import SceneSet, TriangleSet

_TI_ARCH: str | None = None
_KERNELS = None
# Iterations per block that Taichi's CPU runtime gives a thread for a kernel's outermost loop
# (fixed at 512 in taichi 1.7's codegen; measured: 513 rows keep one core busy, 1024 two).
TAICHI_CPU_BLOCK = 512


def init_taichi(device: str, cpu_threads: int | None = None) -> None:
    """``ti.init`` once per process for this device ("cpu" or "cuda"); UserError on a second arch.

    ``cpu_threads`` caps Taichi's CPU thread pool (default: every core); only the first call counts.
    """
    global _TI_ARCH, _KERNELS
    arch = "cpu" if device == "cpu" else "cuda"
    if _TI_ARCH is not None:
        if _TI_ARCH != arch:
            raise UserError(f"Taichi was started for {_TI_ARCH} in this process; it cannot also run on {arch}")
        return
    # Offline even for a library user who never went through an entry point's configure_process.
    runtime.set_offline()
    # Taichi prints its banner on stdout at import and init; stdout carries results (--json).
    with runtime.stdout_banners_hidden():
        import taichi as ti

        extra = {"cpu_max_num_threads": int(cpu_threads)} if (arch == "cpu" and cpu_threads) else {}
        ti.init(arch=ti.cpu if arch == "cpu" else ti.cuda, default_fp=ti.f32, log_level=ti.WARN,
                offline_cache=True, **extra)
    _TI_ARCH = arch
    from vilabot_warp.sensors import taichi_kernels

    _KERNELS = taichi_kernels


def pair_layout(bvh, tri_offset: int, node_offset: int) -> tuple[np.ndarray, np.ndarray]:
    """Re-lay a BVH as inner nodes that hold both children's boxes ("child boxes in the parent").

    Returns (M, 12) float32 boxes (lo0, hi0, lo1, hi1) and (M, 4) int32 (ref0, count0, ref1,
    count1): count 0 means ref is an inner node (offset by ``node_offset``), count > 0 a leaf over
    triangles ref .. ref + count - 1 (offset by ``tri_offset``), count -1 an empty slot. One visit
    fetches one 64-byte row and tests two boxes; leaves cost no visit of their own.
    """
    inner = np.flatnonzero(bvh.node_index[:, 1] == 0)
    if inner.size == 0:  # a one-leaf tree: give it an inner root with an empty second slot
        boxes = np.array([[*bvh.node_lo[0], *bvh.node_hi[0], 1e30, 1e30, 1e30, -1e30, -1e30, -1e30]], np.float32)
        refs = np.array([[bvh.node_index[0, 0] + tri_offset, bvh.node_index[0, 1], 0, -1]], np.int32)
        return boxes, refs
    inner_id = np.full(bvh.num_nodes, -1, np.int64)
    inner_id[inner] = np.arange(inner.size)
    boxes = np.zeros((inner.size, 12), np.float32)
    refs = np.zeros((inner.size, 4), np.int32)
    for k in range(2):
        child = bvh.node_index[inner, 0] + k
        boxes[:, 6 * k:6 * k + 3] = bvh.node_lo[child]
        boxes[:, 6 * k + 3:6 * k + 6] = bvh.node_hi[child]
        count = bvh.node_index[child, 1]
        is_leaf = count > 0
        refs[:, 2 * k] = np.where(is_leaf, bvh.node_index[child, 0] + tri_offset, inner_id[child] + node_offset)
        refs[:, 2 * k + 1] = count
    return boxes, refs


class _Packed:
    """Flat arrays of many BVHs (one per home, one per movable instance)."""

    def __init__(self):
        self.boxes, self.refs = [], []
        self.v0, self.e1, self.e2, self.cls, self.inst = [], [], [], [], []
        self.num_nodes = 0
        self.num_tris = 0

    def add(self, tris: TriangleSet) -> int:
        """Append a BVH over ``tris``; its root node index."""
        corners = tris.corners().astype(np.float64)
        bvh = cached_bvh(corners)
        root = self.num_nodes
        boxes, refs = pair_layout(bvh, self.num_tris, root)
        c = corners[bvh.order]
        self.boxes.append(boxes)
        self.refs.append(refs)
        self.v0.append(c[:, 0])
        self.e1.append(c[:, 1] - c[:, 0])
        self.e2.append(c[:, 2] - c[:, 0])
        self.cls.append(tris.face_class[bvh.order])
        self.inst.append(tris.face_instance[bvh.order])
        self.num_nodes += boxes.shape[0]
        self.num_tris += corners.shape[0]
        return root

    def arrays(self) -> dict[str, np.ndarray]:
        f32 = lambda xs: np.ascontiguousarray(np.concatenate(xs).astype(np.float32))
        i32 = lambda xs: np.ascontiguousarray(np.concatenate(xs).astype(np.int32))
        # One row of 9 floats per triangle: v0, e1, e2 (one cache line's worth of fetch).
        tri = np.concatenate([f32(self.v0), f32(self.e1), f32(self.e2)], axis=1)
        return {"node_box": f32(self.boxes), "node_ref": i32(self.refs), "tri": np.ascontiguousarray(tri),
                    "tri_class": i32(self.cls), "tri_instance": i32(self.inst)}


class TaichiBackend:
    """Holds the packed BVHs and runs ``taichi_kernels.cast``; see ``RayCaster``."""

    def __init__(self, scene_set: SceneSet, rays_c: np.ndarray, max_range: float, device: str):
        init_taichi(device)
        self.device = device
        packed = _Packed()
        scene_roots = [packed.add(full) for full in scene_set.full]
        inst_roots = [packed.add(mm.mesh) for mm in scene_set.movable_meshes]
        self.geometry = packed.arrays()
        if device != "cpu":
            # On a GPU, keep the trees on the device (numpy arguments would be copied every call).
            import taichi as ti

            for key, a in self.geometry.items():
                nd = ti.ndarray(dtype=ti.f32 if a.dtype == np.float32 else ti.i32, shape=a.shape)
                nd.from_numpy(a)
                self.geometry[key] = nd
        mm = scene_set.movable_meshes
        self.scene_root = np.array(scene_roots, np.int32)
        self.inst_root = np.array(inst_roots or [0], np.int32)
        self.inst_centre = np.array([m.centre_w for m in mm] or [[0, 0, 0]], np.float32)
        self.inst_class = np.array([m.class_id for m in mm] or [0], np.int32)
        self.inst_instance = np.array([m.instance_id for m in mm] or [0], np.int32)
        self.rays_c = np.ascontiguousarray(rays_c, np.float32)
        self.max_range = float(max_range)
        self.height, self.width = rays_c.shape[:2]

    def row_stride(self, batch: int) -> int:
        """Loop iterations per packet row so the CPU runtime's 512-iteration blocks reach every core.

        Aim for about 16 blocks (enough for the threads to balance uneven rows); on a GPU every
        iteration is a thread of its own, so 1.
        """
        if self.device != "cpu":
            return 1
        packet = _KERNELS.PACKET
        rows = batch * ((self.height + packet - 1) // packet)
        rows_per_block = max(1, -(-rows // 16))
        return max(1, TAICHI_CPU_BLOCK // rows_per_block)

    def cast(self, eye, yaw, pitch, scene_index, slot_instance, slot_mesh, slot_motion):
        """Numpy in, numpy out: depth (B,H,W), class (B,H,W), instance (B,H,W), normal (B,H,W,3)."""
        b = eye.shape[0]
        h, w = self.height, self.width
        # Fresh arrays each call (the caller may keep them); the kernel writes every pixel.
        depth = np.empty((b, h, w), np.float32)
        cls = np.empty((b, h, w), np.int32)
        inst = np.empty((b, h, w), np.int32)
        normal = np.empty((b, h, w, 3), np.float32)
        g = self.geometry
        _KERNELS.cast(
            g["node_box"], g["node_ref"], g["tri"], g["tri_class"], g["tri_instance"], self.scene_root, self.inst_root, self.inst_centre,
            self.inst_class, self.inst_instance, self.rays_c,
            np.ascontiguousarray(eye, np.float32), np.ascontiguousarray(yaw, np.float32),
            np.ascontiguousarray(pitch, np.float32), np.ascontiguousarray(scene_index, np.int32),
            np.ascontiguousarray(slot_instance, np.int32), np.ascontiguousarray(slot_mesh, np.int32),
            np.ascontiguousarray(slot_motion, np.float32), self.max_range, self.row_stride(b),
            depth, cls, inst, normal)
        return depth, cls, inst, normal
