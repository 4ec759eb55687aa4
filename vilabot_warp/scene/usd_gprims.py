"""Triangle meshes for USD's implicit primitives (Cube, Sphere, Cylinder, Cone, Capsule, Plane).

Each function returns ``(points (N, 3) float64, triangles (T, 3) int64)`` in the prim's local
frame, counter-clockwise seen from outside (the right-handed USD convention), with the same
placement and extent as the USD schema: centred at the origin, ``height`` along ``axis``.

Round shapes use ``SEGMENTS`` steps around the axis and ``SEGMENTS // 2`` from pole to pole. Both
are multiples of 4 and rings include the equator, so the tessellation touches the analytic extent
on every axis: an unrotated sphere's bounding box is exactly ``[-r, r]^3``.
"""

from __future__ import annotations

import numpy as np

#: Steps around the axis of a round primitive (multiple of 4: the box extent stays exact).
SEGMENTS = 24


def cube(size: float) -> tuple[np.ndarray, np.ndarray]:
    """UsdGeom.Cube: edge length ``size``, centred at the origin."""
    h = 0.5 * size
    corners = np.array(
        [[x, y, z] for z in (-h, h) for y in (-h, h) for x in (-h, h)], dtype=np.float64
    )  # index = x_bit + 2 y_bit + 4 z_bit
    quads = np.array(
        [
            [0, 2, 3, 1],  # -z (looking up from below: counter-clockwise)
            [4, 5, 7, 6],  # +z
            [0, 1, 5, 4],  # -y
            [2, 6, 7, 3],  # +y
            [0, 4, 6, 2],  # -x
            [1, 3, 7, 5],  # +x
        ],
        dtype=np.int64,
    )
    triangles = np.concatenate([quads[:, [0, 1, 2]], quads[:, [0, 2, 3]]])
    return corners, triangles


def revolve(profile: np.ndarray, segments: int = SEGMENTS) -> tuple[np.ndarray, np.ndarray]:
    """A closed surface of revolution about +Z from a (K, 2) profile of (radius, z), bottom to top.

    The first and last profile points must have radius 0 (the poles); each becomes one vertex.
    """
    profile = np.asarray(profile, dtype=np.float64)
    angles = 2.0 * np.pi * np.arange(segments) / segments
    cos, sin = np.cos(angles), np.sin(angles)
    # Snap the quarter turns so cos(pi/2) is 0, not 6e-17: bounding boxes come out exact.
    cos[np.isclose(cos, 0.0, atol=1e-12)] = 0.0
    sin[np.isclose(sin, 0.0, atol=1e-12)] = 0.0
    rings = profile[1:-1]
    num_rings = len(rings)
    ring_points = np.stack(
        [
            rings[:, :1] * cos[None, :],
            rings[:, :1] * sin[None, :],
            np.repeat(rings[:, 1:2], segments, axis=1),
        ],
        axis=-1,
    ).reshape(-1, 3)
    bottom, top = num_rings * segments, num_rings * segments + 1
    points = np.concatenate(
        [ring_points, [[0.0, 0.0, profile[0, 1]], [0.0, 0.0, profile[-1, 1]]]]
    )
    j = np.arange(segments)
    j_next = (j + 1) % segments
    tris = [np.stack([np.full(segments, bottom), j_next, j], axis=1)]  # bottom fan, faces down
    for i in range(num_rings - 1):
        a, b = i * segments + j, i * segments + j_next
        c, d = (i + 1) * segments + j_next, (i + 1) * segments + j
        tris += [np.stack([a, b, c], axis=1), np.stack([a, c, d], axis=1)]
    last = (num_rings - 1) * segments
    tris.append(np.stack([last + j, last + j_next, np.full(segments, top)], axis=1))  # top fan
    return points, np.concatenate(tris).astype(np.int64)


def sphere(radius: float, segments: int = SEGMENTS) -> tuple[np.ndarray, np.ndarray]:
    """UsdGeom.Sphere: ``radius``, centred at the origin."""
    polar = np.linspace(np.pi, 0.0, segments // 2 + 1)  # from the south pole up
    profile = np.stack([radius * np.sin(polar), radius * np.cos(polar)], axis=1)
    profile[0, 0] = profile[-1, 0] = 0.0
    profile[np.isclose(profile, 0.0, atol=1e-12 * max(radius, 1e-30))] = 0.0
    return revolve(profile, segments)


def cylinder(radius_bottom: float, radius_top: float, height: float) -> tuple[np.ndarray, np.ndarray]:
    """UsdGeom.Cylinder (radius_bottom == radius_top) or Cylinder_1, along +Z."""
    h = 0.5 * height
    profile = [[0.0, -h], [radius_bottom, -h], [radius_top, h], [0.0, h]]
    return revolve(np.array(profile))


def cone(radius: float, height: float) -> tuple[np.ndarray, np.ndarray]:
    """UsdGeom.Cone: base of ``radius`` at -height/2, apex at +height/2, along +Z."""
    h = 0.5 * height
    points, triangles = revolve(np.array([[0.0, -h], [radius, -h], [0.0, h]]))
    return points, triangles


def capsule(radius_bottom: float, radius_top: float, height: float,
            segments: int = SEGMENTS) -> tuple[np.ndarray, np.ndarray]:
    """UsdGeom.Capsule (equal radii) or Capsule_1, along +Z, as USD 26 defines it.

    A conical frustum of radius ``radius_bottom`` at z = -height/2 and ``radius_top`` at
    +height/2, closed by two spheres tangent to its slant at those rims. With the slope
    s = (rb - rt) / height each sphere has radius r sqrt(1 + s^2) and its centre moves s r
    towards the bottom; the tangent points sit at latitude atan(s) on both spheres. With equal
    radii this is a cylinder of ``height`` capped by hemispheres.
    """
    h = 0.5 * height
    slope = (radius_bottom - radius_top) / height if height > 0 else 0.0
    secant = float(np.sqrt(1.0 + slope * slope))
    tangent = float(np.arctan(slope))
    n = segments // 4
    bottom_lat = np.linspace(-0.5 * np.pi, tangent, n + 1)
    top_lat = np.linspace(tangent, 0.5 * np.pi, n + 1)
    # Keep the larger sphere's equator (the widest ring) so the box across the axis is exact.
    if tangent > 0:
        bottom_lat = np.union1d(bottom_lat, [0.0])
    elif tangent < 0:
        top_lat = np.union1d(top_lat, [0.0])
    r_bottom, c_bottom = radius_bottom * secant, -h - slope * radius_bottom
    r_top, c_top = radius_top * secant, h - slope * radius_top
    below = np.stack([r_bottom * np.cos(bottom_lat), c_bottom + r_bottom * np.sin(bottom_lat)], 1)
    above = np.stack([r_top * np.cos(top_lat), c_top + r_top * np.sin(top_lat)], 1)
    profile = np.concatenate([below, above])
    profile[0, 0] = profile[-1, 0] = 0.0
    profile[np.isclose(profile, 0.0, atol=1e-12)] = 0.0
    return revolve(profile, segments)


def plane(width: float, length: float, axis: str = "Z") -> tuple[np.ndarray, np.ndarray]:
    """UsdGeom.Plane: a ``width`` x ``length`` rectangle through the origin, facing +``axis``.

    As the schema says: width lies along x (z when axis is X), length along y (z when axis is Y).
    """
    w, l = 0.5 * width, 0.5 * length
    u = np.array([-w, w, w, -w])
    v = np.array([-l, -l, l, l])
    zero = np.zeros(4)
    if axis == "X":
        points = np.stack([zero, v, u], axis=1)
    elif axis == "Y":
        points = np.stack([u, zero, v], axis=1)
    else:
        points = np.stack([u, v, zero], axis=1)
    triangles = np.array([[0, 1, 2], [0, 2, 3]], dtype=np.int64)
    normal = np.cross(points[1] - points[0], points[2] - points[0])
    if normal["XYZ".index(axis)] < 0:
        triangles = triangles[:, [0, 2, 1]]
    return points, triangles


def along_axis(points: np.ndarray, axis: str) -> np.ndarray:
    """Turn points built along +Z so that +Z goes to ``axis`` ("X", "Y" or "Z").

    Cyclic permutations of the coordinates are rotations, so the winding stays outward.
    """
    if axis == "X":
        return points[:, [2, 0, 1]]  # new x = old z, new y = old x, new z = old y
    if axis == "Y":
        return points[:, [1, 2, 0]]  # new x = old y, new y = old z, new z = old x
    return points
