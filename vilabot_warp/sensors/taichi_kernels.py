"""Taichi kernels for ``taichi_backend`` (imported only after ``ti.init``).

No ``from __future__ import annotations`` here: Taichi reads the annotations as objects.

The BVH layout is ``taichi_backend.pair_layout``: each inner node row holds both children's
boxes, so a visit is one 48-byte fetch and two box tests; leaves are tested straight from
their parent. Near child first, with a short stack of (node, entry distance) so a popped node
whose entry lies beyond the current closest hit is dropped without touching memory.

Camera rays are coherent, so ``cast`` walks the tree once per packet of PACKET x PACKET rays of
one camera (they share the origin): an inner node is tested once for the whole packet, by
interval arithmetic over the packet's direction bounds, against the packet's farthest current
hit; only at leaves do rays test boxes and triangles one by one. Each ray is seeded with the
triangle its counterpart in the previous packet (PACKET pixels to the left) hit, usually the
closest hit, so the walk starts with a tight range. One task is one packet row of one camera;
tasks spread over every core. Measured single-threaded on the 30k-triangle home: per-ray
traversal 2.35 Mrays/s; 4x4 packets 5.3; + seeds 5.9; + reciprocal bounds 6.6; + a bound on
mixed-sign axes 8.4; 8x8 packets 9.6 (CPU time, one thread). Dynamic slots use the per-ray walk
``closest_hit`` on the instance's own small tree, for the packets whose interval test reaches
the moved instance's box (two slots per camera: -30% without that cull, -3% with it).
"""

import taichi as ti

STACK = 48
INF = 1.0e30
#: Dynamic slots per camera the kernel handles (= ``caster.MAX_DYNAMIC``, checked there).
MAX_SLOTS = 16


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
                        if t < t_best:  # noqa: SIM102 - Taichi's `and` does not short-circuit: test the mask only on a closer hit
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
def tri_normal(tri: ti.template(), k):
    e1 = ti.math.vec3(tri[k, 3], tri[k, 4], tri[k, 5])
    e2 = ti.math.vec3(tri[k, 6], tri[k, 7], tri[k, 8])
    return e1.cross(e2).normalized()


PACKET = 8  # a packet is PACKET x PACKET rays of one camera
NP = PACKET * PACKET


@ti.func
def rot_z(v, c, s):
    return ti.math.vec3(c * v[0] - s * v[1], s * v[0] + c * v[1], v[2])


@ti.func
def interval_box(lo, hi, rmin, rmax, sign, t_max):
    """Conservative entry distance of any ray of a packet into the box [lo, hi] (relative to the
    packet's shared origin); INF when no ray of the packet can hit it before t_max. On an axis
    where all the packet's directions have one sign (sign = +1 or -1), rmin..rmax bound 1 / d
    (interval arithmetic on the slab test: one test for all rays); sign 0 means both signs."""
    tn = 0.0
    tf = t_max
    for a in ti.static(range(3)):
        if sign[a] != 0:
            near = lo[a]
            far = hi[a]
            if sign[a] < 0:
                near = hi[a]
                far = lo[a]
            tn = ti.max(tn, ti.min(near * rmin[a], near * rmax[a]))
            tf = ti.min(tf, ti.max(far * rmin[a], far * rmax[a]))
        else:
            # Directions of both signs (rmin = 1 / dmin < 0 < rmax = 1 / dmax): a slab the origin
            # is outside of is reached no sooner than by the packet's steepest ray towards it.
            if lo[a] > 0.0:
                tn = ti.max(tn, lo[a] * rmax[a])
            elif hi[a] < 0.0:
                tn = ti.max(tn, hi[a] * rmin[a])
    res = INF
    if tn <= tf:
        res = tn
    return res


@ti.func
def interval_entry(o, rmin, rmax, sign, bx: ti.template(), n, k, t_max):
    """``interval_box`` for child k's box of node n."""
    j = 6 * k
    lo = ti.math.vec3(bx[n, j], bx[n, j + 1], bx[n, j + 2]) - o
    hi = ti.math.vec3(bx[n, j + 3], bx[n, j + 4], bx[n, j + 5]) - o
    return interval_box(lo, hi, rmin, rmax, sign, t_max)


@ti.func
def reciprocal_bounds(dmin, dmax):
    """(sign, rmin, rmax) per axis of a packet with directions within [dmin, dmax]."""
    sign = ti.Vector([0, 0, 0], dt=ti.i32)
    rmin = ti.math.vec3(0.0, 0.0, 0.0)
    rmax = ti.math.vec3(0.0, 0.0, 0.0)
    for a in ti.static(range(3)):
        if dmin[a] > 0.0:
            sign[a] = 1
            rmin[a] = 1.0 / dmax[a]
            rmax[a] = 1.0 / dmin[a]
        elif dmax[a] < 0.0:
            sign[a] = -1
            rmin[a] = 1.0 / dmax[a]
            rmax[a] = 1.0 / dmin[a]
        else:
            rmin[a] = 1.0 / ti.min(dmin[a], -1.0e-30)
            rmax[a] = 1.0 / ti.max(dmax[a], 1.0e-30)
    return sign, rmin, rmax


@ti.func
def moved_box_w(bx: ti.template(), root, centre, motion_d, ca, sa):
    """World AABB (lo, hi) of a movable instance's tree (root row ``root``) after its slot motion."""
    lo = ti.min(ti.math.vec3(bx[root, 0], bx[root, 1], bx[root, 2]),
                ti.math.vec3(bx[root, 6], bx[root, 7], bx[root, 8]))
    hi = ti.max(ti.math.vec3(bx[root, 3], bx[root, 4], bx[root, 5]),
                ti.math.vec3(bx[root, 9], bx[root, 10], bx[root, 11]))
    mid = 0.5 * (lo + hi)
    half = 0.5 * (hi - lo)
    mid_w = rot_z(mid, ca, sa) + centre + motion_d
    half_w = ti.math.vec3(ti.abs(ca) * half[0] + ti.abs(sa) * half[1],
                          ti.abs(sa) * half[0] + ti.abs(ca) * half[1], half[2])
    return mid_w - half_w, mid_w + half_w


@ti.func
def packet_hit(bx: ti.template(), ref: ti.template(), tri: ti.template(), tri_instance: ti.template(),
               slot_instance: ti.template(), b, num_slots, mask, root, o, dx, dy, dz, ix, iy, iz,
               dmin, dmax, t_best_in, tri_best_in, active):
    sign, rmin, rmax = reciprocal_bounds(dmin, dmax)
    t_best = t_best_in
    tri_best = tri_best_in
    t_pack = 0.0
    for i in range(NP):
        if active[i] == 1:
            t_pack = ti.max(t_pack, t_best[i])
    stack_n = ti.Vector([0] * STACK, dt=ti.i32)
    stack_t = ti.Vector([0.0] * STACK, dt=ti.f32)
    sp = 1
    stack_n[0] = root
    stack_t[0] = 0.0
    while sp > 0:
        sp -= 1
        n = stack_n[sp]
        if stack_t[sp] < t_pack:
            t0 = interval_entry(o, rmin, rmax, sign, bx, n, 0, t_pack)
            t1 = interval_entry(o, rmin, rmax, sign, bx, n, 1, t_pack)
            ka = 0
            ta = t0
            tb = t1
            if t1 < t0:
                ka = 1
                ta = t1
                tb = t0
            kb = 1 - ka
            changed = 0
            for s in ti.static(range(2)):
                kk = ka if s == 0 else kb
                tt = ta if s == 0 else tb
                cnt = ref[n, 2 * kk + 1]
                if tt < t_pack and cnt > 0:
                    first = ref[n, 2 * kk]
                    j = 6 * kk
                    lo = ti.math.vec3(bx[n, j], bx[n, j + 1], bx[n, j + 2]) - o
                    hi = ti.math.vec3(bx[n, j + 3], bx[n, j + 4], bx[n, j + 5]) - o
                    for i in range(NP):
                        if active[i] == 1:
                            inv = ti.math.vec3(ix[i], iy[i], iz[i])
                            u0 = lo * inv
                            u1 = hi * inv
                            tn = ti.max(ti.min(u0, u1).max(), 0.0)
                            tf = ti.min(ti.max(u0, u1).min(), t_best[i])
                            if tn <= tf:
                                d = ti.math.vec3(dx[i], dy[i], dz[i])
                                for k in range(first, first + cnt):
                                    t = ray_triangle(o, d, tri, k)
                                    if t < t_best[i]:  # noqa: SIM102 - Taichi's `and` does not short-circuit: test the mask only on a closer hit
                                        if mask == 0 or is_masked(tri_instance, slot_instance, b, num_slots, k) == 0:
                                            t_best[i] = t
                                            tri_best[i] = k
                                            changed = 1
            if changed == 1:
                t_pack = 0.0
                for i in range(NP):
                    if active[i] == 1:
                        t_pack = ti.max(t_pack, t_best[i])
            for s in ti.static(range(2)):
                kk = kb if s == 0 else ka
                tt = tb if s == 0 else ta
                if tt < t_pack and ref[n, 2 * kk + 1] == 0 and sp < STACK:
                    stack_n[sp] = ref[n, 2 * kk]
                    stack_t[sp] = tt
                    sp += 1
    return t_best, tri_best


@ti.kernel
def cast(bx: ti.types.ndarray(), ref: ti.types.ndarray(), tri: ti.types.ndarray(),
         tri_class: ti.types.ndarray(), tri_instance: ti.types.ndarray(), scene_root: ti.types.ndarray(),
         inst_root: ti.types.ndarray(), inst_centre: ti.types.ndarray(), inst_class: ti.types.ndarray(),
         inst_instance: ti.types.ndarray(), rays_c: ti.types.ndarray(), eye: ti.types.ndarray(),
         yaw: ti.types.ndarray(), pitch: ti.types.ndarray(), scene_index: ti.types.ndarray(),
         slot_instance: ti.types.ndarray(), slot_mesh: ti.types.ndarray(), slot_motion: ti.types.ndarray(),
         max_range: float, row_stride: int, depth: ti.types.ndarray(), class_id: ti.types.ndarray(),
         instance_id: ti.types.ndarray(), normal_w: ti.types.ndarray()):
    num_slots = slot_instance.shape[1]
    height = depth.shape[1]
    width = depth.shape[2]
    tiles_x = (width + PACKET - 1) // PACKET
    tiles_y = (height + PACKET - 1) // PACKET
    # One unit of work is a row of packets of one camera. Taichi's CPU runtime hands the
    # outermost loop to its threads in fixed blocks of 512 iterations (loop_config's block_dim
    # is not honoured there), so a batch of fewer than 512 rows would run on one core. Spreading
    # the rows `row_stride` iterations apart (the others skip at once) gives every core blocks.
    for job in range(depth.shape[0] * tiles_y * row_stride):
        if job % row_stride != 0:
            continue
        b = job // row_stride // tiles_y
        ty = job // row_stride % tiles_y
        seed = ti.Vector([-1] * NP, dt=ti.i32)
        for tx in range(tiles_x):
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
            r0 = ty * PACKET
            c0 = tx * PACKET
            dx = ti.Vector([0.0] * NP, dt=ti.f32)
            dy = ti.Vector([0.0] * NP, dt=ti.f32)
            dz = ti.Vector([0.0] * NP, dt=ti.f32)
            ix = ti.Vector([0.0] * NP, dt=ti.f32)
            iy = ti.Vector([0.0] * NP, dt=ti.f32)
            iz = ti.Vector([0.0] * NP, dt=ti.f32)
            t_best = ti.Vector([0.0] * NP, dt=ti.f32)
            tri_best = ti.Vector([-1] * NP, dt=ti.i32)
            active = ti.Vector([0] * NP, dt=ti.i32)
            dmin = ti.math.vec3(INF, INF, INF)
            dmax = ti.math.vec3(-INF, -INF, -INF)
            for i in range(NP):
                r = r0 + i // PACKET
                c = c0 + i % PACKET
                if r < height and c < width:
                    dc0, dc1, dc2 = rays_c[r, c, 0], rays_c[r, c, 1], rays_c[r, c, 2]
                    d = dc0 * fwd + dc1 * left + dc2 * up
                    inv = 1.0 / ti.select(ti.abs(d) > 1.0e-20, d, ti.select(d >= 0.0, 1.0e-20, -1.0e-20))
                    dx[i], dy[i], dz[i] = d[0], d[1], d[2]
                    ix[i], iy[i], iz[i] = inv[0], inv[1], inv[2]
                    t_best[i] = max_range / dc0
                    active[i] = 1
                    dmin = ti.min(dmin, d)
                    dmax = ti.max(dmax, d)
            # Seed each ray with the triangle its counterpart in the previous packet hit (PACKET
            # pixels to the left): usually the closest hit, so the walk starts with a tight range.
            for i in range(NP):
                k = seed[i]
                if active[i] == 1 and k >= 0:
                    t = ray_triangle(o, ti.math.vec3(dx[i], dy[i], dz[i]), tri, k)
                    if t < t_best[i]:  # noqa: SIM102 - Taichi's `and` does not short-circuit: test the mask only on a closer hit
                        if mask == 0 or is_masked(tri_instance, slot_instance, b, num_slots, k) == 0:
                            t_best[i] = t
                            tri_best[i] = k
            t_best, tri_best = packet_hit(bx, ref, tri, tri_instance, slot_instance, b, num_slots, mask, root, o,
                                          dx, dy, dz, ix, iy, iz, dmin, dmax, t_best, tri_best, active)
            # Which slots' moved instances can any ray of this packet see before its hits?
            slot_live = ti.Vector([0] * MAX_SLOTS, dt=ti.i32)
            if mask == 1:
                t_pack = 0.0
                for i in range(NP):
                    if active[i] == 1:
                        t_pack = ti.max(t_pack, t_best[i])
                sg, r_lo, r_hi = reciprocal_bounds(dmin, dmax)
                for j in range(ti.min(num_slots, MAX_SLOTS)):
                    m = slot_mesh[b, j]
                    if m >= 0:
                        ca, sa = ti.cos(slot_motion[b, j, 3]), ti.sin(slot_motion[b, j, 3])
                        centre = ti.math.vec3(inst_centre[m, 0], inst_centre[m, 1], inst_centre[m, 2])
                        shift = ti.math.vec3(slot_motion[b, j, 0], slot_motion[b, j, 1], slot_motion[b, j, 2])
                        lo_w, hi_w = moved_box_w(bx, inst_root[m], centre, shift, ca, sa)
                        if interval_box(lo_w - o, hi_w - o, r_lo, r_hi, sg, t_pack) < INF:
                            slot_live[j] = 1
            for i in range(NP):
                seed[i] = tri_best[i]
            for i in range(NP):
                r = r0 + i // PACKET
                c = c0 + i % PACKET
                if active[i] == 1:
                    d = ti.math.vec3(dx[i], dy[i], dz[i])
                    tb_i = t_best[i]
                    kb_i = tri_best[i]
                    hit_cls = 0
                    hit_inst = 0
                    n = ti.math.vec3(0.0, 0.0, 0.0)
                    if kb_i >= 0:
                        hit_cls = tri_class[kb_i]
                        hit_inst = tri_instance[kb_i]
                        n = tri_normal(tri, kb_i)
                    for j in range(ti.min(num_slots, MAX_SLOTS)):
                        m = slot_mesh[b, j]
                        if m >= 0 and slot_live[j] == 1:
                            ca, sa = ti.cos(slot_motion[b, j, 3]), ti.sin(slot_motion[b, j, 3])
                            shift = ti.math.vec3(inst_centre[m, 0] + slot_motion[b, j, 0],
                                                 inst_centre[m, 1] + slot_motion[b, j, 1],
                                                 inst_centre[m, 2] + slot_motion[b, j, 2])
                            o_l = rot_z(o - shift, ca, -sa)
                            d_l = rot_z(d, ca, -sa)
                            t2, k2 = closest_hit(bx, ref, tri, tri_instance, slot_instance, b, num_slots, 0,
                                                 inst_root[m], o_l, d_l, tb_i, -1)
                            if k2 >= 0:
                                tb_i = t2
                                kb_i = k2
                                hit_cls = inst_class[m]
                                hit_inst = inst_instance[m]
                                n = rot_z(tri_normal(tri, k2), ca, sa)
                    if kb_i >= 0:
                        if n.dot(d) > 0.0:
                            n = -n
                        depth[b, r, c] = tb_i * rays_c[r, c, 0]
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
