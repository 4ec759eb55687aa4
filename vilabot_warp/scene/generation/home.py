"""The orchestrator: one home from (name, seed), stage after stage, attempt after attempt.

Every random choice comes from ``conventions.rng_for(seed, name, attempt)``, and the stages draw
from it in a fixed order (floor plan and doors, furnishing, people, the people's clothes,
objects), so the same (name, seed) gives the same home, bit for bit, in any process. A stage
that cannot fit its part returns None; the attempt is thrown away and the next one (a fresh
Generator) is tried.
"""

from __future__ import annotations

import numpy as np

from vilabot_warp.conventions import rng_for
from vilabot_warp.scene.generation.floor_plan import plan_floor
from vilabot_warp.scene.generation.furnishing import MeshCache, furnish, furniture_instances
from vilabot_warp.scene.generation.layout import HomeConfig, HomeLayout, PlacedInstance
from vilabot_warp.scene.generation.objects import place_objects
from vilabot_warp.scene.generation.people import people_instances, place_people
from vilabot_warp.scene.generation.reachability import survey
from vilabot_warp.scene.generation.structure import structure_instances
from vilabot_warp.scene.geometry import SceneGeometry


# HomeConfig is frozen, so one default instance shared by every call is safe (ruff's B008 sees
# that only for dataclasses defined in the same module).
def generate_home(name: str, seed: int, config: HomeConfig = HomeConfig()) -> SceneGeometry:  # noqa: B008
    """The home ``name`` for ``seed`` as SceneGeometry (what loading its written USD gives)."""
    return generate_layout(name, seed, config).scene_geometry()


def generate_layout(name: str, seed: int, config: HomeConfig = HomeConfig()) -> HomeLayout:  # noqa: B008
    """The home ``name`` for ``seed`` with everything the USD writer needs."""
    for attempt in range(config.max_attempts):
        layout = build_attempt(name, seed, config, rng_for(seed, name, attempt))
        if layout is not None:
            return layout
    raise RuntimeError(f"could not generate home {name!r} (seed {seed}) in {config.max_attempts} attempts")


def build_attempt(name: str, seed: int, cfg: HomeConfig, rng: np.random.Generator) -> HomeLayout | None:
    """One try at the home, or None when a stage does not fit."""
    plan = plan_floor(cfg, rng)
    if plan is None:
        return None
    cache = MeshCache()
    furnished = furnish(plan, cfg, rng, cache)
    if furnished is None:
        return None
    people = place_people(plan, furnished, cfg, rng)
    if people is None:
        return None
    structure = structure_instances(plan, cfg)
    persons = people_instances(plan, people.persons, rng)
    items = furnished.items
    # Everything the robot must get round, as triangles, for the free-space grids.
    obstacles = HomeLayout(name, seed, plan.rooms, plan.doors,
                           tuple(structure + furniture_instances(plan, items, cache) + persons), (),
                           np.zeros((2, 2), np.float32), 0, cfg).scene_geometry()
    found = survey(obstacles, plan.rooms, items, people, cfg)
    if found is None:
        return None
    furniture = furniture_instances(plan, items, cache, found.viewpoints)
    objects = place_objects(plan, items, people, cfg, rng, cache)
    # Stage order: structure, then each room's furniture and objects, then people.
    by_room: dict[str, list[PlacedInstance]] = {}
    for inst in furniture + objects:
        by_room.setdefault(inst.attributes["room"], []).append(inst)
    rooms_part = [inst for room in plan.rooms for inst in by_room.get(room.name, [])]
    anchors = tuple(p.spot for p in people.persons) + found.alternatives
    return HomeLayout(name, seed, plan.rooms, plan.doors, tuple(structure + rooms_part + persons), anchors,
                      found.start_region, len(people.persons), cfg)
