"""PlaceObj: release the held object onto the target receptacle, or hold it out to the person.

Description:
    The robot starts at a viewpoint of a target receptacle (or near the person) holding the
    object. It lifts and extends the arm over the surface (or towards the person) and
    ``release`` ends the episode. Actions: release, move_forward, turn_left, turn_right,
    lift_up, lift_down, extend, retract, tilt_up, tilt_down. An arm motion that would put the
    gripper point inside furniture or the person is refused and counts a collision.
    Observations: depth, two semantic channels (``target_receptacle``, ``person``), pose relative
    to the start, joints, and the embedding of the target category name ("person" when
    delivering).

Randomizations:
    Receptacle or person (half each when the home has a person); the target category (uniform
    over receptacle categories whose top is reachable, <= 1.05 m) and instance; the start: a free
    cell within 0.05 m of a viewpoint of that instance heading at it (plus up to 15 deg), or a free
    cell 0.8, 0.9 or 1.0 m from the person's centre heading at them (plus up to 15 deg), where a
    successful FindPer leaves the robot (within 1 m, facing them); the held object (uniform).
    No nearer than 0.8 m on purpose: the retracted gripper point is 0.28 m ahead of the base, so
    from 0.6 m a ``release`` at step 0 was a hand-over (it succeeded in 39 of 64 hand-over
    episodes on the test homes); from 0.8 m it is at least 0.52 m from their centre, past
    HANDOVER_RADIUS_M, and the arm must be extended towards them.

Success:
    On ``release``, with no collision during the episode: onto a receptacle, the gripper point
    lies over the top of a receptacle of the target category (x, y inside its box) and from 0 to
    0.35 m above its top; to the person, the gripper point is within 0.5 m of the person's centre
    horizontally and 0.5..1.3 m above the floor. A placed object rests on the surface under the
    gripper; a delivered one is taken (out of view).
"""

from __future__ import annotations

import numpy as np
import torch

from vilabot_warp.robot import arm
from vilabot_warp.skills.base import EpisodeSpec, NoEpisode, Outcome, SkillTask, ring_points
from vilabot_warp.skills.find_tar import pick_target_category

MAX_ABOVE_TOP_M = 0.35
HANDOVER_RADIUS_M = 0.5
HANDOVER_Z_M = (0.5, 1.3)
#: A hand-over episode starts on these rings around the person's centre, m.
HANDOVER_START_RADII_M = (0.8, 0.9, 1.0)


class PlaceObj(SkillTask):
    name = "place_obj"
    action_names = ("release", "move_forward", "turn_left", "turn_right", "lift_up", "lift_down",
                    "extend", "retract", "tilt_up", "tilt_down")
    channels = ("target_receptacle", "person")
    embeddings = ("target_receptacle",)
    terminal_action = "release"

    def sample_episode(self, scene, rng):
        if len(scene.objects) == 0:
            raise NoEpisode(f"home {scene.scene.name!r} has no object to place")
        held = int(rng.choice(scene.objects))
        to_person = len(scene.people) > 0 and bool(rng.uniform() < 0.5)
        if to_person:
            pid = int(rng.choice(scene.people))
            target = scene.center[pid, :2]
            ring = ring_points(target, radii=HANDOVER_START_RADII_M)
            ring = ring[scene.is_free(ring)]
            if len(ring) == 0:
                raise NoEpisode("no free cell near the person")
            xy = ring[int(rng.integers(len(ring)))]
            d = target - xy
            yaw = float(np.arctan2(d[1], d[0]) + rng.uniform(-1, 1) * np.deg2rad(15.0))
            return EpisodeSpec(start_xy=xy, start_yaw=yaw, head_tilt=np.deg2rad(-20.0), lift=arm.STOW_LIFT_M,
                               held=held, person=pid, to_person=True,
                               classes={"person": "person"}, embed_names=("person",),
                               instances=np.array([pid], np.int64))
        category = pick_target_category(scene, rng, None, max_top_m=1.05)
        recs = [int(r) for r in scene.receptacles if scene.class_name(r) == category]
        rec = recs[int(rng.integers(len(recs)))]
        vps = scene.viewpoints(rec)
        for _ in range(32):
            vp = vps[int(rng.integers(len(vps)))]
            xy = (vp[:2] + rng.uniform(-0.05, 0.05, 2)).astype(np.float32)
            if scene.is_free(xy):
                break
        else:
            raise NoEpisode("no free viewpoint at the target receptacle")
        d = scene.center[rec, :2] - xy
        yaw = float(np.arctan2(d[1], d[0]) + rng.uniform(-1, 1) * np.deg2rad(15.0))
        people = {"person": "person"} if len(scene.people) else {}
        return EpisodeSpec(start_xy=xy, start_yaw=yaw, head_tilt=np.deg2rad(-30.0), lift=arm.STOW_LIFT_M,
                           held=held, person=int(scene.people[0]) if len(scene.people) else 0,
                           classes={"target_receptacle": category, **people}, embed_names=(category,),
                           instances=np.array(recs, np.int64))

    def stage_goal(self, scene, goal, robot_xy, person_xy):
        if goal.to_person:
            return EpisodeSpec(start_xy=robot_xy, start_yaw=0.0, person=goal.person, to_person=True,
                               classes={"person": "person"}, embed_names=("person",),
                               instances=np.array([goal.person], np.int64))
        recs = [int(r) for r in scene.receptacles if scene.class_name(r) == goal.target_receptacle]
        people = {"person": "person"} if goal.person else {}
        return EpisodeSpec(start_xy=robot_xy, start_yaw=0.0, person=goal.person,
                           classes={"target_receptacle": goal.target_receptacle, **people},
                           embed_names=(goal.target_receptacle,), instances=np.array(recs, np.int64))

    def evaluate(self, env, ended):
        if not ended.any():
            return Outcome.of(torch.zeros_like(ended))
        s = env.state
        g = arm.gripper_point_w(s.base_xy, s.base_yaw, s.lift, s.extension)
        box = env.inst_aabb[s.scene[:, None], env.goal_ids]  # (N, M, 2, 3)
        over = ((g[:, None, :2] >= box[:, :, 0, :2]) & (g[:, None, :2] <= box[:, :, 1, :2])).all(dim=-1)
        above = g[:, None, 2] - box[:, :, 1, 2]
        on_rec = (env.goal_ids > 0) & over & (above >= 0.0) & (above <= MAX_ABOVE_TOP_M)
        rec_ok = on_rec.any(dim=1)
        person_ok = (torch.linalg.norm(g[:, :2] - s.human_xy, dim=-1) <= HANDOVER_RADIUS_M) & \
                    (g[:, 2] >= HANDOVER_Z_M[0]) & (g[:, 2] <= HANDOVER_Z_M[1])
        ok = torch.where(env.to_person, person_ok, rec_ok) & (s.held > 0) & (s.collisions == 0)
        top = torch.where(on_rec, box[:, :, 1, 2], torch.full_like(above, float("inf"))).min(dim=1).values
        onto = torch.where(rec_ok & ~env.to_person, top, torch.full_like(top, float("nan")))
        # Released anywhere else, the object drops to the floor.
        onto = torch.where(~env.to_person & ~rec_ok, torch.zeros_like(onto), onto)
        return Outcome(success=ok, release=ended.clone(), release_z=onto)
