"""``box_home``: a small analytic home (one room, furniture, objects on it, a person).

For tests, smoke runs and benchmarks without generated homes: ``EnvConfig(scenes=("box_home",))``.
Built from ``vilabot_warp.sensors.box_scene`` boxes; viewpoints, ``on_receptacle`` and the
human anchors are set by hand the way the scene generator writes them, so every skill can draw
episodes here.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from vilabot_warp.sensors.box_scene import Box, box_scene, room_boxes

# Room 6 x 5 m. Receptacles: counter along the south wall, a table in the middle-west, a couch
# along the north wall. A person stands in the east.
BOXES = room_boxes((6.0, 5.0, 2.6)) + [
    Box("counter", (0.0, 0.0, 0.0), (1.8, 0.6, 0.9)),
    Box("dining_table", (1.0, 2.0, 0.0), (2.2, 2.8, 0.75)),
    Box("couch", (3.0, 4.2, 0.0), (5.0, 5.0, 0.85)),
    Box("apple", (0.6, 0.25, 0.9), (0.68, 0.33, 0.98)),
    Box("cup", (1.5, 2.3, 0.75), (1.59, 2.39, 0.85)),
    Box("book", (4.0, 4.4, 0.85), (4.16, 4.63, 0.88)),
    Box("person", (4.8, 1.8, 0.0), (5.25, 2.1, 1.75)),
]
PERSON_XY = np.array([5.025, 1.95])

VIEWPOINTS = {
    "counter": [(0.64, 0.95, -np.pi / 2), (1.2, 0.95, -np.pi / 2)],
    "dining_table": [(1.55, 1.7, np.pi / 2), (1.55, 3.1, -np.pi / 2), (0.8, 2.35, 0.0)],
    "couch": [(4.0, 3.9, np.pi / 2), (3.6, 3.9, np.pi / 2)],
}
ON = {"apple": "counter", "cup": "dining_table", "book": "couch"}


def box_home(name: str = "box_home"):
    scene = box_scene(BOXES, name=name)
    prim_of = {i.class_name: i.prim for i in scene.instances}
    instances = []
    for inst in scene.instances:
        if inst.class_name in VIEWPOINTS:
            inst = replace(inst, viewpoints_w=np.array(VIEWPOINTS[inst.class_name], np.float32))
        if inst.class_name in ON:
            inst = replace(inst, attributes={"on_receptacle": prim_of[ON[inst.class_name]]})
        if inst.class_name == "person":
            inst = replace(inst, attributes={"activity": "waiting", "posture": "standing", "room": "kitchen"})
        instances.append(inst)
    anchors = np.array([[5.025, 1.95, np.pi, 0], [3.0, 1.0, 0.0, 0]], np.float32)
    return replace(scene, instances=tuple(instances), human_anchors_w=anchors,
                   robot_start_region_w=np.array([[0.3, 0.3], [5.7, 4.7]], np.float32))
