"""Stage 5: pickable objects resting on receptacle surfaces.

Each receptacle nobody sits on gets a Poisson number of objects (``HomeConfig.objects_per_m2``
per m^2 of its usable surfaces, capped), chosen by ``catalog.ObjectSpec.found_on`` (the first
receptacle listed weighs most). An object lies inside a surface's top, at most
``HomeConfig.max_object_surface_m`` high, not overlapping another, below the board above, and
clear of people's hands.
"""

from __future__ import annotations

import numpy as np

from vilabot_warp.scene import meshes
from vilabot_warp.scene.catalog import OBJECTS
from vilabot_warp.scene.generation.floor_plan import FloorPlan
from vilabot_warp.scene.generation.furnishing import Item, MeshCache, furniture_prims
from vilabot_warp.scene.generation.layout import HomeConfig, PlacedInstance, Room, single_instance
from vilabot_warp.scene.generation.people import People
from vilabot_warp.scene.generation.rects import local_rect_to_world, overlap, rotate_xy

#: Tries to find room for one object before it is given up.
_TRIES = 12
#: Gaps (m) objects keep to each other on a surface and to a person's body.
_OBJECT_GAP_M, _PERSON_GAP_M = 0.02, 0.03
#: An object must fit below the board above with this margin (m).
_HEADROOM_M = 0.01


def place_objects(plan: FloorPlan, items, people: People, cfg: HomeConfig, rng: np.random.Generator,
                  cache: MeshCache) -> list[PlacedInstance]:
    """Objects on every receptacle that takes some and nobody sits on, in item order."""
    by_receptacle: dict[str, list] = {}
    for o in OBJECTS:
        for rank, r in enumerate(o.found_on):
            by_receptacle.setdefault(r, []).append((o, 1.0 / (rank + 1)))
    placer = _Placer(cfg, rng, cache, [p.full_rect for p in people.persons])
    occupied = people.occupied
    out = []
    for i, (it, prim) in enumerate(zip(items, furniture_prims(plan, items))):
        if not it.is_receptacle or i in occupied or it.spec.name not in by_receptacle:
            continue
        out += placer.objects_on(it, prim, plan.rooms[it.room], by_receptacle[it.spec.name])
    return out


class _Placer:
    """Puts objects on one receptacle after another; numbers them per room and kind as it goes."""

    def __init__(self, cfg: HomeConfig, rng: np.random.Generator, cache: MeshCache, person_rects: list):
        self.cfg, self.rng, self.cache, self.person_rects = cfg, rng, cache, person_rects
        self.counts: dict[tuple[int, str], int] = {}

    def objects_on(self, it: Item, prim: str, room: Room, options) -> list[PlacedInstance]:
        """The objects on receptacle ``it`` (``prim``), drawn from ``options`` [(spec, weight)]."""
        cfg, rng = self.cfg, self.rng
        surfs = [s for s in meshes.surfaces(it.spec) if s.z <= cfg.max_object_surface_m]
        if not surfs:
            return []
        areas = np.array([(s.hi[0] - s.lo[0]) * (s.hi[1] - s.lo[1]) for s in surfs])
        n = min(cfg.max_objects_per_receptacle, int(rng.poisson(cfg.objects_per_m2 * areas.sum())))
        weights = np.array([w for _, w in options])
        placed: list[tuple[int, tuple]] = []  # (surface index, local rectangle)
        out = []
        for _ in range(n):
            spec = options[int(rng.choice(len(options), p=weights / weights.sum()))][0]
            for _try in range(_TRIES):
                si = int(rng.choice(len(surfs), p=areas / areas.sum()))
                s = surfs[si]
                if spec.size[2] > s.clearance - _HEADROOM_M:
                    break
                yaw_l = float(rng.choice([0.0, np.pi / 2]))
                hw, hd = (spec.size[0] / 2, spec.size[1] / 2) if yaw_l == 0.0 else (spec.size[1] / 2, spec.size[0] / 2)
                if s.hi[0] - s.lo[0] < 2 * hw or s.hi[1] - s.lo[1] < 2 * hd:
                    continue
                lx = round(float(rng.uniform(s.lo[0] + hw, s.hi[0] - hw)), 3)
                ly = round(float(rng.uniform(s.lo[1] + hd, s.hi[1] - hd)), 3)
                local_rect = (lx - hw, ly - hd, lx + hw, ly + hd)
                if any(j == si and overlap(local_rect, r, gap=_OBJECT_GAP_M) for j, r in placed):
                    continue
                wx, wy = rotate_xy(lx, ly, it.yaw)
                world_rect = local_rect_to_world(local_rect[:2], local_rect[2:], it.x, it.y, it.yaw)
                if any(overlap(world_rect, r, gap=_PERSON_GAP_M) for r in self.person_rects):
                    continue  # clear of a person's hands over a counter or a table
                placed.append((si, local_rect))
                k = self.counts.get((it.room, spec.name), 0)
                self.counts[(it.room, spec.name)] = k + 1
                m = meshes.transformed(self.cache.object(spec), it.x + wx, it.y + wy, it.yaw + yaw_l, s.z)
                attrs = {"on_receptacle": prim, "room": room.name}
                out.append(single_instance(f"/World/rooms/{room.name}/{spec.name}_{k}", spec.name, m, spec.color,
                                           attrs))
                break
        return out
