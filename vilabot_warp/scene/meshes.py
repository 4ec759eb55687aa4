"""Shape recipes: catalogue shapes, structure and people as ``trimesh.Trimesh`` (metres, Z-up).

Every recipe builds in its item's *local frame*: the footprint is centred on the origin, the
floor is z = 0, width runs along x and depth along y (the catalogue's ``size`` at yaw 0). The
front of a piece of furniture (where you sit, open a shelf, stand at a counter) faces -y; its
back (seat back, headboard, shelf back) is at +y. A person's local frame instead faces +x,
so a person's yaw is the direction they face (``conventions``: yaw counter-clockwise from +X).

Meshes are plain triangles, counter-clockwise seen from outside. Recipes that use booleans
(walls with doorways, the sink basin, the bathtub) go through manifold3d and are put into a
canonical vertex/face order afterwards, so the same inputs give the same arrays bit for bit.
"""

from __future__ import annotations

from dataclasses import dataclass

import manifold3d
import numpy as np
import trimesh

from vilabot_warp.scene.catalog import ObjectSpec, ReceptacleSpec

#: Wall height and thickness, door opening size (m).
WALL_HEIGHT_M = 2.5
WALL_THICKNESS_M = 0.1
DOOR_HEIGHT_M = 2.1

# Tessellation of round things. Low on purpose: a home should be ~30k triangles.
OBJECT_CYLINDER_SECTIONS = 20
OBJECT_SPHERE_RINGS = 7
OBJECT_SPHERE_SECTIONS = 12
LIMB_SECTIONS = 12
LEG_SECTIONS = 16
KNOB_SECTIONS = 10


@dataclass(frozen=True)
class Surface:
    """A horizontal rectangle objects may rest on, in the item's local frame.

    Attributes:
        lo, hi: (2,) local xy corners, m.
        z: height of the surface above the floor, m.
        clearance: free height above it (the board above on a shelf), m.
    """

    lo: tuple[float, float]
    hi: tuple[float, float]
    z: float
    clearance: float


# ---------------------------------------------------------------------------------------------
# Primitives


def _mesh(vertices: np.ndarray, faces: np.ndarray) -> trimesh.Trimesh:
    return trimesh.Trimesh(vertices=np.asarray(vertices, np.float64), faces=np.asarray(faces, np.int64),
                           process=False)


_BOX_FACES = np.array([
    [0, 2, 1], [0, 3, 2],  # bottom (z lo), normal -z
    [4, 5, 6], [4, 6, 7],  # top, +z
    [0, 1, 5], [0, 5, 4],  # y lo, -y
    [2, 3, 7], [2, 7, 6],  # y hi, +y
    [1, 2, 6], [1, 6, 5],  # x hi, +x
    [3, 0, 4], [3, 4, 7],  # x lo, -x
], np.int64)


def box(lo, hi) -> trimesh.Trimesh:
    """Axis-aligned box between corners ``lo`` and ``hi`` (3,), 12 triangles."""
    (x0, y0, z0), (x1, y1, z1) = lo, hi
    v = np.array([[x0, y0, z0], [x1, y0, z0], [x1, y1, z0], [x0, y1, z0],
                  [x0, y0, z1], [x1, y0, z1], [x1, y1, z1], [x0, y1, z1]], np.float64)
    return _mesh(v, _BOX_FACES)


def cylinder(radius: float, z0: float, z1: float, sections: int = OBJECT_CYLINDER_SECTIONS,
             center=(0.0, 0.0), radius_y: float | None = None) -> trimesh.Trimesh:
    """Closed vertical cylinder (elliptic when ``radius_y`` is given) from z0 to z1."""
    ry = radius if radius_y is None else radius_y
    a = 2.0 * np.pi * np.arange(sections) / sections
    ring = np.stack([center[0] + radius * np.cos(a), center[1] + ry * np.sin(a)], axis=1)
    v = np.concatenate([
        np.column_stack([ring, np.full(sections, z0)]),
        np.column_stack([ring, np.full(sections, z1)]),
        [[center[0], center[1], z0], [center[0], center[1], z1]],
    ])
    i = np.arange(sections)
    j = (i + 1) % sections
    n = sections
    side = np.concatenate([np.stack([i, j, j + n], 1), np.stack([i, j + n, i + n], 1)])
    bottom = np.stack([np.full(n, 2 * n), j, i], 1)
    top = np.stack([np.full(n, 2 * n + 1), i + n, j + n], 1)
    return _mesh(v, np.concatenate([side, bottom, top]))


def sphere(radii, center, rings: int = OBJECT_SPHERE_RINGS,
           sections: int = OBJECT_SPHERE_SECTIONS) -> trimesh.Trimesh:
    """Low-tessellation UV ellipsoid with semi-axes ``radii`` (3,) around ``center`` (3,)."""
    rx, ry, rz = radii
    theta = np.pi * np.arange(1, rings) / rings  # inner rings, poles apart
    phi = 2.0 * np.pi * np.arange(sections) / sections
    st, ct = np.sin(theta)[:, None], np.cos(theta)[:, None]
    ring_v = np.stack([rx * st * np.cos(phi), ry * st * np.sin(phi), rz * ct * np.ones_like(phi)], -1)
    v = np.concatenate([[[0, 0, rz]], ring_v.reshape(-1, 3), [[0, 0, -rz]]]) + np.asarray(center)
    n, r = sections, rings - 1
    faces = []
    j = np.arange(n)
    k = (j + 1) % n
    faces.append(np.stack([np.zeros(n, int), 1 + j, 1 + k], 1))
    for q in range(r - 1):
        a, b = 1 + q * n, 1 + (q + 1) * n
        faces.append(np.stack([a + j, b + j, b + k], 1))
        faces.append(np.stack([a + j, b + k, a + k], 1))
    last = 1 + r * n
    base = 1 + (r - 1) * n
    faces.append(np.stack([np.full(n, last), base + k, base + j], 1))
    return _mesh(v, np.concatenate(faces))


def segment_cylinder(a, b, radius: float, sections: int = LIMB_SECTIONS) -> trimesh.Trimesh:
    """Closed cylinder of ``radius`` along the segment a -> b (3,) (a limb)."""
    a, b = np.asarray(a, np.float64), np.asarray(b, np.float64)
    axis = b - a
    length = float(np.linalg.norm(axis))
    local = cylinder(radius, 0.0, length, sections)
    z = axis / length
    helper = np.array([1.0, 0.0, 0.0]) if abs(z[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    x = np.cross(helper, z)
    x /= np.linalg.norm(x)
    y = np.cross(z, x)
    rot = np.stack([x, y, z], axis=1)
    return _mesh(local.vertices @ rot.T + a, local.faces)


def concatenate(meshes) -> trimesh.Trimesh:
    meshes = list(meshes)
    vertices = np.concatenate([m.vertices for m in meshes])
    offsets = np.cumsum([0] + [len(m.vertices) for m in meshes[:-1]])
    faces = np.concatenate([m.faces + o for m, o in zip(meshes, offsets)])
    return _mesh(vertices, faces)


def transformed(mesh: trimesh.Trimesh, x: float, y: float, yaw: float, z: float = 0.0) -> trimesh.Trimesh:
    """The mesh rotated by ``yaw`` about +Z, then moved to (x, y, z)."""
    c, s = np.cos(yaw), np.sin(yaw)
    v = mesh.vertices
    out = np.column_stack([c * v[:, 0] - s * v[:, 1] + x, s * v[:, 0] + c * v[:, 1] + y, v[:, 2] + z])
    return _mesh(out, mesh.faces)


def _to_manifold(mesh: trimesh.Trimesh) -> manifold3d.Manifold:
    return manifold3d.Manifold(manifold3d.Mesh(vert_properties=np.asarray(mesh.vertices, np.float32),
                                               tri_verts=np.asarray(mesh.faces, np.uint32)))


def _from_manifold(solid: manifold3d.Manifold) -> trimesh.Trimesh:
    m = solid.to_mesh()
    return canonical(_mesh(np.asarray(m.vert_properties)[:, :3], np.asarray(m.tri_verts)))


def canonical(mesh: trimesh.Trimesh) -> trimesh.Trimesh:
    """Vertices sorted (rounded to 1e-6 m), each face rotated to start at its lowest index, faces
    sorted: the same surface in one order whatever order a boolean library produced it in."""
    v = np.round(np.asarray(mesh.vertices, np.float64), 6)
    uniq, inverse = np.unique(v, axis=0, return_inverse=True)
    f = inverse.reshape(-1)[mesh.faces]
    f = f[(f[:, 0] != f[:, 1]) & (f[:, 1] != f[:, 2]) & (f[:, 0] != f[:, 2])]
    shift = np.argmin(f, axis=1)
    rows = np.arange(len(f))[:, None]
    f = f[rows, (shift[:, None] + np.arange(3)) % 3]
    f = f[np.lexsort(f.T[::-1])]
    return _mesh(uniq, f)


def difference(solid: trimesh.Trimesh, cutters) -> trimesh.Trimesh:
    """``solid`` minus each of ``cutters`` (manifold3d booleans)."""
    result = _to_manifold(solid)
    for cutter in cutters:
        result = result - _to_manifold(cutter)
    return _from_manifold(result)


# ---------------------------------------------------------------------------------------------
# Structure


def wall(start, end, doors=(), thickness: float = WALL_THICKNESS_M, height: float = WALL_HEIGHT_M,
         door_height: float = DOOR_HEIGHT_M) -> trimesh.Trimesh:
    """An axis-aligned wall on the centreline start -> end (2,) with doorways cut out.

    ``doors`` holds (centre along the wall from ``start`` m, width m) pairs.
    """
    (x0, y0), (x1, y1) = start, end
    horizontal = abs(y1 - y0) < 1e-9
    h = thickness / 2.0
    lo = (min(x0, x1) - (0 if horizontal else h), min(y0, y1) - (h if horizontal else 0), 0.0)
    hi = (max(x0, x1) + (0 if horizontal else h), max(y0, y1) + (h if horizontal else 0), height)
    solid = box(lo, hi)
    if not doors:
        return solid
    cutters = []
    base = min(x0, x1) if horizontal else min(y0, y1)
    for centre, width in doors:
        a, b = base + centre - width / 2, base + centre + width / 2
        if horizontal:
            cutters.append(box((a, lo[1] - 0.05, -0.05), (b, hi[1] + 0.05, door_height)))
        else:
            cutters.append(box((lo[0] - 0.05, a, -0.05), (hi[0] + 0.05, b, door_height)))
    return difference(solid, cutters)


def door_frame(start, end, centre: float, width: float, thickness: float = WALL_THICKNESS_M,
               door_height: float = DOOR_HEIGHT_M) -> trimesh.Trimesh:
    """Trim around one doorway: two jambs and a head, slightly proud of the wall faces."""
    (x0, y0), (x1, y1) = start, end
    horizontal = abs(y1 - y0) < 1e-9
    t, j = thickness / 2 + 0.015, 0.05
    base = min(x0, x1) if horizontal else min(y0, y1)
    a, b = base + centre - width / 2, base + centre + width / 2
    parts = []
    for lo_s, hi_s, z0, z1 in ((a - j, a, 0.0, door_height + j), (b, b + j, 0.0, door_height + j),
                               (a, b, door_height, door_height + j)):
        if horizontal:
            parts.append(box((lo_s, y0 - t, z0), (hi_s, y0 + t, z1)))
        else:
            parts.append(box((x0 - t, lo_s, z0), (x0 + t, hi_s, z1)))
    return concatenate(parts)


def floor_quad(lo, hi, z: float = 0.0, facing_up: bool = True) -> trimesh.Trimesh:
    """A horizontal rectangle (a floor facing up, or a ceiling facing down)."""
    (x0, y0), (x1, y1) = lo, hi
    v = np.array([[x0, y0, z], [x1, y0, z], [x1, y1, z], [x0, y1, z]], np.float64)
    f = np.array([[0, 1, 2], [0, 2, 3]]) if facing_up else np.array([[0, 2, 1], [0, 3, 2]])
    return _mesh(v, f)


# ---------------------------------------------------------------------------------------------
# Furniture (receptacles and non-receptacle furniture), local frame, front at -y


def _knob(x: float, y_front: float, z: float) -> trimesh.Trimesh:
    """A round knob sticking out of a front face at local y = ``y_front`` (towards -y)."""
    return segment_cylinder((x, y_front, z), (x, y_front - 0.025, z), 0.014, KNOB_SECTIONS)


def _fronts(w: float, y_front: float, z0: float, z1: float, rows: int, cols: int,
            knob_at: str = "centre") -> list[trimesh.Trimesh]:
    """Door or drawer fronts (1 cm panels with a 1 cm reveal) and a knob on each."""
    parts = []
    cw, rh = w / cols, (z1 - z0) / rows
    for r in range(rows):
        for c in range(cols):
            x0, x1 = -w / 2 + c * cw + 0.01, -w / 2 + (c + 1) * cw - 0.01
            zz0, zz1 = z0 + r * rh + 0.01, z0 + (r + 1) * rh - 0.01
            parts.append(box((x0, y_front - 0.012, zz0), (x1, y_front, zz1)))
            if knob_at == "centre":
                kx, kz = (x0 + x1) / 2, zz1 - 0.06 if rows == 1 else (zz0 + zz1) / 2
            else:  # doors side by side: knobs near the meeting edge
                kx, kz = (x1 - 0.05) if c % 2 == 0 else (x0 + 0.05), zz1 - 0.08
            parts.append(_knob(kx, y_front - 0.012, kz))
    return parts


def _table(w, d, h, top=0.04, leg=0.05) -> list[trimesh.Trimesh]:
    parts = [box((-w / 2, -d / 2, h - top), (w / 2, d / 2, h))]
    apron = 0.08
    ax, ay = w / 2 - 0.06, d / 2 - 0.06
    parts += [box((-ax, -ay, h - top - apron), (ax, -ay + 0.02, h - top)),
              box((-ax, ay - 0.02, h - top - apron), (ax, ay, h - top)),
              box((-ax, -ay + 0.02, h - top - apron), (-ax + 0.02, ay - 0.02, h - top)),
              box((ax - 0.02, -ay + 0.02, h - top - apron), (ax, ay - 0.02, h - top))]
    for sx in (-1, 1):
        for sy in (-1, 1):
            # Leg centres 4 cm + half a leg in from each corner; round legs.
            cx, cy = sx * (w / 2 - 0.04 - leg / 2), sy * (d / 2 - 0.04 - leg / 2)
            parts.append(cylinder(leg / 2, 0.0, h - top, LEG_SECTIONS, center=(cx, cy)))
    return parts


def _seat_back_depth(spec: ReceptacleSpec) -> float:
    """Depth of a seat's back (frame and, on upholstered seats, back cushions), m."""
    return 0.06 if spec.size[0] < 0.8 else 0.32


def _arm_width(spec: ReceptacleSpec) -> float:
    return 0.0 if spec.size[0] < 0.8 else 0.15


def _shelf_board_t() -> float:
    return 0.03


#: Pillows on a bed keep this much of the mattress (from the headboard) for themselves, m.
_BED_PILLOW_ZONE_M = 0.5


def furniture_mesh(spec: ReceptacleSpec) -> trimesh.Trimesh:
    """One mesh for a catalogue receptacle or furniture item, from its ``shape``."""
    w, d, h = spec.size
    name, shape = spec.name, spec.shape
    if name == "tv":
        return concatenate([box((-w / 2, -0.03, 0.12), (w / 2, 0.03, h)),
                            box((-w / 2 + 0.02, -0.035, 0.14), (w / 2 - 0.02, -0.03, h - 0.02)),
                            segment_cylinder((0, 0, 0.02), (0, 0, 0.13), 0.025, KNOB_SECTIONS),
                            cylinder(0.13, 0.0, 0.02, LEG_SECTIONS, radius_y=d / 2)])
    if name == "toilet":
        return concatenate([cylinder(w / 2 - 0.03, 0.0, 0.38, LEG_SECTIONS, center=(0.0, -0.08), radius_y=0.24),
                            cylinder(w / 2, 0.38, 0.42, LEG_SECTIONS, center=(0.0, -0.08), radius_y=0.245),
                            box((-w / 2, d / 2 - 0.2, 0.0), (w / 2, d / 2, h)),
                            _knob(0.12, d / 2 - 0.2, h - 0.06)])
    if name == "bathtub":
        outer = box((-w / 2, -d / 2, 0.0), (w / 2, d / 2, h))
        tub = difference(outer, [box((-w / 2 + 0.07, -d / 2 + 0.07, 0.12), (w / 2 - 0.07, d / 2 - 0.07, h + 0.1))])
        tap = segment_cylinder((0, d / 2 - 0.035, h), (0, d / 2 - 0.035, h + 0.2), 0.015, KNOB_SECTIONS)
        spout = segment_cylinder((0, d / 2 - 0.035, h + 0.2), (0, d / 2 - 0.17, h + 0.2), 0.015, KNOB_SECTIONS)
        return concatenate([tub, tap, spout])
    if name == "plant":
        fz = 0.35 + (h - 0.35) / 2
        fr = (h - 0.35) / 2
        return concatenate([cylinder(w * 0.3, 0.0, 0.33, LEG_SECTIONS), cylinder(w * 0.33, 0.3, 0.35, LEG_SECTIONS),
                            segment_cylinder((0, 0, 0.33), (0, 0, fz), 0.02, 6),
                            sphere((w / 2, d / 2, fr * 0.8), (0.0, 0.0, fz + 0.1), 7, 12),
                            sphere((w * 0.35, d * 0.35, fr * 0.5), (w * 0.15, -d * 0.1, fz - 0.2), 6, 10),
                            sphere((w * 0.3, d * 0.3, fr * 0.45), (-w * 0.15, d * 0.1, fz - 0.25), 6, 10)])
    if shape == "table":
        return concatenate(_table(w, d, h))
    if shape == "shelf":
        t = _shelf_board_t()
        parts = [box((-w / 2, -d / 2, 0.0), (-w / 2 + t, d / 2, h)), box((w / 2 - t, -d / 2, 0.0), (w / 2, d / 2, h)),
                 box((-w / 2 + t, d / 2 - 0.02, 0.0), (w / 2 - t, d / 2, h)),
                 box((-w / 2 + t, -d / 2, 0.0), (w / 2 - t, d / 2 - 0.02, 0.08))]
        for z in spec.surface_heights:
            parts.append(box((-w / 2 + t, -d / 2, z - t), (w / 2 - t, d / 2 - 0.02, z)))
        return concatenate(parts)
    if shape == "seat":
        s = spec.surface_heights[0]
        back, arm = _seat_back_depth(spec), _arm_width(spec)
        if arm == 0.0:  # a chair: round legs, seat board, a back of posts and slats
            parts = [box((-w / 2, -d / 2, s - 0.05), (w / 2, d / 2, s))]
            for sx in (-1, 1):
                for sy in (-1, 1):
                    cx, cy = sx * (w / 2 - 0.03), sy * (d / 2 - 0.03)
                    parts.append(cylinder(0.022, 0.0, s - 0.05, LEG_SECTIONS, center=(cx, cy)))
                parts.append(box((sx * (w / 2 - 0.03) - 0.025, d / 2 - back, s), (sx * (w / 2 - 0.03) + 0.025, d / 2, h)))
            for k in range(3):
                z0 = s + 0.12 + k * 0.11
                parts.append(box((-w / 2 + 0.055, d / 2 - back + 0.01, z0), (w / 2 - 0.055, d / 2 - 0.01, z0 + 0.06)))
            parts.append(box((-w / 2 + 0.055, d / 2 - back, h - 0.06), (w / 2 - 0.055, d / 2, h)))
            return concatenate(parts)
        frame_back = 0.2
        base_z = s - 0.12
        n_cushions = max(1, round((w - 2 * arm) / 0.6))
        cw = (w - 2 * arm) / n_cushions
        parts = [box((-w / 2 + arm, -d / 2, 0.08), (w / 2 - arm, d / 2 - frame_back, base_z)),
                 box((-w / 2, d / 2 - frame_back, 0.08), (w / 2, d / 2, h)),
                 box((-w / 2, -d / 2, 0.08), (-w / 2 + arm, d / 2 - frame_back, 0.62)),
                 box((w / 2 - arm, -d / 2, 0.08), (w / 2, d / 2 - frame_back, 0.62))]
        for sx in (-1, 1):  # short round feet
            for sy in (-1, 1):
                parts.append(cylinder(0.03, 0.0, 0.08, KNOB_SECTIONS, center=(sx * (w / 2 - 0.06), sy * (d / 2 - 0.06))))
        for k in range(n_cushions):
            x0, x1 = -w / 2 + arm + k * cw + 0.005, -w / 2 + arm + (k + 1) * cw - 0.005
            parts.append(box((x0, -d / 2 + 0.01, base_z), (x1, d / 2 - frame_back, s)))
            parts.append(box((x0, d / 2 - back, s), (x1, d / 2 - frame_back, min(h - 0.02, s + 0.33))))
        return concatenate(parts)
    if shape == "bed":
        s = spec.surface_heights[0]
        parts = [box((-w / 2, -d / 2, 0.1), (w / 2, d / 2 - 0.06, 0.3)),
                 box((-w / 2 + 0.03, -d / 2 + 0.03, 0.3), (w / 2 - 0.03, d / 2 - 0.09, s)),
                 box((-w / 2, d / 2 - 0.06, 0.0), (w / 2, d / 2, 1.0))]
        for sx in (-1, 1):
            parts.append(box((sx * (w / 2 - 0.03) - 0.03, -d / 2, 0.0), (sx * (w / 2 - 0.03) + 0.03, -d / 2 + 0.06, 0.1)))
        n_pillows = 2 if w > 1.2 else 1
        pw = (w - 0.1) / n_pillows
        for k in range(n_pillows):
            cx = -w / 2 + 0.05 + (k + 0.5) * pw
            parts.append(sphere((pw / 2 - 0.03, 0.18, 0.07), (cx, d / 2 - 0.09 - 0.22, s + 0.06), 6, 14))
        return concatenate(parts)
    if shape == "sink":
        solid = box((-w / 2, -d / 2, 0.0), (w / 2, d / 2, h))
        bw, bd = _sink_basin(spec)
        body = difference(solid, [box((-bw / 2, -bd / 2, h - 0.18), (bw / 2, bd / 2, h + 0.1))])
        fy = d / 2 - 0.05
        return concatenate([body, segment_cylinder((0, fy, h), (0, fy, h + 0.28), 0.016, KNOB_SECTIONS),
                            segment_cylinder((0, fy, h + 0.28), (0, fy - 0.16, h + 0.28), 0.014, KNOB_SECTIONS),
                            _knob(0.09, fy + 0.0, h + 0.05), _knob(-0.09, fy + 0.0, h + 0.05)]
                           + _fronts(w, -d / 2, 0.1, h - 0.05, 1, 2, "edge"))
    # "box": a carcass with a plinth recess, then fronts (doors or drawers) and knobs.
    top_t = 0.03
    parts = [box((-w / 2, -d / 2 + 0.05, 0.0), (w / 2, d / 2, 0.08)),
             box((-w / 2, -d / 2 + 0.012, 0.08), (w / 2, d / 2, h - top_t)),
             box((-w / 2, -d / 2, h - top_t), (w / 2, d / 2, h))]
    yf = -d / 2 + 0.012
    if name == "fridge":
        parts += [box((-w / 2 + 0.01, yf - 0.02, 0.1), (w / 2 - 0.01, yf, 1.15)),
                  box((-w / 2 + 0.01, yf - 0.02, 1.17), (w / 2 - 0.01, yf, h - 0.04)),
                  segment_cylinder((w / 2 - 0.07, yf - 0.02, 0.75), (w / 2 - 0.07, yf - 0.02, 1.1), 0.013, KNOB_SECTIONS),
                  segment_cylinder((w / 2 - 0.07, yf - 0.02, 1.22), (w / 2 - 0.07, yf - 0.02, 1.45), 0.013, KNOB_SECTIONS)]
    elif name in ("dresser", "nightstand"):
        parts += _fronts(w, yf, 0.08, h - top_t, 3 if name == "dresser" else 2, 2 if name == "dresser" else 1)
    elif name == "tv_stand":
        parts += _fronts(w, yf, 0.08, h - top_t, 1, 3)
    elif h > 0.4:
        cols = max(1, round(w / 0.5))
        parts += _fronts(w, yf, 0.1, h - top_t - 0.16, 1, cols, "edge")
        parts += _fronts(w, yf, h - top_t - 0.15, h - top_t, 1, cols)
    return concatenate(parts)


def _sink_basin(spec: ReceptacleSpec) -> tuple[float, float]:
    return 0.45, spec.size[1] - 0.25


def tv_local_offset(stand: ReceptacleSpec, tv: ReceptacleSpec) -> tuple[float, float, float]:
    """Where a TV stands on a TV stand: local (x, y, z) of the TV's footprint centre."""
    return 0.0, stand.size[1] / 2 - tv.size[1] / 2 - 0.04, stand.surface_heights[0]


def surfaces(spec: ReceptacleSpec) -> list[Surface]:
    """The rectangles (local frame) objects may rest on, inset 2 cm from the edges."""
    w, d, _h = spec.size
    e = 0.02
    if spec.shape == "shelf":
        t = _shelf_board_t()
        zs = list(spec.surface_heights)
        out = []
        for i, z in enumerate(zs):
            above = (zs[i + 1] - t) if i + 1 < len(zs) else 0.6 + z
            out.append(Surface((-w / 2 + t + e, -d / 2 + e), (w / 2 - t - e, d / 2 - 0.02 - e), z, above - z))
        return out
    z = spec.surface_heights[0]
    if spec.shape == "seat":
        back, arm = _seat_back_depth(spec), _arm_width(spec)
        return [Surface((-w / 2 + arm + e, -d / 2 + e), (w / 2 - arm - e, d / 2 - back - e), z, 0.5)]
    if spec.shape == "bed":
        return [Surface((-w / 2 + 0.03 + e, -d / 2 + 0.03 + e),
                        (w / 2 - 0.03 - e, d / 2 - 0.09 - _BED_PILLOW_ZONE_M), z, 0.6)]
    if spec.shape == "sink":
        bw, _ = _sink_basin(spec)
        return [Surface((-w / 2 + e, -d / 2 + e), (-bw / 2 - e, d / 2 - e), z, 0.5),
                Surface((bw / 2 + e, -d / 2 + e), (w / 2 - e, d / 2 - e), z, 0.5)]
    if spec.name == "tv_stand":
        return [Surface((-w / 2 + e, -d / 2 + e), (w / 2 - e, d / 2 - 0.04 - 0.08 - 0.03), z, 0.5)]
    clearance = 0.6 if z > 1.5 else 0.5
    return [Surface((-w / 2 + e, -d / 2 + e), (w / 2 - e, d / 2 - e), z, clearance)]


# ---------------------------------------------------------------------------------------------
# Pickable objects, local frame: footprint centred on the origin, bottom at z = 0


def object_mesh(spec: ObjectSpec) -> trimesh.Trimesh:
    w, d, h = spec.size
    if spec.shape == "cylinder":
        return cylinder(w / 2, 0.0, h, OBJECT_CYLINDER_SECTIONS, radius_y=d / 2)
    if spec.shape == "sphere":
        return sphere((w / 2, d / 2, h / 2), (0.0, 0.0, h / 2))
    return rounded_box(w, d, h, radius=min(0.2 * min(w, d), 0.02))


def rounded_box(w: float, d: float, h: float, radius: float, corner_sections: int = 4) -> trimesh.Trimesh:
    """A w x d x h prism (bottom at z = 0, centred in xy) with rounded vertical edges."""
    r = max(min(radius, w / 2 - 1e-4, d / 2 - 1e-4), 0.0)
    if r <= 1e-4:
        return box((-w / 2, -d / 2, 0.0), (w / 2, d / 2, h))
    ring = []
    for k, (cx, cy) in enumerate(((w / 2 - r, d / 2 - r), (-w / 2 + r, d / 2 - r),
                                  (-w / 2 + r, -d / 2 + r), (w / 2 - r, -d / 2 + r))):
        a = k * np.pi / 2 + np.linspace(0.0, np.pi / 2, corner_sections + 1)
        ring += list(zip(cx + r * np.cos(a), cy + r * np.sin(a)))
    ring = np.asarray(ring)
    n = len(ring)
    v = np.concatenate([np.column_stack([ring, np.zeros(n)]), np.column_stack([ring, np.full(n, h)]),
                        [[0.0, 0.0, 0.0], [0.0, 0.0, h]]])
    i = np.arange(n)
    j = (i + 1) % n
    side = np.concatenate([np.stack([i, j, j + n], 1), np.stack([i, j + n, i + n], 1)])
    bottom = np.stack([np.full(n, 2 * n), j, i], 1)
    top = np.stack([np.full(n, 2 * n + 1), i + n, j + n], 1)
    return _mesh(v, np.concatenate([side, bottom, top]))


# ---------------------------------------------------------------------------------------------
# People: an articulated humanoid, one mesh per body part, local frame facing +x

#: Distance from a standing-at-counter person's origin to the counter's front edge, m.
COUNTER_STAND_OFF_M = 0.3
#: Thigh length of a seated person, m (knee ahead of the hip).
THIGH_M = 0.45


def person_parts(posture: str, seat_height: float = 0.45) -> list[tuple[str, trimesh.Trimesh]]:
    """Body parts (name, mesh) of a person in ``posture``, local frame, facing +x.

    The origin is on the floor under the hips (standing: between the feet; sitting: under the
    seat point the hips rest on). Postures: "standing", "sitting" (hips at ``seat_height``),
    "standing_at_counter" (forearms reaching forward to a counter top ~0.9 m high).
    """
    if posture not in ("standing", "sitting", "standing_at_counter"):
        raise ValueError(f"unknown posture {posture!r}")
    sitting = posture == "sitting"
    hip_z = seat_height + 0.08 if sitting else 0.92
    torso_z0, torso_z1 = hip_z - 0.03, hip_z + 0.55
    shoulder_z = torso_z1 - 0.06
    parts: list[tuple[str, trimesh.Trimesh]] = [
        ("pelvis", cylinder(0.11, torso_z0, torso_z0 + 0.16, 14, radius_y=0.17)),
        ("torso", cylinder(0.11, torso_z0 + 0.16, torso_z1, 14, radius_y=0.185)),
        ("neck", segment_cylinder((0, 0, torso_z1), (0, 0, torso_z1 + 0.07), 0.045, 10)),
        ("head", sphere((0.1, 0.09, 0.12), (0.01, 0.0, torso_z1 + 0.18), 8, 14)),
    ]
    for side, sy in (("left", 1.0), ("right", -1.0)):
        hip = np.array([0.0, 0.1 * sy, hip_z])
        if sitting:
            knee = hip + [THIGH_M, 0.0, 0.0]
            ankle = np.array([THIGH_M + 0.03, 0.1 * sy, 0.09])
        else:
            knee = np.array([0.01, 0.1 * sy, 0.5])
            ankle = np.array([0.0, 0.1 * sy, 0.09])
        shoulder = np.array([0.0, 0.22 * sy, shoulder_z])
        if posture == "standing":
            elbow = shoulder + [0.02, 0.03 * sy, -0.29]
            wrist = elbow + [0.06, 0.0, -0.26]
        elif posture == "standing_at_counter":
            elbow = shoulder + [0.1, -0.01 * sy, -0.27]
            wrist = elbow + [0.26, -0.05 * sy, -0.04]
        else:
            elbow = shoulder + [0.06, 0.02 * sy, -0.28]
            wrist = elbow + [0.27, -0.06 * sy, -0.02]
        parts += [
            (f"{side}_upper_leg", segment_cylinder(hip, knee, 0.07)),
            (f"{side}_lower_leg", segment_cylinder(knee, ankle, 0.055)),
            (f"{side}_foot", box((ankle[0] - 0.05, ankle[1] - 0.045, 0.0), (ankle[0] + 0.19, ankle[1] + 0.045, 0.09))),
            (f"{side}_upper_arm", segment_cylinder(shoulder, elbow, 0.045)),
            (f"{side}_lower_arm", segment_cylinder(elbow, wrist, 0.04)),
            (f"{side}_hand", sphere((0.05, 0.03, 0.045), wrist + [0.03, 0.0, -0.01], 5, 8)),
        ]
    return parts
