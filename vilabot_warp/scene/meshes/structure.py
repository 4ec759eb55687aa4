"""Structure: walls with doorways cut out, and the trim around each doorway.

A wall is an axis-aligned box on its centreline; doorways are cut with booleans
(``primitives.difference``), so the result is in canonical order whatever manifold3d did.
"""

from __future__ import annotations

import trimesh

from vilabot_warp.scene.meshes.primitives import box, concatenate, difference

#: Wall height and thickness, door opening size (m).
WALL_HEIGHT_M = 2.5
WALL_THICKNESS_M = 0.1
DOOR_HEIGHT_M = 2.1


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
