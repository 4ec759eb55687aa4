"""Taichi kernels for ``taichi_backend`` (imported only after ``ti.init``).

No ``from __future__ import annotations`` here: Taichi reads the annotations as objects.
"""


import taichi as ti

STACK = 64
INF = 1.0e30


@ti.func
def ray_box(o, inv, lo, hi, t_max):
    """Entry distance of the ray into the box, or INF if it misses it within t_max."""
    t0 = (lo - o) * inv
    t1 = (hi - o) * inv
    tn = ti.max(ti.min(t0, t1).max(), 0.0)
    tf = ti.min(ti.max(t0, t1).min(), t_max)
    res = INF
    if tn <= tf:
        res = tn
    return res


@ti.func
def ray_triangle(o, d, v0, e1,
                 e2):
    """Moller-Trumbore: ray length to the hit, or INF."""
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
def closest_hit(node_lo: ti.template(), node_hi: ti.template(), node_index: ti.template(),
                tri_v0: ti.template(), tri_e1: ti.template(), tri_e2: ti.template(),
                tri_instance: ti.template(), slot_instance: ti.template(), b, num_slots,
                mask, root, o, d, t_best_in, tri_best_in):
    """Walk the BVH at ``root``; returns the closer of (t_best, tri_best) and its own best hit.

    With ``mask`` set, triangles of the instances in camera b's slots are ignored.
    """
    t_best = t_best_in
    tri_best = tri_best_in
    inv = 1.0 / ti.select(ti.abs(d) > 1.0e-20, d, ti.select(d >= 0.0, 1.0e-20, -1.0e-20))
    stack = ti.Vector([0] * STACK, dt=ti.i32)
    sp = 1
    stack[0] = root
    while sp > 0:
        sp -= 1
        n = stack[sp]
        lo = ti.math.vec3(node_lo[n, 0], node_lo[n, 1], node_lo[n, 2])
        hi = ti.math.vec3(node_hi[n, 0], node_hi[n, 1], node_hi[n, 2])
        if ray_box(o, inv, lo, hi, t_best) < INF:
            a = node_index[n, 0]
            count = node_index[n, 1]
            if count > 0:
                for k in range(a, a + count):
                    v0 = ti.math.vec3(tri_v0[k, 0], tri_v0[k, 1], tri_v0[k, 2])
                    e1 = ti.math.vec3(tri_e1[k, 0], tri_e1[k, 1], tri_e1[k, 2])
                    e2 = ti.math.vec3(tri_e2[k, 0], tri_e2[k, 1], tri_e2[k, 2])
                    t = ray_triangle(o, d, v0, e1, e2)
                    if t < t_best:
                        skip = 0
                        if mask:
                            iid = tri_instance[k]
                            for j in range(num_slots):
                                if slot_instance[b, j] == iid:
                                    skip = 1
                        if skip == 0:
                            t_best = t
                            tri_best = k
            else:
                # Near child first: push the far one below it.
                la = ti.math.vec3(node_lo[a, 0], node_lo[a, 1], node_lo[a, 2])
                ha = ti.math.vec3(node_hi[a, 0], node_hi[a, 1], node_hi[a, 2])
                lb = ti.math.vec3(node_lo[a + 1, 0], node_lo[a + 1, 1], node_lo[a + 1, 2])
                hb = ti.math.vec3(node_hi[a + 1, 0], node_hi[a + 1, 1], node_hi[a + 1, 2])
                ta = ray_box(o, inv, la, ha, t_best)
                tb = ray_box(o, inv, lb, hb, t_best)
                if ta < INF and tb < INF and sp + 2 <= STACK:
                    if ta <= tb:
                        stack[sp] = a + 1
                        stack[sp + 1] = a
                    else:
                        stack[sp] = a
                        stack[sp + 1] = a + 1
                    sp += 2
                elif ta < INF:
                    stack[sp] = a
                    sp += 1
                elif tb < INF:
                    stack[sp] = a + 1
                    sp += 1
    return t_best, tri_best


@ti.func
def rot_z(v, c, s):
    return ti.math.vec3(c * v[0] - s * v[1], s * v[0] + c * v[1], v[2])


@ti.kernel
def cast(node_lo: ti.types.ndarray(), node_hi: ti.types.ndarray(), node_index: ti.types.ndarray(),
         tri_v0: ti.types.ndarray(), tri_e1: ti.types.ndarray(), tri_e2: ti.types.ndarray(),
         tri_class: ti.types.ndarray(), tri_instance: ti.types.ndarray(), scene_root: ti.types.ndarray(),
         inst_root: ti.types.ndarray(), inst_centre: ti.types.ndarray(), inst_class: ti.types.ndarray(),
         inst_instance: ti.types.ndarray(), rays_c: ti.types.ndarray(), eye: ti.types.ndarray(),
         yaw: ti.types.ndarray(), pitch: ti.types.ndarray(), scene_index: ti.types.ndarray(),
         slot_instance: ti.types.ndarray(), slot_mesh: ti.types.ndarray(), slot_motion: ti.types.ndarray(),
         max_range: float, depth: ti.types.ndarray(), class_id: ti.types.ndarray(),
         instance_id: ti.types.ndarray(), normal_w: ti.types.ndarray()):
    num_slots = slot_instance.shape[1]
    for b, r, c in ti.ndrange(depth.shape[0], depth.shape[1], depth.shape[2]):
        cy, sy = ti.cos(yaw[b]), ti.sin(yaw[b])
        cp, sp = ti.cos(pitch[b]), ti.sin(pitch[b])
        fwd = ti.math.vec3(cy * cp, sy * cp, sp)
        left = ti.math.vec3(-sy, cy, 0.0)
        up = ti.math.vec3(-cy * sp, -sy * sp, cp)
        dc0, dc1, dc2 = rays_c[r, c, 0], rays_c[r, c, 1], rays_c[r, c, 2]
        d = dc0 * fwd + dc1 * left + dc2 * up
        o = ti.math.vec3(eye[b, 0], eye[b, 1], eye[b, 2])
        mask = 0
        for j in range(num_slots):
            if slot_mesh[b, j] >= 0:
                mask = 1
        t_best, tri_best = closest_hit(node_lo, node_hi, node_index, tri_v0, tri_e1, tri_e2, tri_instance,
                                       slot_instance, b, num_slots, mask, scene_root[scene_index[b]], o, d,
                                       max_range / dc0, -1)
        hit_cls = 0
        hit_inst = 0
        n = ti.math.vec3(0.0, 0.0, 0.0)
        if tri_best >= 0:
            hit_cls = tri_class[tri_best]
            hit_inst = tri_instance[tri_best]
            e1 = ti.math.vec3(tri_e1[tri_best, 0], tri_e1[tri_best, 1], tri_e1[tri_best, 2])
            e2 = ti.math.vec3(tri_e2[tri_best, 0], tri_e2[tri_best, 1], tri_e2[tri_best, 2])
            n = e1.cross(e2).normalized()
        for j in range(num_slots):
            m = slot_mesh[b, j]
            if m >= 0:
                ca, sa = ti.cos(slot_motion[b, j, 3]), ti.sin(slot_motion[b, j, 3])
                shift = ti.math.vec3(inst_centre[m, 0] + slot_motion[b, j, 0],
                                     inst_centre[m, 1] + slot_motion[b, j, 1],
                                     inst_centre[m, 2] + slot_motion[b, j, 2])
                o_l = rot_z(o - shift, ca, -sa)
                d_l = rot_z(d, ca, -sa)
                t2, k2 = closest_hit(node_lo, node_hi, node_index, tri_v0, tri_e1, tri_e2, tri_instance,
                                     slot_instance, b, num_slots, 0, inst_root[m], o_l, d_l, t_best, -1)
                if k2 >= 0:
                    t_best = t2
                    tri_best = k2
                    hit_cls = inst_class[m]
                    hit_inst = inst_instance[m]
                    e1 = ti.math.vec3(tri_e1[k2, 0], tri_e1[k2, 1], tri_e1[k2, 2])
                    e2 = ti.math.vec3(tri_e2[k2, 0], tri_e2[k2, 1], tri_e2[k2, 2])
                    n = rot_z(e1.cross(e2).normalized(), ca, sa)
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
