"""The gprim readers of the USD loader: each supported gprim type's triangles in its own frame
(``Mesh`` fan-triangulated; the implicit gprims tessellated by ``usd_gprims``)."""

from __future__ import annotations

import numpy as np
from pxr import Usd, UsdGeom

from vilabot_warp.errors import UserError
from vilabot_warp.scene import usd_gprims


def _read_mesh(prim: Usd.Prim, time: Usd.TimeCode) -> tuple[np.ndarray, np.ndarray]:
    mesh = UsdGeom.Mesh(prim)
    points = mesh.GetPointsAttr().Get(time)
    counts = mesh.GetFaceVertexCountsAttr().Get(time)
    indices = mesh.GetFaceVertexIndicesAttr().Get(time)
    if points is None or counts is None or indices is None or len(points) == 0:
        return np.zeros((0, 3)), np.zeros((0, 3), np.int64)
    points = np.asarray(points, dtype=np.float64).reshape(-1, 3)
    triangles = fan_triangulate(np.asarray(counts, np.int64), np.asarray(indices, np.int64))
    if len(triangles) and (triangles.min() < 0 or triangles.max() >= len(points)):
        raise UserError(f"mesh {prim.GetPath()} has faceVertexIndices outside its {len(points)} points")
    return points, triangles


def fan_triangulate(counts: np.ndarray, indices: np.ndarray) -> np.ndarray:
    """Split polygons into triangles (v0, vk, vk+1), vectorised.

    Args:
        counts: (F,) vertices per face (faces with fewer than 3 give no triangles).
        indices: (sum(counts),) vertex index per face corner, face after face.

    Returns:
        (sum(max(counts - 2, 0)), 3) int64 vertex indices, same winding as the polygons.
    """
    if counts.sum() != len(indices):
        raise UserError(
            f"mesh faceVertexCounts sum to {int(counts.sum())} but there are {len(indices)} "
            "faceVertexIndices"
        )
    if len(counts) and (counts == counts[0]).all() and counts[0] in (3, 4):
        # The common cases, without the general gather: all triangles, or all quads.
        if counts[0] == 3:
            return indices.reshape(-1, 3)
        quads = indices.reshape(-1, 4)
        return np.stack([quads[:, [0, 1, 2]], quads[:, [0, 2, 3]]], axis=1).reshape(-1, 3)
    starts = np.cumsum(counts) - counts
    per_face = np.maximum(counts - 2, 0)
    face = np.repeat(np.arange(len(counts)), per_face)
    k = np.arange(int(per_face.sum())) - np.repeat(np.cumsum(per_face) - per_face, per_face)
    first = starts[face]
    return np.stack([indices[first], indices[first + k + 1], indices[first + k + 2]], axis=1)


def _attr(prim: Usd.Prim, name: str, time: Usd.TimeCode):
    return prim.GetAttribute(name).Get(time)


def _axis(prim: Usd.Prim, time: Usd.TimeCode) -> str:
    return str(_attr(prim, "axis", time) or "Z")


def _read_cube(prim, time):
    return usd_gprims.cube(float(_attr(prim, "size", time)))


def _read_sphere(prim, time):
    return usd_gprims.sphere(float(_attr(prim, "radius", time)))


def _read_cylinder(prim, time):
    r = float(_attr(prim, "radius", time))
    points, triangles = usd_gprims.cylinder(r, r, float(_attr(prim, "height", time)))
    return usd_gprims.along_axis(points, _axis(prim, time)), triangles


def _read_cylinder_1(prim, time):
    points, triangles = usd_gprims.cylinder(
        float(_attr(prim, "radiusBottom", time)), float(_attr(prim, "radiusTop", time)),
        float(_attr(prim, "height", time)))
    return usd_gprims.along_axis(points, _axis(prim, time)), triangles


def _read_cone(prim, time):
    points, triangles = usd_gprims.cone(float(_attr(prim, "radius", time)),
                                        float(_attr(prim, "height", time)))
    return usd_gprims.along_axis(points, _axis(prim, time)), triangles


def _read_capsule(prim, time):
    r = float(_attr(prim, "radius", time))
    points, triangles = usd_gprims.capsule(r, r, float(_attr(prim, "height", time)))
    return usd_gprims.along_axis(points, _axis(prim, time)), triangles


def _read_capsule_1(prim, time):
    points, triangles = usd_gprims.capsule(
        float(_attr(prim, "radiusBottom", time)), float(_attr(prim, "radiusTop", time)),
        float(_attr(prim, "height", time)))
    return usd_gprims.along_axis(points, _axis(prim, time)), triangles


def _read_plane(prim, time):
    return usd_gprims.plane(float(_attr(prim, "width", time)), float(_attr(prim, "length", time)),
                            _axis(prim, time))


#: Gprim type name -> reader (prim, time) -> (local points, triangles).
GPRIM_READERS = {
    "Mesh": _read_mesh,
    "Cube": _read_cube,
    "Sphere": _read_sphere,
    "Cylinder": _read_cylinder,
    "Cylinder_1": _read_cylinder_1,
    "Cone": _read_cone,
    "Capsule": _read_capsule,
    "Capsule_1": _read_capsule_1,
    "Plane": _read_plane,
}


def gprim_local(prim: Usd.Prim, time: Usd.TimeCode) -> tuple[np.ndarray, np.ndarray] | None:
    """A gprim's triangles in its own frame, counter-clockwise seen from outside; None if empty."""
    points, triangles = GPRIM_READERS[prim.GetTypeName()](prim, time)
    if len(triangles) == 0:
        return None
    if not np.isfinite(points).all():
        raise UserError(f"prim {prim.GetPath()} has non-finite (NaN or inf) points")
    if UsdGeom.Gprim(prim).GetOrientationAttr().Get(time) == UsdGeom.Tokens.leftHanded:
        triangles = triangles[:, [0, 2, 1]]
    return points, triangles
