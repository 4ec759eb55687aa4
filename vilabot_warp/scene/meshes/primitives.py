"""Mesh primitives every recipe is made of: boxes, cylinders, ellipsoids, limbs, rounded
prisms, floor quads, and the booleans (manifold3d) behind walls with doorways, the sink basin
and the bathtub.

All return plain ``trimesh.Trimesh`` triangles, counter-clockwise seen from outside, built with
``process=False`` so trimesh never merges or reorders them: the arrays are exactly as built.
"""

from __future__ import annotations

import manifold3d
import numpy as np
import trimesh

# Tessellation of round things. Low on purpose: a home should be ~30k triangles.
OBJECT_CYLINDER_SECTIONS = 20
OBJECT_SPHERE_RINGS = 7
OBJECT_SPHERE_SECTIONS = 12
LIMB_SECTIONS = 12
LEG_SECTIONS = 16
KNOB_SECTIONS = 10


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


def floor_quad(lo, hi, z: float = 0.0, facing_up: bool = True) -> trimesh.Trimesh:
    """A horizontal rectangle (a floor facing up, or a ceiling facing down)."""
    (x0, y0), (x1, y1) = lo, hi
    v = np.array([[x0, y0, z], [x1, y0, z], [x1, y1, z], [x0, y1, z]], np.float64)
    f = np.array([[0, 1, 2], [0, 2, 3]]) if facing_up else np.array([[0, 2, 1], [0, 3, 2]])
    return _mesh(v, f)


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
