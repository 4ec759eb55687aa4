"""Taichi kernels for ``taichi_backend`` (imported only after ``ti.init``).

No ``from __future__ import annotations`` here: Taichi reads the annotations as objects.

The BVH layout is ``taichi_backend.pair_layout``: each inner node row holds both children's
boxes, so a visit is one 48-byte fetch and two slab tests; leaves are tested straight from
their parent. Near child first, with a short stack of (node, entry distance) so a popped node
whose entry lies beyond the current closest hit is dropped without touching memory.

Rays are cast tile by tile (TILE x TILE pixels of one camera per task, the tasks spread over
the cores); inside a tile each ray first tests the triangle its predecessor hit, which usually
is the closest hit, so the tree walk starts with a tight range and prunes most of the tree.
"""

import taichi as ti

STACK = 48
INF = 1.0e30
TILE = 8


@ti.func
def slab(o, inv, bx: ti.template(), n, k, t_max):
    """Entry distance of the ray into child k's box of node n, or INF if it misses within t_max."""
    j = 6 * k
    lo = ti.math.vec3(bx[n, j], bx[n, j + 1], bx[n, j + 2])
    hi = ti.math.vec3(bx[n, j + 3], bx[n, j + 4], bx[n, j + 5])
    t0 = (lo - o) * inv
    t1 = (hi - o) * inv
    tn = ti.max(ti.min(t0, t1).max(), 0.0)
    tf = ti.min(ti.max(t0, t1).min(), t_max)
    res = INF
    if tn <= tf:
        res = tn
    return res


@ti.func
def ray_triangle(o, d, tri: ti.template(), k):
    """Moller-Trumbore against reordered triangle k: ray length to the hit, or INF."""
    v0 = ti.math.vec3(tri[k, 0], tri[k, 1], tri[k, 2])
    e1 = ti.math.vec3(tri[k, 3], tri[k, 4], tri[k, 5])
    e2 = ti.math.vec3(tri[k, 6], tri[k, 7], tri[k, 8])
    p = d.cross(e2)
    det = e1.dot(p)
    res = INF
    if ti.abs(det) > 1.0e-12:
        inv = 1.0 / det
        s = o - v0
        u = s.dot(p) * inv
        q = s.cross(e1)
        v = d.dot(q) * inv
        t = e2.dot(q) * inv
        if u >= 0.0 and v >= 0.0 and u + v <= 1.0 and t > 0.0:
            res = t
    return res


@ti.func
def is_masked(tri_instance: ti.template(), slot_instance: ti.template(), b, num_slots, k):
    iid = tri_instance[k]
    hit = 0
    for j in range(num_slots):
        if slot_instance[b, j] == iid:
            hit = 1
    return hit


@ti.func
def closest_hit(bx: ti.template(), ref: ti.template(), tri: ti.template(), tri_instance: ti.template(),
                slot_instance: ti.template(), b, num_slots, mask, root, o, d, t_best_in, tri_best_in):
    """Walk the BVH at ``root``; returns the closer of (t_best_in, tri_best_in) and its best hit.

    With ``mask`` set, triangles of the instances in camera b's slots are ignored.
    """
    t_best = t_best_in
    tri_best = tri_best_in
    inv = 1.0 / ti.select(ti.abs(d) > 1.0e-20, d, ti.select(d >= 0.0, 1.0e-20, -1.0e-20))
    stack_n = ti.Vector([0] * STACK, dt=ti.i32)
    stack_t = ti.Vector([0.0] * STACK, dt=ti.f32)
    sp = 1
    stack_n[0] = root
    stack_t[0] = 0.0
    while sp > 0:
        sp -= 1
        n = stack_n[sp]
        if stack_t[sp] < t_best:
            t0 = slab(o, inv, bx, n, 0, t_best)
            t1 = slab(o, inv, bx, n, 1, t_best)
            ka = 0
            ta = t0
            tb = t1
            if t1 < t0:
                ka = 1
                ta = t1
                tb = t0
            kb = 1 - ka
            # Leaves straight away, the near one first; inner children onto the stack, far below near.
            for s in ti.static(range(2)):
                kk = ka if s == 0 else kb
                tt = ta if s == 0 else tb
                cnt = ref[n, 2 * kk + 1]
                if tt < t_best and cnt > 0:
                    first = ref[n, 2 * kk]
                    for k in range(first, first + cnt):
                        t = ray_triangle(o, d, tri, k)
                        if t < t_best:
                            if mask == 0 or is_masked(tri_instance, slot_instance, b, num_slots, k) == 0:
                                t_best = t
                                tri_best = k
            for s in ti.static(range(2)):
                kk = kb if s == 0 else ka
                tt = tb if s == 0 else ta
                if tt < t_best and ref[n, 2 * kk + 1] == 0 and sp < STACK:
                    stack_n[sp] = ref[n, 2 * kk]
                    stack_t[sp] = tt
                    sp += 1
    return t_best, tri_best


@ti.func
def rot_z(v, c, s):
    return ti.math.vec3(c * v[0] - s * v[1], s * v[0] + c * v[1], v[2])


@ti.func
def tri_normal(tri: ti.template(), k):
    e1 = ti.math.vec3(tri[k, 3], tri[k, 4], tri[k, 5])
    e2 = ti.math.vec3(tri[k, 6], tri[k, 7], tri[k, 8])
    return e1.cross(e2).normalized()


@ti.kernel
def cast(bx: ti.types.ndarray(), ref: ti.types.ndarray(), tri: ti.types.ndarray(),
         tri_class: ti.types.ndarray(), tri_instance: ti.types.ndarray(), scene_root: ti.types.ndarray(),
         inst_root: ti.types.ndarray(), inst_centre: ti.types.ndarray(), inst_class: ti.types.ndarray(),
         inst_instance: ti.types.ndarray(), rays_c: ti.types.ndarray(), eye: ti.types.ndarray(),
         yaw: ti.types.ndarray(), pitch: ti.types.ndarray(), scene_index: ti.types.ndarray(),
         slot_instance: ti.types.ndarray(), slot_mesh: ti.types.ndarray(), slot_motion: ti.types.ndarray(),
         max_range: float, depth: ti.types.ndarray(), class_id: ti.types.ndarray(),
         instance_id: ti.types.ndarray(), normal_w: ti.types.ndarray()):
    num_slots = slot_instance.shape[1]
    height = depth.shape[1]
    width = depth.shape[2]
    tiles_x = (width + TILE - 1) // TILE
    tiles_y = (height + TILE - 1) // TILE
    for b, tile in ti.ndrange(depth.shape[0], tiles_x * tiles_y):
        cy, sy = ti.cos(yaw[b]), ti.sin(yaw[b])
        cp, sp = ti.cos(pitch[b]), ti.sin(pitch[b])
        fwd = ti.math.vec3(cy * cp, sy * cp, sp)
        left = ti.math.vec3(-sy, cy, 0.0)
        up = ti.math.vec3(-cy * sp, -sy * sp, cp)
        o = ti.math.vec3(eye[b, 0], eye[b, 1], eye[b, 2])
        root = scene_root[scene_index[b]]
        mask = 0
        for j in range(num_slots):
            if slot_mesh[b, j] >= 0:
                mask = 1
        r0 = (tile // tiles_x) * TILE
        c0 = (tile % tiles_x) * TILE
        prev = -1
        for p in range(TILE * TILE):
            r = r0 + p // TILE
            c = c0 + p % TILE
            if r < height and c < width:
                dc0, dc1, dc2 = rays_c[r, c, 0], rays_c[r, c, 1], rays_c[r, c, 2]
                d = dc0 * fwd + dc1 * left + dc2 * up
                t_best = max_range / dc0
                tri_best = -1
                if prev >= 0:
                    t = ray_triangle(o, d, tri, prev)
                    if t < t_best:
                        if mask == 0 or is_masked(tri_instance, slot_instance, b, num_slots, prev) == 0:
                            t_best = t
                            tri_best = prev
                t_best, tri_best = closest_hit(bx, ref, tri, tri_instance, slot_instance, b, num_slots, mask,
                                               root, o, d, t_best, tri_best)
                if tri_best >= 0:
                    prev = tri_best
                hit_cls = 0
                hit_inst = 0
                n = ti.math.vec3(0.0, 0.0, 0.0)
                if tri_best >= 0:
                    hit_cls = tri_class[tri_best]
                    hit_inst = tri_instance[tri_best]
                    n = tri_normal(tri, tri_best)
                for j in range(num_slots):
                    m = slot_mesh[b, j]
                    if m >= 0:
                        ca, sa = ti.cos(slot_motion[b, j, 3]), ti.sin(slot_motion[b, j, 3])
                        shift = ti.math.vec3(inst_centre[m, 0] + slot_motion[b, j, 0],
                                             inst_centre[m, 1] + slot_motion[b, j, 1],
                                             inst_centre[m, 2] + slot_motion[b, j, 2])
                        o_l = rot_z(o - shift, ca, -sa)
                        d_l = rot_z(d, ca, -sa)
                        t2, k2 = closest_hit(bx, ref, tri, tri_instance, slot_instance, b, num_slots, 0,
                                             inst_root[m], o_l, d_l, t_best, -1)
                        if k2 >= 0:
                            t_best = t2
                            tri_best = k2
                            hit_cls = inst_class[m]
                            hit_inst = inst_instance[m]
                            n = rot_z(tri_normal(tri, k2), ca, sa)
                if tri_best >= 0:
                    if n.dot(d) > 0.0:
                        n = -n
                    depth[b, r, c] = t_best * dc0
                    class_id[b, r, c] = hit_cls
                    instance_id[b, r, c] = hit_inst
                    for k in ti.static(range(3)):
                        normal_w[b, r, c, k] = n[k]
                else:
                    depth[b, r, c] = 0.0
                    class_id[b, r, c] = 0
                    instance_id[b, r, c] = 0
                    for k in ti.static(range(3)):
                        normal_w[b, r, c, k] = 0.0
