"""Camera poses the robot actually has, drawn per home: where the segmenter's images come from.

The skills start and stop in four kinds of place, and the mix below follows them:

- anywhere in free space, looking any way, head stowed (-30 deg) or tilted (-60..0 deg): the
  navigation skills (FindPer, FindObj, FindTar) explore like this;
- at a receptacle's viewpoint, facing it +- 20 deg, tilted down at its surface: where FindObj and
  FindTar stop and GazeAtObj, PickObj and PlaceObj start;
- 0.5-2 m from a pickable object, facing it +- 15 deg, tilted at it +- 10 deg: GazeAtObj's and
  PickObj's starts (``skills/pick_obj.py`` tilts at the object the same way);
- 1-3 m from a person, facing them: FindPer's end.

The camera's eye is over a free cell at ``CAMERA_HEIGHT_M``, as ``robot.arm`` places it.
"""

from __future__ import annotations

import numpy as np

from vilabot_warp.conventions import CAMERA_HEIGHT_M
from vilabot_warp.scene.catalog import OBJECT_BY_NAME, PERSON_CLASS, RECEPTACLE_BY_NAME
from vilabot_warp.sensors.types import CameraPoses

STOW_TILT_RAD = float(np.deg2rad(-30.0))
#: Share of each kind of view (free space, receptacle, object, person).
VIEW_MIX = (0.4, 0.25, 0.28, 0.07)


def _free_xy(grid, rng, n: int) -> np.ndarray:
    cells = np.argwhere(grid.free)
    pick = cells[rng.integers(len(cells), size=n)]
    return grid.cell_to_world(pick) + rng.uniform(-0.5, 0.5, (n, 2)) * grid.cell_m


def _facing(grid, rng, target_xy: np.ndarray, near: float, far: float, tries: int = 24):
    """A free base xy between ``near`` and ``far`` m of ``target_xy`` and the yaw facing it, or None."""
    for _ in range(tries):
        r, a = rng.uniform(near, far), rng.uniform(0, 2 * np.pi)
        xy = target_xy + r * np.array([np.cos(a), np.sin(a)])
        if grid.is_free_w(xy[None])[0]:
            d = target_xy - xy
            return xy, float(np.arctan2(d[1], d[0]))
    return None


def draw_views(scene, grid, scene_index: int, num_views: int, rng: np.random.Generator) -> CameraPoses:
    """``num_views`` camera poses in ``scene`` (free-space grid ``grid``), the mix of ``VIEW_MIX``."""
    receptacles = [i for i in scene.instances if i.class_name in RECEPTACLE_BY_NAME and len(i.viewpoints_w)]
    objects = [i for i in scene.instances if i.class_name in OBJECT_BY_NAME]
    people = [i for i in scene.instances if i.class_name == PERSON_CLASS]
    rows = []
    kinds = rng.choice(4, size=num_views, p=np.asarray(VIEW_MIX) / sum(VIEW_MIX))
    for kind in kinds:
        pose = None
        if kind == 1 and receptacles:
            inst = receptacles[int(rng.integers(len(receptacles)))]
            vp = inst.viewpoints_w[int(rng.integers(len(inst.viewpoints_w)))]
            pose = (vp[:2].astype(np.float64), float(vp[2]) + rng.uniform(-0.35, 0.35), rng.uniform(-0.9, -0.3))
        elif kind in (2, 3) and (objects if kind == 2 else people):
            pool = objects if kind == 2 else people
            inst = pool[int(rng.integers(len(pool)))]
            c = 0.5 * (inst.aabb_min + inst.aabb_max)
            got = _facing(grid, rng, c[:2], 0.5, 2.0) if kind == 2 else _facing(grid, rng, c[:2], 1.0, 3.0)
            if got is not None:
                xy, yaw = got
                tilt = np.arctan2(c[2] - CAMERA_HEIGHT_M, np.linalg.norm(c[:2] - xy))
                pose = (xy, yaw + rng.uniform(-0.26, 0.26), tilt + rng.uniform(-0.17, 0.17))
        if pose is None:  # free space (also the fallback when a home has none of the kind asked)
            tilt = STOW_TILT_RAD if rng.random() < 0.5 else rng.uniform(-1.05, 0.0)
            pose = (_free_xy(grid, rng, 1)[0], rng.uniform(-np.pi, np.pi), tilt)
        rows.append(pose)
    eye = np.array([[p[0][0], p[0][1], CAMERA_HEIGHT_M] for p in rows], np.float32).reshape(-1, 3)
    return CameraPoses(eye_w=eye, yaw=np.array([p[1] for p in rows], np.float32),
                       pitch=np.clip(np.array([p[2] for p in rows], np.float32), -1.5, 0.5),
                       scene_index=np.full(len(rows), scene_index, np.int32))
