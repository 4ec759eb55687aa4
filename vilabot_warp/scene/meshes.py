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
OBJECT_CYLINDER_SECTIONS = 12
OBJECT_SPHERE_RINGS = 5
OBJECT_SPHERE_SECTIONS = 8
LIMB_SECTIONS = 8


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


def _table(w, d, h, top=0.04, leg=0.05) -> list[trimesh.Trimesh]:
    parts = [box((-w / 2, -d / 2, h - top), (w / 2, d / 2, h))]
    for sx in (-1, 1):
        for sy in (-1, 1):
            # Leg centres 4 cm + half a leg in from each corner.
            cx, cy = sx * (w / 2 - 0.04 - leg / 2), sy * (d / 2 - 0.04 - leg / 2)
            parts.append(box((cx - leg / 2, cy - leg / 2, 0.0), (cx + leg / 2, cy + leg / 2, h - top)))
    return parts


def _seat_back_depth(spec: ReceptacleSpec) -> float:
    return 0.06 if spec.size[0] < 0.8 else 0.2


def _arm_width(spec: ReceptacleSpec) -> float:
    return 0.0 if spec.size[0] < 0.8 else 0.15


def _shelf_board_t() -> float:
    return 0.03


def furniture_mesh(spec: ReceptacleSpec) -> trimesh.Trimesh:
    """One mesh for a catalogue receptacle or furniture item, from its ``shape``."""
    w, d, h = spec.size
    name, shape = spec.name, spec.shape
    if name == "tv":
        return concatenate([box((-w / 2, -d / 2, 0.05), (w / 2, d / 2, h)),
                            box((-0.15, -0.06, 0.0), (0.15, 0.06, 0.05))])
    if name == "toilet":
        return concatenate([cylinder(w / 2, 0.0, 0.42, 10, center=(0.0, -0.1), radius_y=0.25),
                            box((-w / 2, d / 2 - 0.2, 0.0), (w / 2, d / 2, h))])
    if name == "bathtub":
        outer = box((-w / 2, -d / 2, 0.0), (w / 2, d / 2, h))
        return difference(outer, [box((-w / 2 + 0.07, -d / 2 + 0.07, 0.12), (w / 2 - 0.07, d / 2 - 0.07, h + 0.1))])
    if name == "plant":
        return concatenate([cylinder(w * 0.35, 0.0, 0.35, 10), sphere((w / 2, d / 2, (h - 0.35) / 2),
                                                                      (0.0, 0.0, 0.35 + (h - 0.35) / 2), 5, 8)])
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
        if arm == 0.0:  # a chair: legs, seat board, back
            parts = [box((-w / 2, -d / 2, s - 0.05), (w / 2, d / 2, s)),
                     box((-w / 2, d / 2 - back, s), (w / 2, d / 2, h))]
            for sx in (-1, 1):
                for sy in (-1, 1):
                    cx, cy = sx * (w / 2 - 0.03), sy * (d / 2 - 0.03)
                    parts.append(box((cx - 0.025, cy - 0.025, 0.0), (cx + 0.025, cy + 0.025, s - 0.05)))
            return concatenate(parts)
        return concatenate([box((-w / 2 + arm, -d / 2, 0.0), (w / 2 - arm, d / 2 - back, s)),
                            box((-w / 2, d / 2 - back, 0.0), (w / 2, d / 2, h)),
                            box((-w / 2, -d / 2, 0.0), (-w / 2 + arm, d / 2 - back, 0.62)),
                            box((w / 2 - arm, -d / 2, 0.0), (w / 2, d / 2 - back, 0.62))])
    if shape == "bed":
        s = spec.surface_heights[0]
        return concatenate([box((-w / 2, -d / 2, 0.0), (w / 2, d / 2 - 0.06, 0.3)),
                            box((-w / 2 + 0.03, -d / 2 + 0.03, 0.3), (w / 2 - 0.03, d / 2 - 0.09, s)),
                            box((-w / 2, d / 2 - 0.06, 0.0), (w / 2, d / 2, 1.0))])
    if shape == "sink":
        solid = box((-w / 2, -d / 2, 0.0), (w / 2, d / 2, h))
        bw, bd = _sink_basin(spec)
        return difference(solid, [box((-bw / 2, -bd / 2, h - 0.18), (bw / 2, bd / 2, h + 0.1))])
    # "box": a solid block with a plinth recess and a handle strip for a little shape.
    parts = [box((-w / 2, -d / 2 + 0.04, 0.0), (w / 2, d / 2, 0.08)), box((-w / 2, -d / 2, 0.08), (w / 2, d / 2, h))]
    if h > 0.4 and name != "fridge":
        parts.append(box((-w / 2 + 0.1, -d / 2 - 0.02, h - 0.12), (w / 2 - 0.1, -d / 2, h - 0.09)))
    elif name == "fridge":
        parts.append(box((w / 2 - 0.1, -d / 2 - 0.03, 0.9), (w / 2 - 0.07, -d / 2, 1.4)))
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
        return [Surface((-w / 2 + 0.03 + e, -d / 2 + 0.03 + e), (w / 2 - 0.03 - e, d / 2 - 0.09 - e), z, 0.6)]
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
    return box((-w / 2, -d / 2, 0.0), (w / 2, d / 2, h))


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
        ("torso", box((-0.11, -0.18, torso_z0), (0.11, 0.18, torso_z1))),
        ("neck", segment_cylinder((0, 0, torso_z1), (0, 0, torso_z1 + 0.07), 0.045, 6)),
        ("head", sphere((0.1, 0.09, 0.12), (0.01, 0.0, torso_z1 + 0.18), 5, 8)),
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
            (f"{side}_hand", sphere((0.05, 0.03, 0.045), wrist + [0.03, 0.0, -0.01], 4, 6)),
        ]
    return parts
