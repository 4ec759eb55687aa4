"""What the robots sense: one batched ray cast of every head camera, and the observation groups.

``render_batch`` places the cameras (eye over the base, yaw = base yaw + head pan, pitch = head
tilt) and the moving instances (the held or placed object, a walking person), and asks the world's
``RayCaster`` for depth, classes and instances in one call; with predicted segmentation it renders
RGB too (one light per episode, ``episode_lighting``) and replaces the classes by the segmenter's. ``observations`` turns that into the
``image`` / ``proprio`` / ``goal`` groups described in ``vilabot_warp.env.task``.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import torch
from tensordict import TensorDict

from vilabot_warp.conventions import seed_for, wrap_angle
from vilabot_warp.env.task import ANY_RECEPTACLE_ID
from vilabot_warp.errors import UserError
from vilabot_warp.perception.dataset import SENSOR_NOISE_STD
from vilabot_warp.perception.segmenter import segment
from vilabot_warp.robot import arm
from vilabot_warp.sensors.shading import Lighting, draw_lighting
from vilabot_warp.sensors.types import CameraPoses, DynamicInstances


def episode_lighting(env) -> Lighting:
    """Each env's light, drawn from (seed, home, episode number), and sensor noise drawn anew each
    step from (seed, home, episode number, clock): a rerun sees the same pictures on any batch."""
    names = [sc.scene.name for sc in env.scenes]
    scene, episode, clock = (t.cpu().tolist() for t in (env.state.scene, env.state.episode, env.state.clock))
    keys = [(env.seed, names[h], e) for h, e in zip(scene, episode)]
    light = draw_lighting(keys, noise_std=SENSOR_NOISE_STD)
    seeds = np.array([seed_for("noise", *k, c) & 0x7FFFFFFFFFFFFFFF for k, c in zip(keys, clock)], np.int64)
    return dataclasses.replace(light, noise_seed=seeds)


def render_batch(env, env_ids=None):
    """(images, depth (N, H, W) m, class ids (N, H, W) int32, instance ids (N, H, W) int32) of
    ``env``, or of the envs ``env_ids`` ((K,) long) only (N = K then)."""
    s = env.state
    eye = arm.camera_eye_w(s.base_xy)
    poses = CameraPoses(eye_w=eye.cpu().numpy().astype(np.float32),
                        yaw=env.camera_yaw().cpu().numpy().astype(np.float32),
                        pitch=s.head_tilt.cpu().numpy().astype(np.float32),
                        scene_index=s.scene.cpu().numpy().astype(np.int32))
    ids = torch.zeros(env.num_envs, 2, dtype=torch.long, device=env.device)
    motion = torch.zeros(env.num_envs, 2, 4, device=env.device)
    ids[:, 0] = s.moved_object
    motion[:, 0] = s.object_motion
    walking = env.episode.walk_len > 1
    ids[:, 1] = torch.where(walking, s.human_id, torch.zeros_like(s.human_id))
    motion[:, 1, :2] = s.human_xy - s.human_home_xy
    motion[:, 1, 3] = s.human_dyaw
    dyn = DynamicInstances(instance_id=ids.cpu().numpy().astype(np.int32),
                           motion=motion.cpu().numpy().astype(np.float32))
    if env_ids is not None:
        if env.cfg.segmentation == "pred":
            raise UserError("render_batch: a subset of the cameras is cast only with gt segmentation")
        rows = np.asarray(env_ids.cpu() if torch.is_tensor(env_ids) else env_ids, np.int64)
        poses = CameraPoses(eye_w=poses.eye_w[rows], yaw=poses.yaw[rows], pitch=poses.pitch[rows],
                            scene_index=poses.scene_index[rows])
        dyn = DynamicInstances(instance_id=dyn.instance_id[rows], motion=dyn.motion[rows])
    predicted = env.cfg.segmentation == "pred"
    images = env.world.caster.render(poses, dyn, rgb=predicted, lighting=episode_lighting(env) if predicted else None)
    depth = torch.from_numpy(images.depth).to(env.device)
    if predicted:
        # The classes each episode looks for (its channels' classes; -1 none): a segmenter
        # prompted with them may hold the goal to a bar of its own (``min_confidence_sought``).
        sought = env.episode.channel_class.cpu().numpy()
        cls = np.asarray(segment(env.segmenter, images.rgb, images.depth, poses.pitch,
                                 env.segmenter_vocabulary[poses.scene_index], sought))
        if cls.shape != images.depth.shape:
            raise UserError(f"segmenter returned shape {cls.shape}, expected {images.depth.shape}")
    else:
        cls = images.class_id
    # int32 as the caster returns them: no widening copy of every frame.
    class_image = torch.from_numpy(np.asarray(cls, np.int32)).to(env.device)
    instance_image = torch.from_numpy(np.asarray(images.instance_id, np.int32)).to(env.device)
    return images, depth, class_image, instance_image


def observations(env) -> TensorDict:
    """The observation groups of every env (see ``vilabot_warp.env.task``)."""
    s, ep = env.state, env.episode
    n = env.num_envs
    h, w = env.depth.shape[1:]
    image = torch.empty(n, 1 + len(env.channel_names), h, w, device=env.device)
    image[:, 0] = env.depth
    for k in range(len(env.channel_names)):
        code = ep.channel_class[:, k]
        image[:, 1 + k] = env.class_image == code[:, None, None]
        if (code == ANY_RECEPTACLE_ID).any():  # every receptacle class: the candidate start receptacles
            table = env.tables.receptacle_class
            any_rec = table[env.class_image.long().clamp(0, len(table) - 1)]
            image[:, 1 + k] = torch.where((code == ANY_RECEPTACLE_ID)[:, None, None], any_rec, image[:, 1 + k].bool())
    if "person" in env.channel_names:
        # "The person" is the episode's person (the one who asks), not anyone in view: a home
        # has up to three people and nothing else in the observation says which one to find.
        k = env.channel_names.index("person")
        if env.cfg.segmentation == "gt":
            image[:, 1 + k] *= env.instance_image == s.human_id[:, None, None]
        else:
            # Who asked is no part of segmentation, so pred is told it as gt is: predicted person
            # pixels that lie on another person are dropped. Every segmentation error stays (a
            # lamp the segmenter calls a person is one); without this, FindPer with pred walked
            # to whichever person it saw first (README, "Perception").
            true_class = torch.from_numpy(np.asarray(env.images.class_id, np.int32)).to(env.device)
            other_person = (true_class == ep.channel_class[:, k, None, None]) & \
                (env.instance_image != s.human_id[:, None, None])
            image[:, 1 + k] *= ~other_person
    d = s.base_xy - s.start_xy
    c, sn = torch.cos(s.start_yaw), torch.sin(s.start_yaw)
    dyaw = wrap_angle(s.base_yaw - s.start_yaw)
    proprio = torch.stack([c * d[:, 0] + sn * d[:, 1], -sn * d[:, 0] + c * d[:, 1],
                           torch.sin(dyaw), torch.cos(dyaw), s.head_pan, s.head_tilt, s.lift,
                           s.extension, s.gripper_closed.float(), (s.held > 0).float()], dim=-1)
    groups = {"image": image, "proprio": proprio}
    if ep.goal_embedding.shape[1]:
        groups["goal"] = ep.goal_embedding.clone()
    return TensorDict(groups, batch_size=[n], device=env.device)
