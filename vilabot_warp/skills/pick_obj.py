"""PickObj: grasp the goal object; it attaches to the gripper (no grasp physics).

Description:
    The robot starts near a receptacle, beyond arm's reach of an object of the goal category and
    looking at it; it walks within reach and grasps. ``grasp`` ends the episode: the object
    attaches to the gripper if it is visible and within arm's reach, as the paper does it (the
    simulator does not simulate grasping). Actions: grasp, move_forward, turn_left, turn_right,
    tilt_up, tilt_down, lift_up, lift_down, extend, retract. Observations: depth, one semantic
    channel (``goal_object``), pose relative to the start, joints, and the goal category's
    embedding.

Randomizations:
    The goal object (uniform over objects the lift can reach); the start: a viewpoint of its
    receptacle (where a successful FindObj stops) 1.0 to 1.5 m from the object's centre, farther
    than ARM_REACH_M + 0.1 m from every object of the goal category, from which nothing but the
    receptacle stands between the robot and the object, and from which a straight line at the
    object is free up to 0.65 m of it (so walking at it gets within reach); uniform over those
    viewpoints (where a receptacle has none that far, as in box_home: a free cell that far out on
    a ray from a cell within reach); heading towards it plus up to 15 deg of error, head tilted
    at it plus up to 10 deg of error.
    Out of reach on purpose: from where a successful GazeAtObj leaves the robot (within 0.8 m,
    the previous start), ``grasp`` at step 0 succeeded in 94% of the episodes on the test homes,
    so the skill's own episodes tested nothing. (In the composed run PickObj still follows
    GazeAtObj and carries on from where it left the robot.)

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
from vilabot_warp.skills.base import EpisodeSpec, NoEpisode, Outcome, SkillTask, ring_points
from vilabot_warp.skills.gaze_at_obj import GazeAtObj, goal_instances

MIN_VISIBLE_PIXELS = 5
#: The start's distance from the goal object's centre, m (uniform).
START_DISTANCE_M = (1.0, 1.5)
#: The start is at least this much farther than ARM_REACH_M from every goal-category object, m.
START_OUT_OF_REACH_M = 0.1
#: The straight way in from the start must be free up to this far from the object's centre, m.
APPROACH_M = 0.65
#: Spacing of the free-space checks along the straight approach, m (under the grid's 0.05 m cells).
LINE_STEP_M = 0.04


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
        instances = goal_instances(scene, category)
        xy, yaw = start_out_of_reach(scene, rng, oid, instances, np.deg2rad(15.0))
        c = scene.center[oid]
        tilt = float(np.arctan2(c[2] - CAMERA_HEIGHT_M, np.linalg.norm(c[:2] - xy)) +
                     rng.uniform(-1, 1) * np.deg2rad(10.0))
        return EpisodeSpec(start_xy=xy, start_yaw=yaw, head_tilt=tilt, lift=STOW_LIFT_M,
                           classes={"goal_object": category}, embed_names=(category,),
                           instances=instances)

    def stage_goal(self, scene, goal, robot_xy, person_xy):
        return GazeAtObj().stage_goal(scene, goal, robot_xy, person_xy)

    def evaluate(self, env, ended):
        if not ended.any():  # the pixel count is the costly part: only when someone grasps
            return Outcome.of(torch.zeros_like(ended))
        ok, chosen = graspable(env)
        # The env attaches the nearest graspable object where the grasp was taken.
        return Outcome(success=ok, grasp=torch.where(ok, chosen, torch.zeros_like(chosen)))


def start_out_of_reach(scene, rng, oid: int, instances: np.ndarray, yaw_error_rad: float):
    """A free pose START_DISTANCE_M from the object's centre, out of reach of every ``instances``
    object, that sees the object and has a straight free way in to APPROACH_M of it; heading at
    the object (plus error). ``NoEpisode`` when there is none.

    The candidates are the receptacle's viewpoints at that distance (where FindObj stops), in
    random order; then, for a receptacle whose viewpoints are all nearer (a small home), points
    on rays out from the free cells 0.45 / 0.6 / 0.75 m around the object, at a uniform distance.
    """
    c = scene.center[oid, :2].astype(np.float64)
    rec = scene.object_on[oid]
    vps = scene.viewpoints(rec)[:, :2].astype(np.float64)
    vps = vps[rng.permutation(len(vps))]
    near = ring_points(c, radii=(0.45, 0.6, 0.75), num=24)
    near = near[scene.is_free(near)].astype(np.float64)
    near = near[rng.permutation(len(near))]
    out = near - c
    out /= np.linalg.norm(out, axis=1, keepdims=True)
    rays = c + rng.uniform(*START_DISTANCE_M, size=(len(near), 1)) * out
    cands = np.concatenate([vps, rays])
    dist = np.linalg.norm(cands - c, axis=1)
    others = scene.center[instances, :2] if len(instances) else c[None]
    nearest_other = np.linalg.norm(cands[:, None, :] - others[None], axis=-1).min(axis=1)
    ok = (dist >= START_DISTANCE_M[0] - 1e-6) & (dist <= START_DISTANCE_M[1] + 1e-6) & \
        (nearest_other > ARM_REACH_M + START_OUT_OF_REACH_M) & scene.is_free(cands)
    for k in np.flatnonzero(ok):
        xy, u = cands[k], (c - cands[k]) / dist[k]
        way_in = xy + np.arange(0.0, dist[k] - APPROACH_M, LINE_STEP_M)[:, None] * u
        if scene.is_free(way_in).all() and _sees(scene, xy, c, rec):
            yaw = float(np.arctan2(u[1], u[0]) + rng.uniform(-yaw_error_rad, yaw_error_rad))
            return xy.astype(np.float32), yaw
    raise NoEpisode("no free start out of reach that sees the object with a straight way in")


def _sees(scene, xy: np.ndarray, target: np.ndarray, rec: int) -> bool:
    """Nothing but the receptacle ``rec`` (its footprint, 5 cm wider) stands on the floor between
    ``xy`` and ``target`` (the grid's uninflated obstacles; a wall, a cabinet between them hide it)."""
    blocked = getattr(scene.grid, "blocked", None)
    if blocked is None:
        return True
    t = np.arange(0.0, 1.0, LINE_STEP_M / max(float(np.linalg.norm(target - xy)), 1e-6))
    pts = xy + t[:, None] * (target - xy)
    lo, hi = scene.aabb[rec, 0, :2] - 0.05, scene.aabb[rec, 1, :2] + 0.05
    on_rec = ((pts >= lo) & (pts <= hi)).all(axis=1)
    rc = np.floor((pts[:, ::-1] - scene.origin[::-1]) / scene.cell_m).astype(np.int64)
    h, w = blocked.shape
    rc = np.clip(rc, 0, [h - 1, w - 1])
    return not bool((np.asarray(blocked)[rc[:, 0], rc[:, 1]] & ~on_rec).any())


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
