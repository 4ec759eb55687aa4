"""PickObj: grasp the goal object; it attaches to the gripper (no grasp physics).

Description:
    The robot starts at a receptacle's viewpoint looking at an object of the goal category.
    ``grasp`` ends the episode: the object attaches to the gripper if it is visible and within
    arm's reach, as the paper does it (the simulator does not simulate grasping). Actions:
    grasp, move_forward, turn_left, turn_right, tilt_up, tilt_down, lift_up, lift_down, extend,
    retract. Observations: depth, one semantic channel (``goal_object``), pose relative to the
    start, joints, and the goal category's embedding.

Randomizations:
    The goal object (uniform over objects the lift can reach); the start (where a successful GazeAtObj leaves the robot): a free cell 0.45,
    0.6 or 0.75 m from the object's centre, heading towards it plus up to 15 deg of error, head
    tilted at it plus up to 10 deg of error.

Success:
    On ``grasp``: an object of the goal category covers at least MIN_VISIBLE_PIXELS pixels of the
    instance image, its centre is within ARM_REACH_M (0.8 m) of the base centre horizontally
    and no higher than the lift's top plus 0.1 m. The nearest such object attaches.
"""

from __future__ import annotations

import numpy as np
import torch

from vilabot_warp.conventions import CAMERA_HEIGHT_M
from vilabot_warp.robot.arm import ARM_REACH_M, LIFT_MAX_M, STOW_LIFT_M
from vilabot_warp.skills.base import EpisodeSpec, NoEpisode, Outcome, SkillTask
from vilabot_warp.skills.gaze_at_obj import GazeAtObj, goal_instances, start_facing_object

MIN_VISIBLE_PIXELS = 5


class PickObj(SkillTask):
    name = "pick_obj"
    action_names = ("grasp", "move_forward", "turn_left", "turn_right", "tilt_up", "tilt_down",
                    "lift_up", "lift_down", "extend", "retract")
    channels = ("goal_object",)
    embeddings = ("goal_object",)
    terminal_action = "grasp"

    def sample_episode(self, scene, rng):
        if len(scene.objects) == 0:
            raise NoEpisode(f"home {scene.scene.name!r} has no object on a receptacle with viewpoints")
        oid = int(rng.choice(scene.objects))
        if scene.center[oid, 2] > LIFT_MAX_M + 0.1:
            raise NoEpisode("the drawn object is above the lift's reach")  # the env draws again
        category = scene.class_name(oid)
        xy, yaw = start_facing_object(scene, rng, oid, (0.45, 0.6, 0.75), np.deg2rad(15.0))
        c = scene.center[oid]
        tilt = float(np.arctan2(c[2] - CAMERA_HEIGHT_M, np.linalg.norm(c[:2] - xy)) +
                     rng.uniform(-1, 1) * np.deg2rad(10.0))
        return EpisodeSpec(start_xy=xy, start_yaw=yaw, head_tilt=tilt, lift=STOW_LIFT_M,
                           classes={"goal_object": category}, embed_names=(category,),
                           instances=goal_instances(scene, category))

    def stage_goal(self, scene, goal, robot_xy, person_xy):
        return GazeAtObj().stage_goal(scene, goal, robot_xy, person_xy)

    def evaluate(self, env, ended):
        if not ended.any():  # the pixel count is the costly part: only when someone grasps
            return Outcome.of(torch.zeros_like(ended))
        ok, chosen = graspable(env)
        # The env attaches the nearest graspable object where the grasp was taken.
        return Outcome(success=ok, grasp=torch.where(ok, chosen, torch.zeros_like(chosen)))


def graspable(env) -> tuple[torch.Tensor, torch.Tensor]:
    """(N,) bool some goal object is graspable now, and (N,) the nearest graspable one's id."""
    s = env.state
    ids = env.goal_ids  # (N, M)
    inst = env.instance_image.flatten(1)  # (N, P)
    pixels = (inst[:, None, :] == ids[:, :, None]).sum(dim=-1)  # (N, M)
    c = env.inst_center[s.scene[:, None], ids]  # (N, M, 3)
    dist = torch.linalg.norm(c[..., :2] - s.base_xy[:, None, :], dim=-1)
    ok = (ids > 0) & (pixels >= MIN_VISIBLE_PIXELS) & (dist <= ARM_REACH_M) & (c[..., 2] <= LIFT_MAX_M + 0.1)
    dist = torch.where(ok, dist, torch.full_like(dist, float("inf")))
    k = dist.argmin(dim=1)
    return ok.any(dim=1), ids.gather(1, k[:, None])[:, 0]
