"""The homes a caster draws, split the way every backend needs them (numpy).

Each home's triangles fall in two parts: the static part (structure, furniture: what never
moves) and the movable part (people and catalogue objects: what a ``DynamicInstances`` slot may
move). Each movable instance also gets its own small mesh in a local frame about its bounding-box
centre ``c = (cx, cy, 0)``, so a slot can draw it anywhere with ``p' = Rz(dyaw) p_local + c + d``.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from vilabot_warp.errors import UserError
from vilabot_warp.scene.catalog import OBJECT_BY_NAME, PERSON_CLASS
from vilabot_warp.scene.geometry import SceneGeometry
from vilabot_warp.sensors.types import DynamicInstances


def is_movable_class(class_name: str) -> bool:
    """People and the catalogue's pickable objects move; structure and furniture do not."""
    return class_name == PERSON_CLASS or class_name in OBJECT_BY_NAME


@dataclass(frozen=True)
class TriangleSet:
    """Triangles with their labels.

    Attributes:
        vertices: (V, 3) float32 m.
        triangles: (T, 3) int32 vertex indices.
        face_class: (T,) int32 class id.
        face_instance: (T,) int32 instance id (0 = none).
    """

    vertices: np.ndarray
    triangles: np.ndarray
    face_class: np.ndarray
    face_instance: np.ndarray

    @property
    def num_triangles(self) -> int:
        return int(self.triangles.shape[0])

    def corners(self) -> np.ndarray:
        """(T, 3, 3) float32 triangle corners."""
        return self.vertices[self.triangles]


def _subset(scene: SceneGeometry, mask: np.ndarray, offset: np.ndarray | None = None) -> TriangleSet:
    tris = scene.triangles[mask]
    used, inverse = np.unique(tris.reshape(-1), return_inverse=True)
    vertices = scene.vertices_w[used].astype(np.float32)
    if offset is not None:
        vertices = vertices - offset.astype(np.float32)
    return TriangleSet(
        vertices=np.ascontiguousarray(vertices),
        triangles=np.ascontiguousarray(inverse.reshape(-1, 3).astype(np.int32)),
        face_class=np.ascontiguousarray(scene.face_class[mask].astype(np.int32)),
        face_instance=np.ascontiguousarray(scene.face_instance[mask].astype(np.int32)),
    )


@dataclass(frozen=True)
class MovableMesh:
    """One movable instance's own mesh, local frame about ``centre_w``.

    Attributes:
        scene_index, instance_id, class_id: which instance it is.
        centre_w: (3,) float32 (cx, cy, 0) of its stage bounding box, m.
        mesh: its triangles, vertices relative to ``centre_w``.
    """

    scene_index: int
    instance_id: int
    class_id: int
    centre_w: np.ndarray
    mesh: TriangleSet


@dataclass(frozen=True)
class SceneSet:
    """Homes split into static, movable-at-rest and per-instance meshes.

    Attributes:
        scenes: the homes, index = ``CameraPoses.scene_index``.
        class_names: the shared vocabulary (the longest of the homes' prefix-compatible ones).
        full: per home, all its triangles (the Taichi backend masks moved instances).
        static: per home, triangles that never move.
        movable: per home, movable instances' triangles where the stage put them.
        movable_meshes: every movable instance of every home.
        movable_lookup: per home, (num_instances + 1,) int32 instance id -> index into
            ``movable_meshes``, -1 when that instance cannot move.
    """

    scenes: tuple[SceneGeometry, ...]
    class_names: tuple[str, ...]
    full: tuple[TriangleSet, ...]
    static: tuple[TriangleSet, ...]
    movable: tuple[TriangleSet, ...]
    movable_meshes: tuple[MovableMesh, ...]
    movable_lookup: tuple[np.ndarray, ...]

    @property
    def num_scenes(self) -> int:
        return len(self.scenes)

    def resolve_dynamic(self, dynamic: DynamicInstances | None, scene_index: np.ndarray,
                        max_dynamic: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Per camera and slot: (B, D) int32 instance id, (B, D) int32 movable-mesh index
        (-1 = empty), (B, D, 4) float32 motion, padded to D = ``max_dynamic``; UserError on bad input."""
        b = scene_index.shape[0]
        ids = np.zeros((b, max_dynamic), np.int32)
        mesh = np.full((b, max_dynamic), -1, np.int32)
        motion = np.zeros((b, max_dynamic, 4), np.float32)
        if dynamic is None:
            return ids, mesh, motion
        given_ids = np.asarray(dynamic.instance_id)
        given_motion = np.asarray(dynamic.motion, dtype=np.float32)
        if given_ids.ndim != 2 or given_ids.shape[0] != b:
            raise UserError(f"dynamic instance_id must be (B={b}, D), got {given_ids.shape}")
        d = given_ids.shape[1]
        if d > max_dynamic:
            raise UserError(f"{d} dynamic slots per camera, the caster was built for max_dynamic={max_dynamic}")
        if given_motion.shape != (b, d, 4):
            raise UserError(f"dynamic motion must be (B, D, 4) = ({b}, {d}, 4), got {given_motion.shape}")
        if not np.isfinite(given_motion).all():
            raise UserError("dynamic motion has NaN or inf")
        ids[:, :d] = given_ids
        motion[:, :d] = given_motion
        for cam, slot in zip(*np.nonzero(ids)):
            lookup = self.movable_lookup[int(scene_index[cam])]
            iid = int(ids[cam, slot])
            if not (0 < iid < lookup.shape[0]) or lookup[iid] < 0:
                raise UserError(f"camera {cam}: instance {iid} of scene "
                                f"{self.scenes[int(scene_index[cam])].name!r} is not a movable instance "
                                "(people and catalogue objects move)")
            mesh[cam, slot] = lookup[iid]
        return ids, mesh, motion


def shared_class_names(scenes: Sequence[SceneGeometry]) -> tuple[str, ...]:
    """The longest class vocabulary, if each home's is a prefix of it; else UserError."""
    longest = max((tuple(s.class_names) for s in scenes), key=len)
    for s in scenes:
        names = tuple(s.class_names)
        if longest[: len(names)] != names:
            raise UserError(f"scene {s.name!r} has a class vocabulary that disagrees with the others; "
                            "load every home with the same class names")
    return longest


def build_scene_set(scenes: Sequence[SceneGeometry]) -> SceneSet:
    """Split the homes; UserError for no homes or a home with no triangles."""
    scenes = tuple(scenes)
    if not scenes:
        raise UserError("no scenes given to the ray caster")
    for s in scenes:
        if s.num_triangles == 0:
            raise UserError(f"scene {s.name!r} has no triangles")
        if s.vertices_w.shape[0] == 0 or not np.isfinite(s.vertices_w).all():
            raise UserError(f"scene {s.name!r} has no vertices or non-finite vertices")
    class_names = shared_class_names(scenes)
    full, static, movable, meshes, lookups = [], [], [], [], []
    for si, s in enumerate(scenes):
        movable_ids = [inst.id for inst in s.instances if is_movable_class(inst.class_name)]
        face_movable = np.isin(s.face_instance, np.asarray(movable_ids, np.int32)) if movable_ids else \
            np.zeros(s.num_triangles, bool)
        full.append(_subset(s, np.ones(s.num_triangles, bool)))
        static.append(_subset(s, ~face_movable))
        movable.append(_subset(s, face_movable))
        lookup = np.full(s.num_instances + 1, -1, np.int32)
        for iid in movable_ids:
            mask = s.face_instance == iid
            if not mask.any():
                continue
            inst = s.instance(iid)
            centre = np.array([0.5 * (inst.aabb_min[0] + inst.aabb_max[0]),
                               0.5 * (inst.aabb_min[1] + inst.aabb_max[1]), 0.0], np.float32)
            lookup[iid] = len(meshes)
            # The faces' class, not the instance table's, so a moved instance reads as it did at rest.
            meshes.append(MovableMesh(si, iid, int(s.face_class[mask][0]), centre, _subset(s, mask, centre)))
        lookups.append(lookup)
    return SceneSet(scenes, class_names, tuple(full), tuple(static), tuple(movable), tuple(meshes),
                    tuple(lookups))
