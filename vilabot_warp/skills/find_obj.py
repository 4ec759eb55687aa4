"""FindObj: find an object of the goal category on a start receptacle and stop at a viewpoint.

Description:
    The robot explores until it finds an instance of the goal object category resting on a
    receptacle of the given start-receptacle category, and stops at one of that receptacle's
    viewpoints facing the object. Actions: stop, move_forward, turn_left, turn_right.
    Observations: depth, two semantic channels (``goal_object``: all instances of the goal
    category; ``start_receptacle``: all instances of the start-receptacle category), pose
    relative to the start, joints, and the text embeddings of the goal-object and the
    start-receptacle category names (384 each).

Randomizations:
    The goal object (uniform over the home's objects that rest on a receptacle with viewpoints);
    the start cell and heading as in FindPer.

Success:
    On ``stop``: the base centre is within 0.1 m of a viewpoint of a receptacle of the start
    category that holds an object of the goal category, and that object's centre is within half
    the camera hfov of the camera heading.
"""

from __future__ import annotations

import numpy as np

from vilabot_warp.env.task import ANY_RECEPTACLE_CLASS
from vilabot_warp.robot.arm import STOW_LIFT_M, STOW_TILT_RAD
from vilabot_warp.skills.base import (
    NAV_ACTIONS,
    EpisodeSpec,
    NoEpisode,
    Outcome,
    SkillTask,
    facing,
    far_start,
    near_any,
)

VIEWPOINT_RADIUS_M = 0.1


#: What the start-receptacle embedding names when the task does not tell the category (V1.2, V2.2).
ANY_RECEPTACLE = "receptacle"


def object_viewpoints(scene, category: str, receptacle_category: str | None):
    """(K, 2) viewpoints of receptacles of ``receptacle_category`` (any receptacle, if None)
    holding a ``category`` object, (K, 2) the centre of that object for each, and the object ids."""
    vps, faces, ids = [], [], []
    for oid in scene.objects:
        if scene.class_name(oid) != category:
            continue
        rec = scene.object_on[int(oid)]
        if receptacle_category is not None and scene.class_name(rec) != receptacle_category:
            continue
        v = scene.viewpoints(rec)[:, :2]
        vps.append(v)
        faces.append(np.repeat(scene.center[oid, None, :2], len(v), axis=0))
        ids.append(int(oid))
    if not vps:
        return np.zeros((0, 2), np.float32), np.zeros((0, 2), np.float32), np.zeros(0, np.int64)
    return (np.concatenate(vps).astype(np.float32), np.concatenate(faces).astype(np.float32),
            np.array(ids, np.int64))


class FindObj(SkillTask):
    name = "find_obj"
    action_names = NAV_ACTIONS
    channels = ("goal_object", "start_receptacle")
    embeddings = ("goal_object", "start_receptacle")
    terminal_action = "stop"
    navigates = True

    def sample_episode(self, scene, rng):
        if len(scene.objects) == 0:
            raise NoEpisode(f"home {scene.scene.name!r} has no object on a receptacle with viewpoints")
        oid = int(rng.choice(scene.objects))
        category = scene.class_name(oid)
        rec_cat = scene.class_name(scene.object_on[oid])
        vps, faces, ids = object_viewpoints(scene, category, rec_cat)
        geo = scene.geodesic(vps, f"{category}@{rec_cat}")
        xy, yaw = far_start(scene, rng, geo, min_distance_m=1.0)
        return EpisodeSpec(start_xy=xy, start_yaw=yaw, head_tilt=STOW_TILT_RAD, lift=STOW_LIFT_M,
                           classes={"goal_object": category, "start_receptacle": rec_cat},
                           embed_names=(category, rec_cat), viewpoints=vps, face=faces, instances=ids,
                           geo_goals=vps, geo_key=f"{category}@{rec_cat}")

    def stage_goal(self, scene, goal, robot_xy, person_xy):
        category, rec_cat = goal.object_category, goal.start_receptacle
        vps, faces, ids = object_viewpoints(scene, category, rec_cat)
        # Not told (V1.2, V2.2): every receptacle is a candidate start receptacle.
        classes = {"goal_object": category, "start_receptacle": rec_cat or ANY_RECEPTACLE_CLASS}
        return EpisodeSpec(start_xy=robot_xy, start_yaw=0.0, person=goal.person, classes=classes,
                           embed_names=(category, rec_cat or ANY_RECEPTACLE), viewpoints=vps, face=faces,
                           instances=ids, geo_goals=vps, geo_key=f"{category}@{rec_cat or '*'}")

    def evaluate(self, env, ended):
        s = env.state
        face_ok = facing(s.base_xy, env.camera_yaw(), env.vp_face, env.half_fov)
        return Outcome.of(near_any(s.base_xy, env.vp_xy, env.vp_valid, VIEWPOINT_RADIUS_M, face_ok))
