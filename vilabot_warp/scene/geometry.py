"""SceneGeometry: the contract between a USD stage and everything downstream (numpy only).

All coordinates are world frame (``*_w``): Z-up, metres. See ``vilabot_warp.conventions``.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np


@dataclass(frozen=True)
class Instance:
    """One labelled thing in a home: a wall, a couch, an apple, a person.

    Attributes:
        id: instance id, >= 1 (0 is "no instance"); ``SceneGeometry.instances[id - 1]``.
        prim: the USD prim path that carries the label.
        class_name: the label in the chosen taxonomy.
        class_id: index of ``class_name`` in ``SceneGeometry.class_names``.
        aabb_min, aabb_max: (3,) float64 world bounding box, m.
        viewpoints_w: (K, 3) float32 rows (x m, y m, yaw rad): free robot base poses from which
            the robot can see and reach this receptacle; (0, 3) for non-receptacles.
        attributes: per-instance metadata from the stage's custom attributes (e.g.
            ``{"on_receptacle": "/World/.../counter_0", "activity": "cooking"}``), plain Python
            values only.
    """

    id: int
    prim: str
    class_name: str
    class_id: int
    aabb_min: np.ndarray
    aabb_max: np.ndarray
    viewpoints_w: np.ndarray = field(default_factory=lambda: np.zeros((0, 3), np.float32))
    attributes: dict = field(default_factory=dict)


@dataclass(frozen=True)
class SceneGeometry:
    """A whole home as triangles with per-face labels.

    Attributes:
        name: the scene's name (file stem).
        vertices_w: (V, 3) float32 world positions, m.
        triangles: (T, 3) int32 vertex indices, counter-clockwise seen from outside.
        face_class: (T,) int32 class id per triangle (index into ``class_names``; 1 = unlabeled).
        face_instance: (T,) int32 instance id per triangle (0 for unlabeled geometry).
        class_names: class id -> name; 0 is ``none``, 1 is ``unlabeled``.
        instances: instance id ``i`` is ``instances[i - 1]``.
        human_anchors_w: (P, 4) float32 rows (x m, y m, yaw rad, room index): spots a person can
            be at doing an activity (the people's own spots first, then alternatives they may
            walk to); empty when the stage has none.
        robot_start_region_w: (2, 2) float32 [[xmin, ymin], [xmax, ymax]] where robots start,
            or the floor's bounds when the stage says nothing.
        up_axis, meters_per_unit: what the source stage declared (the geometry is converted).
        attributes: stage-level metadata from the root prim's custom attributes (e.g.
            ``{"rooms": ["kitchen_0", ...], "room_bounds": [[xmin, ymin, xmax, ymax], ...]}``),
            plain Python values only; empty when the stage has none.
    """

    name: str
    vertices_w: np.ndarray
    triangles: np.ndarray
    face_class: np.ndarray
    face_instance: np.ndarray
    class_names: tuple[str, ...]
    instances: tuple[Instance, ...]
    human_anchors_w: np.ndarray = field(default_factory=lambda: np.zeros((0, 4), np.float32))
    robot_start_region_w: np.ndarray = field(default_factory=lambda: np.zeros((2, 2), np.float32))
    up_axis: str = "Z"
    meters_per_unit: float = 1.0
    attributes: dict = field(default_factory=dict)

    @property
    def num_triangles(self) -> int:
        return int(self.triangles.shape[0])

    @property
    def num_instances(self) -> int:
        return len(self.instances)

    def instance(self, instance_id: int) -> Instance:
        return self.instances[instance_id - 1]

    def instances_of_class(self, class_name: str) -> tuple[Instance, ...]:
        return tuple(i for i in self.instances if i.class_name == class_name)

    def bounds_w(self) -> tuple[np.ndarray, np.ndarray]:
        """(3,) min and max corner of all vertices, m."""
        return self.vertices_w.min(axis=0), self.vertices_w.max(axis=0)
