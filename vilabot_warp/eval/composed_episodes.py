"""The composed tasks (V1.1, V1.2, V2.1, V2.2) and their seeded episodes in one home.

An episode fixes, from ``rng_for(seed, home, "composed", task, episode)``: the person and the
robot's start (as FindPer draws them: at least 1 m of geodesic from the person), a request from
the dataset's test split that this home can satisfy, and whether the person walks away after
asking (V2). The plan is the planner's answer to the request, given the home's object list O and
receptacle list R (the paper's tuple); what the plan names is what the skills then seek.

A request can be satisfied when one of the objects it accepts rests in this home on a receptacle
with viewpoints, within reach: its centre no farther than GazeAtObj's 0.8 m from a cell the base
can stand on (a toy in the middle of a bed is out of reach from every side: 52 of the 527 objects
of the test homes were, and GazeAtObj failed on each), and for V1 when its target receptacle is
here, has viewpoints and a top the lift reaches (a request to put something on a 1.8 m fridge top
cannot succeed).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from vilabot_warp.conventions import rng_for
from vilabot_warp.env.scene_index import SceneIndex
from vilabot_warp.errors import UserError

#: task -> (plan variant, told the start-receptacle category, the person may walk away).
TASKS: dict[str, tuple[str, bool, bool]] = {
    "V1.1": ("relocate", True, False),
    "V1.2": ("relocate", False, False),
    "V2.1": ("deliver", True, True),
    "V2.2": ("deliver", False, True),
}
#: The highest receptacle top PlaceObj can put something on, m (its episodes use the same).
MAX_TARGET_TOP_M = 1.05
#: Chance that the person walks to another spot after giving the request (V2).
WALK_PROB = 0.5


@dataclass(frozen=True)
class ComposedEpisode:
    """One episode of a composed task (numpy, world frame).

    Attributes:
        scene: the home's name; home: its index in the run's home list; episode: the number.
        task: "V1.1" ...; told: the start-receptacle category is given (V*.1).
        request_id: the dataset record's id; query: the request; query_type: its type;
        accepted: the object classes that satisfy it; target: the receptacle class (V1) or None (V2).
        person: the person's instance id; start_xy (2,) m, start_yaw rad: the robot's start.
        walks: the person sets off to another spot right after asking.
        objects, receptacles: the home's lists O and R given to the planner.
    """

    scene: str
    home: int
    episode: int
    task: str
    told: bool
    request_id: str
    query: str
    query_type: str
    accepted: tuple[str, ...]
    target: str | None
    person: int
    start_xy: tuple[float, float]
    start_yaw: float
    walks: bool
    objects: tuple[str, ...]
    receptacles: tuple[str, ...]

    @property
    def key(self) -> tuple[str, int, str]:
        return (self.scene, self.episode, self.task)


def home_vocabulary(scene: SceneIndex) -> tuple[tuple[str, ...], tuple[str, ...]]:
    """O and R: the classes of the objects on receptacles with viewpoints, and of those receptacles."""
    objects = sorted({scene.class_name(int(o)) for o in scene.objects})
    receptacles = sorted({scene.class_name(int(r)) for r in scene.receptacles})
    return tuple(objects), tuple(receptacles)


def reachable_objects(scene: SceneIndex) -> list[int]:
    """The instance ids of ``scene.objects`` whose centre lies within ``GAZE_DISTANCE_M`` (the
    GazeAtObj success test's reach) of the centre of a free cell of the home's grid."""
    from vilabot_warp.skills.gaze_at_obj import GAZE_DISTANCE_M

    reach = int(np.ceil(GAZE_DISTANCE_M / scene.cell_m)) + 1
    out = []
    for o in scene.objects:
        c = scene.center[int(o), :2]
        col, row = np.floor((c - scene.origin) / scene.cell_m).astype(int)
        r0, c0 = max(row - reach, 0), max(col - reach, 0)
        rows, cols = np.nonzero(scene.free[r0:row + reach + 1, c0:col + reach + 1])
        if len(rows) == 0:
            continue
        cells = scene.origin + (np.stack([cols + c0, rows + r0], axis=1) + 0.5) * scene.cell_m
        if float(np.linalg.norm(cells - c, axis=1).min()) <= GAZE_DISTANCE_M:
            out.append(int(o))
    return out


def reachable_targets(scene: SceneIndex) -> set[str]:
    """Receptacle classes with viewpoints and a top the lift reaches."""
    return {scene.class_name(int(r)) for r in scene.receptacles if scene.aabb[int(r), 1, 2] <= MAX_TARGET_TOP_M}


def satisfiable(record: dict, variant: str, objects: set[str], targets: set[str]) -> bool:
    """The request ``record`` can be carried out here (see the module docstring)."""
    if record.get("variant") != variant:
        return False
    accepted = set(record.get("objects") or [record.get("object")])
    if not accepted & objects:
        return False
    return variant != "relocate" or record.get("receptacle") in targets


def draw_episode(scene: SceneIndex, home: int, task: str, episode: int, records: list[dict],
                 seed: int = 0) -> ComposedEpisode:
    """Episode ``episode`` of ``task`` in ``scene``; ``UserError`` if the home cannot host the task."""
    from vilabot_warp.env.task import NoEpisode
    from vilabot_warp.skills.find_per import FindPer

    if task not in TASKS:
        raise UserError(f"unknown task {task!r}; choose one of {', '.join(TASKS)} or all")
    variant, told, may_walk = TASKS[task]
    objects, receptacles = home_vocabulary(scene)
    targets = reachable_targets(scene)
    in_reach = {scene.class_name(o) for o in reachable_objects(scene)}
    fits = [r for r in records if satisfiable(r, variant, in_reach, targets)]
    name = scene.scene.name
    if not fits:
        raise UserError(f"home {name!r} cannot host {task}: no test request it can satisfy")
    start = None
    for attempt in range(20):
        rng = rng_for(seed, name, "composed", task, int(episode), attempt)
        try:
            start = FindPer().sample_episode(scene, rng)
            break
        except NoEpisode as error:
            last = error
    if start is None:
        raise UserError(f"home {name!r} cannot host {task}: {last}")
    record = fits[int(rng.integers(len(fits)))]
    walks = bool(may_walk and rng.uniform() < WALK_PROB)
    accepted = tuple(sorted(set(record.get("objects") or [record["object"]]) & set(objects)))
    return ComposedEpisode(
        scene=name, home=home, episode=int(episode), task=task, told=told, request_id=str(record.get("id", "")),
        query=record["query"], query_type=str(record.get("type", "")), accepted=accepted,
        target=record.get("receptacle") if variant == "relocate" else None, person=int(start.person),
        start_xy=(float(start.start_xy[0]), float(start.start_xy[1])), start_yaw=float(start.start_yaw),
        walks=walks, objects=objects, receptacles=receptacles)


def told_receptacle(scene: SceneIndex, episode: ComposedEpisode, object_class: str, seed: int = 0) -> str | None:
    """V*.1: the start-receptacle category the robot is told for the planned object (the class of
    the receptacle under one of its instances, drawn from the episode's seed); None for V*.2."""
    if not episode.told:
        return None
    ids = [o for o in reachable_objects(scene) if scene.class_name(o) == object_class] or \
        [int(o) for o in scene.objects if scene.class_name(int(o)) == object_class]
    if not ids:
        return None
    rng = rng_for(seed, episode.scene, "composed", episode.task, episode.episode, "told", object_class)
    return scene.class_name(scene.object_on[ids[int(rng.integers(len(ids)))]])


def start_spec(episode: ComposedEpisode):
    """The first stage's (FindPer's) episode spec: the robot's start and the person."""
    from vilabot_warp.env.task import EpisodeSpec
    from vilabot_warp.robot.arm import STOW_LIFT_M, STOW_TILT_RAD

    return EpisodeSpec(start_xy=np.array(episode.start_xy, np.float32), start_yaw=episode.start_yaw,
                       head_tilt=STOW_TILT_RAD, lift=STOW_LIFT_M, person=episode.person)
