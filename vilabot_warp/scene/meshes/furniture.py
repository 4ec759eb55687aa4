"""Furniture (receptacles and non-receptacle furniture): one mesh per catalogue item, and the
surfaces objects may rest on.

Local frame, as for every recipe: footprint centred on the origin, floor at z = 0, width along
x, depth along y, the front (where you sit, open a shelf, stand at a counter) at -y.

``furniture_mesh`` picks a builder from data: a few items have a look of their own whatever
their catalogue shape (``_BUILDERS_BY_NAME``; all of them are "box" in the catalogue), the rest
are built by shape family (``_BUILDERS_BY_SHAPE``). Each builder returns its parts in drawing
order, and that order is the mesh's vertex order, so it is part of the committed homes' bytes.
The sizes a mesh and its surfaces share (a seat's back, a shelf board, the sink basin) are
small helpers here, so the two cannot drift apart.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import trimesh

from vilabot_warp.scene.catalog import ReceptacleSpec
from vilabot_warp.scene.meshes.primitives import (
    KNOB_SECTIONS,
    LEG_SECTIONS,
    box,
    concatenate,
    cylinder,
    difference,
    segment_cylinder,
    sphere,
)

#: Thickness of a shelf's boards (sides and shelves), m.
_SHELF_BOARD_M = 0.03
#: Thickness of a cabinet's top, m.
_CABINET_TOP_M = 0.03
#: Pillows on a bed keep this much of the mattress (from the headboard) for themselves, m.
_BED_PILLOW_ZONE_M = 0.5
#: Rows and columns of drawer or door fronts on the cabinets that have a fixed grid of them.
_FRONT_GRID = {"dresser": (3, 2), "nightstand": (2, 1), "tv_stand": (1, 3)}

Parts = list[trimesh.Trimesh]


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
# Sizes the meshes and the surfaces share


def _seat_back_depth(spec: ReceptacleSpec) -> float:
    """Depth of a seat's back (frame and, on upholstered seats, back cushions), m."""
    return 0.06 if spec.size[0] < 0.8 else 0.32


def _arm_width(spec: ReceptacleSpec) -> float:
    """Width of each arm of an upholstered seat, m; a chair (narrower than 0.8 m) has none."""
    return 0.0 if spec.size[0] < 0.8 else 0.15


def _sink_basin(spec: ReceptacleSpec) -> tuple[float, float]:
    """Width and depth of the sink's basin, m."""
    return 0.45, spec.size[1] - 0.25


# ---------------------------------------------------------------------------------------------
# Small parts


def _knob(x: float, y_front: float, z: float) -> trimesh.Trimesh:
    """A round knob sticking out of a front face at local y = ``y_front`` (towards -y)."""
    return segment_cylinder((x, y_front, z), (x, y_front - 0.025, z), 0.014, KNOB_SECTIONS)


def _fronts(w: float, y_front: float, z0: float, z1: float, rows: int, cols: int,
            knob_at: str = "centre") -> Parts:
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


# ---------------------------------------------------------------------------------------------
# Items with a look of their own


def _tv(spec: ReceptacleSpec) -> Parts:
    """A panel with a screen face at the front, on a post and an oval foot."""
    w, d, h = spec.size
    return [box((-w / 2, -0.03, 0.12), (w / 2, 0.03, h)),
            box((-w / 2 + 0.02, -0.035, 0.14), (w / 2 - 0.02, -0.03, h - 0.02)),
            segment_cylinder((0, 0, 0.02), (0, 0, 0.13), 0.025, KNOB_SECTIONS),
            cylinder(0.13, 0.0, 0.02, LEG_SECTIONS, radius_y=d / 2)]


def _toilet(spec: ReceptacleSpec) -> Parts:
    """An oval bowl and seat rim, a cistern at the back with its flush knob."""
    w, d, h = spec.size
    return [cylinder(w / 2 - 0.03, 0.0, 0.38, LEG_SECTIONS, center=(0.0, -0.08), radius_y=0.24),
            cylinder(w / 2, 0.38, 0.42, LEG_SECTIONS, center=(0.0, -0.08), radius_y=0.245),
            box((-w / 2, d / 2 - 0.2, 0.0), (w / 2, d / 2, h)),
            _knob(0.12, d / 2 - 0.2, h - 0.06)]


def _bathtub(spec: ReceptacleSpec) -> Parts:
    """A box hollowed out 7 cm in from its sides, a tap and spout at the back."""
    w, d, h = spec.size
    outer = box((-w / 2, -d / 2, 0.0), (w / 2, d / 2, h))
    tub = difference(outer, [box((-w / 2 + 0.07, -d / 2 + 0.07, 0.12), (w / 2 - 0.07, d / 2 - 0.07, h + 0.1))])
    tap = segment_cylinder((0, d / 2 - 0.035, h), (0, d / 2 - 0.035, h + 0.2), 0.015, KNOB_SECTIONS)
    spout = segment_cylinder((0, d / 2 - 0.035, h + 0.2), (0, d / 2 - 0.17, h + 0.2), 0.015, KNOB_SECTIONS)
    return [tub, tap, spout]


def _plant(spec: ReceptacleSpec) -> Parts:
    """A pot with a rim, a stem, and three blobs of foliage."""
    w, d, h = spec.size
    fz = 0.35 + (h - 0.35) / 2
    fr = (h - 0.35) / 2
    return [cylinder(w * 0.3, 0.0, 0.33, LEG_SECTIONS), cylinder(w * 0.33, 0.3, 0.35, LEG_SECTIONS),
            segment_cylinder((0, 0, 0.33), (0, 0, fz), 0.02, 6),
            sphere((w / 2, d / 2, fr * 0.8), (0.0, 0.0, fz + 0.1), 7, 12),
            sphere((w * 0.35, d * 0.35, fr * 0.5), (w * 0.15, -d * 0.1, fz - 0.2), 6, 10),
            sphere((w * 0.3, d * 0.3, fr * 0.45), (-w * 0.15, d * 0.1, fz - 0.25), 6, 10)]


# ---------------------------------------------------------------------------------------------
# Shape families


def _table(spec: ReceptacleSpec) -> Parts:
    """A top on an apron and four round legs."""
    w, d, h = spec.size
    top, leg = 0.04, 0.05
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


def _shelf(spec: ReceptacleSpec) -> Parts:
    """Two sides, a back, a plinth, and one board under each surface height."""
    w, d, h = spec.size
    t = _SHELF_BOARD_M
    parts = [box((-w / 2, -d / 2, 0.0), (-w / 2 + t, d / 2, h)), box((w / 2 - t, -d / 2, 0.0), (w / 2, d / 2, h)),
             box((-w / 2 + t, d / 2 - 0.02, 0.0), (w / 2 - t, d / 2, h)),
             box((-w / 2 + t, -d / 2, 0.0), (w / 2 - t, d / 2 - 0.02, 0.08))]
    for z in spec.surface_heights:
        parts.append(box((-w / 2 + t, -d / 2, z - t), (w / 2 - t, d / 2 - 0.02, z)))
    return parts


def _seat(spec: ReceptacleSpec) -> Parts:
    """A chair when the seat has no arms, else an upholstered seat (armchair, couch)."""
    return _chair(spec) if _arm_width(spec) == 0.0 else _upholstered_seat(spec)


def _chair(spec: ReceptacleSpec) -> Parts:
    """Round legs, a seat board, a back of posts and slats."""
    w, d, h = spec.size
    s = spec.surface_heights[0]
    back = _seat_back_depth(spec)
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
    return parts


def _upholstered_seat(spec: ReceptacleSpec) -> Parts:
    """A base, a back frame, two arms on short round feet, then seat and back cushions about
    0.6 m wide each."""
    w, d, h = spec.size
    s = spec.surface_heights[0]
    back, arm = _seat_back_depth(spec), _arm_width(spec)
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
    return parts


def _bed(spec: ReceptacleSpec) -> Parts:
    """A base, a mattress, a headboard at the back, two feet at the front, one or two pillows."""
    w, d, _h = spec.size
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
    return parts


def _sink(spec: ReceptacleSpec) -> Parts:
    """A cabinet with the basin cut into its top, a tap, two knobs, two doors below."""
    w, d, h = spec.size
    solid = box((-w / 2, -d / 2, 0.0), (w / 2, d / 2, h))
    bw, bd = _sink_basin(spec)
    body = difference(solid, [box((-bw / 2, -bd / 2, h - 0.18), (bw / 2, bd / 2, h + 0.1))])
    fy = d / 2 - 0.05
    return ([body, segment_cylinder((0, fy, h), (0, fy, h + 0.28), 0.016, KNOB_SECTIONS),
             segment_cylinder((0, fy, h + 0.28), (0, fy - 0.16, h + 0.28), 0.014, KNOB_SECTIONS),
             _knob(0.09, fy + 0.0, h + 0.05), _knob(-0.09, fy + 0.0, h + 0.05)]
            + _fronts(w, -d / 2, 0.1, h - 0.05, 1, 2, "edge"))


def _carcass(spec: ReceptacleSpec) -> tuple[Parts, float]:
    """A cabinet's body with a plinth recess and a top; returns the parts and the local y of its
    front face (where doors and drawers go)."""
    w, d, h = spec.size
    top_t = _CABINET_TOP_M
    parts = [box((-w / 2, -d / 2 + 0.05, 0.0), (w / 2, d / 2, 0.08)),
             box((-w / 2, -d / 2 + 0.012, 0.08), (w / 2, d / 2, h - top_t)),
             box((-w / 2, -d / 2, h - top_t), (w / 2, d / 2, h))]
    return parts, -d / 2 + 0.012


def _cabinet(spec: ReceptacleSpec) -> Parts:
    """The "box" family: a carcass, then fronts (a fixed grid of drawers or doors, or on a tall
    enough cupboard doors below and a row of drawers under the top) and knobs."""
    w, _d, h = spec.size
    top_t = _CABINET_TOP_M
    parts, yf = _carcass(spec)
    grid = _FRONT_GRID.get(spec.name)
    if grid is not None:
        parts += _fronts(w, yf, 0.08, h - top_t, *grid)
    elif h > 0.4:
        cols = max(1, round(w / 0.5))
        parts += _fronts(w, yf, 0.1, h - top_t - 0.16, 1, cols, "edge")
        parts += _fronts(w, yf, h - top_t - 0.15, h - top_t, 1, cols)
    return parts


def _fridge(spec: ReceptacleSpec) -> Parts:
    """A carcass with a freezer door and a fridge door, each with a bar handle."""
    w, _d, h = spec.size
    parts, yf = _carcass(spec)
    hx = w / 2 - 0.07  # the handles, near the doors' opening edge
    return parts + [box((-w / 2 + 0.01, yf - 0.02, 0.1), (w / 2 - 0.01, yf, 1.15)),
                    box((-w / 2 + 0.01, yf - 0.02, 1.17), (w / 2 - 0.01, yf, h - 0.04)),
                    segment_cylinder((hx, yf - 0.02, 0.75), (hx, yf - 0.02, 1.1), 0.013, KNOB_SECTIONS),
                    segment_cylinder((hx, yf - 0.02, 1.22), (hx, yf - 0.02, 1.45), 0.013, KNOB_SECTIONS)]


#: Items built by name before their shape is looked at.
_BUILDERS_BY_NAME: dict[str, Callable[[ReceptacleSpec], Parts]] = {
    "tv": _tv, "toilet": _toilet, "bathtub": _bathtub, "plant": _plant, "fridge": _fridge,
}
#: The rest, by catalogue shape; a shape not listed is built as a "box".
_BUILDERS_BY_SHAPE: dict[str, Callable[[ReceptacleSpec], Parts]] = {
    "table": _table, "shelf": _shelf, "seat": _seat, "bed": _bed, "sink": _sink, "box": _cabinet,
}


def furniture_mesh(spec: ReceptacleSpec) -> trimesh.Trimesh:
    """One mesh for a catalogue receptacle or furniture item, from its ``name`` or ``shape``."""
    build = _BUILDERS_BY_NAME.get(spec.name) or _BUILDERS_BY_SHAPE.get(spec.shape, _cabinet)
    return concatenate(build(spec))


# ---------------------------------------------------------------------------------------------
# Where things go on furniture


def tv_local_offset(stand: ReceptacleSpec, tv: ReceptacleSpec) -> tuple[float, float, float]:
    """Where a TV stands on a TV stand: local (x, y, z) of the TV's footprint centre."""
    return 0.0, stand.size[1] / 2 - tv.size[1] / 2 - 0.04, stand.surface_heights[0]


def surfaces(spec: ReceptacleSpec) -> list[Surface]:
    """The rectangles (local frame) objects may rest on, inset 2 cm from the edges."""
    w, d, _h = spec.size
    e = 0.02
    if spec.shape == "shelf":
        t = _SHELF_BOARD_M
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
