"""GazeAtObj: the last adjustments before a grasp: get close and centre the object in view.

Description:
    The robot starts near a receptacle holding an object of the goal category and moves and
    tilts its head until the object is centred and within reach. Actions: stop, move_forward,
    turn_left, turn_right, tilt_up, tilt_down. Observations: depth, one semantic channel
    (``goal_object``), pose relative to the start, joints, and the goal category's embedding.

Randomizations:
    The goal object (uniform over the home's objects on receptacles with viewpoints); the start:
    a free cell within 0.3 m of a viewpoint of its receptacle, heading towards the object plus a
    uniform error of up to 45 deg; head tilt stowed (-30 deg).

Success:
    On ``stop``: the centre pixel (row H // 2, column W // 2) of the instance image belongs to
    an object of the goal category, and the base centre is within 0.8 m (horizontally) of that
    object's centre.
"""

from __future__ import annotations

import numpy as np
import torch

from vilabot_warp.robot.arm import STOW_LIFT_M, STOW_TILT_RAD
from vilabot_warp.skills.base import EpisodeSpec, NoEpisode, Outcome, SkillTask

GAZE_DISTANCE_M = 0.8


def start_near_object(scene, rng, oid: int, radius_m: float, yaw_error_rad: float):
    """A free pose within ``radius_m`` of a viewpoint of the object's receptacle, heading to it."""
    vps = scene.viewpoints(scene.object_on[oid])
    target = scene.center[oid, :2]
    for _ in range(32):
        vp = vps[int(rng.integers(len(vps)))]
        r, a = radius_m * np.sqrt(rng.uniform()), rng.uniform(-np.pi, np.pi)
        xy = (vp[:2] + r * np.array([np.cos(a), np.sin(a)])).astype(np.float32)
        if scene.is_free(xy):
            d = target - xy
            yaw = float(np.arctan2(d[1], d[0]) + rng.uniform(-yaw_error_rad, yaw_error_rad))
            return xy, yaw
    raise NoEpisode("no free start near the object's viewpoints")


def goal_instances(scene, category: str) -> np.ndarray:
    return np.array([o for o in scene.objects if scene.class_name(o) == category], np.int64)


class GazeAtObj(SkillTask):
    name = "gaze_at_obj"
    action_names = ("stop", "move_forward", "turn_left", "turn_right", "tilt_up", "tilt_down")
    channels = ("goal_object",)
    embeddings = ("goal_object",)
    terminal_action = "stop"

    def sample_episode(self, scene, rng):
        if len(scene.objects) == 0:
            raise NoEpisode(f"home {scene.scene.name!r} has no object on a receptacle with viewpoints")
        oid = int(rng.choice(scene.objects))
        category = scene.class_name(oid)
        xy, yaw = start_near_object(scene, rng, oid, 0.3, np.deg2rad(45.0))
        vps = scene.viewpoints(scene.object_on[oid])[:, :2]
        return EpisodeSpec(start_xy=xy, start_yaw=yaw, head_tilt=STOW_TILT_RAD, lift=STOW_LIFT_M,
                           classes={"goal_object": category}, embed_names=(category,),
                           instances=goal_instances(scene, category), geo_goals=vps, geo_key=str(oid))

    def stage_goal(self, scene, goal, robot_xy, person_xy):
        category = goal.object_category
        return EpisodeSpec(start_xy=robot_xy, start_yaw=0.0, person=goal.person,
                           classes={"goal_object": category}, embed_names=(category,),
                           instances=goal_instances(scene, category))

    def evaluate(self, env, ended):
        h, w = env.instance_image.shape[1:]
        centre = env.instance_image[:, h // 2, w // 2].long()
        is_goal = (centre[:, None] == env.goal_ids) & (env.goal_ids > 0)
        hit = is_goal.any(dim=1)
        c = env.inst_center[env.state.scene, centre]
        near = torch.linalg.norm(c[:, :2] - env.state.base_xy, dim=-1) <= GAZE_DISTANCE_M
        return Outcome.of(hit & near)
