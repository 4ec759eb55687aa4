"""People: an articulated humanoid, one mesh per body part, in a local frame facing +x.

A person's local frame faces +x (not -y like furniture), so a person's yaw is the direction
they face (``conventions``: yaw counter-clockwise from +X).
"""

from __future__ import annotations

import numpy as np
import trimesh

from vilabot_warp.scene.meshes.primitives import box, cylinder, segment_cylinder, sphere

#: Distance from a standing-at-counter person's origin to the counter's front edge, m.
COUNTER_STAND_OFF_M = 0.3
#: Thigh length of a seated person, m (knee ahead of the hip).
THIGH_M = 0.45


def person_parts(posture: str, seat_height: float = 0.45) -> list[tuple[str, trimesh.Trimesh]]:
    """Body parts (name, mesh) of a person in ``posture``, local frame, facing +x.

    The origin is on the floor under the hips (standing: between the feet; sitting: under the
    seat point the hips rest on). Postures: "standing", "sitting" (hips at ``seat_height``),
    "standing_at_counter" (forearms reaching forward to a counter top ~0.9 m high).
    """
    if posture not in ("standing", "sitting", "standing_at_counter"):
        raise ValueError(f"unknown posture {posture!r}")
    sitting = posture == "sitting"
    hip_z = seat_height + 0.08 if sitting else 0.92
    torso_z0, torso_z1 = hip_z - 0.03, hip_z + 0.55
    shoulder_z = torso_z1 - 0.06
    parts: list[tuple[str, trimesh.Trimesh]] = [
        ("pelvis", cylinder(0.11, torso_z0, torso_z0 + 0.16, 14, radius_y=0.17)),
        ("torso", cylinder(0.11, torso_z0 + 0.16, torso_z1, 14, radius_y=0.185)),
        ("neck", segment_cylinder((0, 0, torso_z1), (0, 0, torso_z1 + 0.07), 0.045, 10)),
        ("head", sphere((0.1, 0.09, 0.12), (0.01, 0.0, torso_z1 + 0.18), 8, 14)),
    ]
    for side, sy in (("left", 1.0), ("right", -1.0)):
        hip = np.array([0.0, 0.1 * sy, hip_z])
        if sitting:
            knee = hip + [THIGH_M, 0.0, 0.0]
            ankle = np.array([THIGH_M + 0.03, 0.1 * sy, 0.09])
        else:
            knee = np.array([0.01, 0.1 * sy, 0.5])
            ankle = np.array([0.0, 0.1 * sy, 0.09])
        shoulder = np.array([0.0, 0.22 * sy, shoulder_z])
        if posture == "standing":
            elbow = shoulder + [0.02, 0.03 * sy, -0.29]
            wrist = elbow + [0.06, 0.0, -0.26]
        elif posture == "standing_at_counter":
            elbow = shoulder + [0.1, -0.01 * sy, -0.27]
            wrist = elbow + [0.26, -0.05 * sy, -0.04]
        else:
            elbow = shoulder + [0.06, 0.02 * sy, -0.28]
            wrist = elbow + [0.27, -0.06 * sy, -0.02]
        parts += [
            (f"{side}_upper_leg", segment_cylinder(hip, knee, 0.07)),
            (f"{side}_lower_leg", segment_cylinder(knee, ankle, 0.055)),
            (f"{side}_foot", box((ankle[0] - 0.05, ankle[1] - 0.045, 0.0), (ankle[0] + 0.19, ankle[1] + 0.045, 0.09))),
            (f"{side}_upper_arm", segment_cylinder(shoulder, elbow, 0.045)),
            (f"{side}_lower_arm", segment_cylinder(elbow, wrist, 0.04)),
            (f"{side}_hand", sphere((0.05, 0.03, 0.045), wrist + [0.03, 0.0, -0.01], 5, 8)),
        ]
    return parts
