"""The floor plan as triangles: tiled floors and ceilings, walls with doorways cut, door frames.

No random draws: the structure follows from the ``FloorPlan`` alone. Floors and ceilings are
tiled (``HomeConfig.floor_tile_m``) so a home has ~30k triangles, which is what the ray-casting
benchmarks measure.
"""

from __future__ import annotations

import numpy as np
import trimesh

from vilabot_warp.scene import meshes
from vilabot_warp.scene.catalog import ROOM_BY_NAME, class_color
from vilabot_warp.scene.generation.floor_plan import FloorPlan
from vilabot_warp.scene.generation.layout import HomeConfig, PlacedInstance, single_instance


def structure_instances(plan: FloorPlan, cfg: HomeConfig) -> list[PlacedInstance]:
    """Floors (one per room), walls, door frames, then ceilings, in stage order."""
    out = []
    for room in plan.rooms:
        color = ROOM_BY_NAME[room.kind].floor_color
        m = _tiled_quad(room.lo, room.hi, cfg.floor_tile_m, 0.0, True)
        out.append(single_instance(f"/World/structure/floor_{room.name}", "floor", m, color, {"room": room.name}))
    door_frames = []
    for k, (start, end) in enumerate(plan.walls):
        doors = _doors_on_wall(plan, start, end)
        m = meshes.wall(start, end, doors)
        out.append(single_instance(f"/World/structure/wall_{k:02d}", "wall", m, class_color("wall")))
        for centre, width in doors:
            door_frames.append(meshes.door_frame(start, end, centre, width))
    for k, m in enumerate(door_frames):
        out.append(single_instance(f"/World/structure/door_frame_{k:02d}", "door_frame", m,
                                   class_color("door_frame")))
    if cfg.ceilings:
        for room in plan.rooms:
            m = _tiled_quad(room.lo, room.hi, cfg.floor_tile_m * 2, meshes.WALL_HEIGHT_M, False)
            out.append(single_instance(f"/World/structure/ceiling_{room.name}", "ceiling", m,
                                       class_color("ceiling"), {"room": room.name}))
    return out


def _doors_on_wall(plan: FloorPlan, start, end) -> list[tuple[float, float]]:
    """Sorted (centre along the wall from its lower end, width) of the doorways in a wall."""
    horizontal = abs(start[1] - end[1]) < 1e-9
    base = min(start[0], end[0]) if horizontal else min(start[1], end[1])
    doors = []
    for d in plan.doors:
        if d.horizontal != horizontal:
            continue
        on_line = abs((d.center[1] - start[1]) if horizontal else (d.center[0] - start[0])) < 1e-6
        along = d.center[0] if horizontal else d.center[1]
        lo, hi = (min(start[0], end[0]), max(start[0], end[0])) if horizontal else \
            (min(start[1], end[1]), max(start[1], end[1]))
        if on_line and lo < along < hi:
            doors.append((along - base, d.width))
    return sorted(doors)


def _tiled_quad(lo, hi, tile: float, z: float, facing_up: bool) -> trimesh.Trimesh:
    """A rectangle split into ~``tile``-sized squares (shared vertices)."""
    nx = max(1, round((hi[0] - lo[0]) / tile))
    ny = max(1, round((hi[1] - lo[1]) / tile))
    xs = np.linspace(lo[0], hi[0], nx + 1)
    ys = np.linspace(lo[1], hi[1], ny + 1)
    gx, gy = np.meshgrid(xs, ys)
    v = np.column_stack([gx.ravel(), gy.ravel(), np.full(gx.size, z)])
    i, j = np.meshgrid(np.arange(ny), np.arange(nx), indexing="ij")
    a = (i * (nx + 1) + j).ravel()
    b, c, d = a + 1, a + nx + 2, a + nx + 1
    if facing_up:
        f = np.concatenate([np.stack([a, b, c], 1), np.stack([a, c, d], 1)])
    else:
        f = np.concatenate([np.stack([a, c, b], 1), np.stack([a, d, c], 1)])
    return trimesh.Trimesh(vertices=v, faces=f, process=False)
