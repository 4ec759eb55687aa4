"""Writing episodes into the env's state: where the robots start, and the skills' goal tables.

A plain reset writes both (``write_starts`` then ``write_goals``). A composed episode writes the
start once and a new goal at every stage, so the robot's pose, joints, held object and the people
carry over from one skill to the next.

Each writer takes a list of envs (``ids``, distinct) and one ``EpisodeSpec`` per env, gathers the
values in numpy and writes every field with one indexed torch write: a training batch resets a
quarter of its envs at some steps, and per-env torch writes (a few microseconds each, dozens per
env) were about half of such a step. The values written are the same as one env at a time.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import torch

from vilabot_warp.conventions import wrap_angle
from vilabot_warp.env.humans import own_anchor, set_walks
from vilabot_warp.env.scene_index import SceneIndex
from vilabot_warp.env.state import EnvState, EpisodeState
from vilabot_warp.env.task import ANY_RECEPTACLE_CLASS, ANY_RECEPTACLE_ID, EpisodeSpec
from vilabot_warp.robot import arm
from vilabot_warp.robot.base import GridBatch


def _tensor(x, device, dtype=torch.float32) -> torch.Tensor:
    return torch.as_tensor(np.asarray(x), dtype=dtype, device=device)


def write_starts(state: EnvState, episode: EpisodeState, ids: Sequence[int], scenes: Sequence[SceneIndex],
                 specs: Sequence[EpisodeSpec]) -> None:
    """Envs ``ids`` start new episodes at their ``specs``' poses and joints (``scenes[k]`` is the
    home of ``ids[k]``), holding nothing, with each episode's person at their spot (and on their
    walk, if any)."""
    s, dev = state, state.base_xy.device
    idx = torch.as_tensor(list(ids), dtype=torch.long, device=dev)
    xy = _tensor(np.stack([np.asarray(sp.start_xy) for sp in specs]), dev)
    # Wrapped per spec in the dtype torch gives that value (a Python float: float32), as a
    # single env's write always did, so that every start is the same to the last bit.
    yaw = torch.tensor([float(wrap_angle(torch.tensor(sp.start_yaw))) for sp in specs], device=dev)
    s.base_xy[idx], s.start_xy[idx] = xy, xy
    s.base_yaw[idx], s.start_yaw[idx] = yaw, yaw
    joints = torch.tensor([[float(sp.head_pan), float(sp.head_tilt), float(sp.lift), float(sp.extension)]
                           for sp in specs], device=dev)
    pan, tilt, lift, ext = arm.clamp_joints(*joints.unbind(dim=1))
    s.head_pan[idx], s.head_tilt[idx], s.lift[idx], s.extension[idx] = pan, tilt, lift, ext
    for counter in (s.step, s.clock, s.collisions, s.held, s.moved_object):
        counter[idx] = 0
    s.gripper_closed[idx] = False
    s.object_motion[idx] = 0.0
    s.path_length[idx] = 0.0
    home = np.zeros((len(specs), 2), np.float32)
    person_yaw = np.zeros(len(specs), np.float32)
    for k, (scene, sp) in enumerate(zip(scenes, specs)):
        if sp.person:
            home[k] = scene.center[sp.person, :2]
            anchor = own_anchor(scene, sp.person)
            person_yaw[k] = scene.anchors[anchor, 2] if anchor >= 0 else 0.0
    s.human_id[idx] = torch.tensor([int(sp.person) for sp in specs], dtype=torch.long, device=dev)
    s.human_home_xy[idx] = _tensor(home, dev)
    s.human_xy[idx] = _tensor(home, dev)
    s.human_yaw[idx] = _tensor(person_yaw, dev)
    s.human_dyaw[idx] = 0.0
    set_walks(episode, ids, [sp.walk_path for sp in specs], 0)


def write_goals(episode: EpisodeState, ids: Sequence[int], specs: Sequence[EpisodeSpec],
                channel_names: tuple[str, ...], class_ids: dict, embeddings: Sequence[bool]) -> None:
    """Envs ``ids``' success tables, semantic channels and goal embeddings from their ``specs``
    (``embeddings[k]``: whether env ``ids[k]``'s skill reads a goal embedding)."""
    from vilabot_warp.text.embedding import category_embedding  # late, as the env has always imported it

    ep, dev = episode, episode.vp_xy.device
    n = len(specs)
    vps = [np.asarray(sp.viewpoints, np.float32).reshape(-1, 2) for sp in specs]
    faces = [np.asarray(sp.face, np.float32).reshape(-1, 2)[: len(vp)] for sp, vp in zip(specs, vps)]
    instances = [np.asarray(sp.instances, np.int64) for sp in specs]
    if max(map(len, vps)) > ep.vp_xy.shape[1]:
        ep.grow_viewpoints(max(map(len, vps)))
    if max(map(len, instances)) > ep.goal_ids.shape[1]:
        ep.grow_goal_ids(max(map(len, instances)))
    idx = torch.as_tensor(list(ids), dtype=torch.long, device=dev)
    # The rows past a spec's own viewpoints keep what they held (they are marked invalid).
    vp_xy = ep.vp_xy[idx].cpu().numpy()
    vp_face = ep.vp_face[idx].cpu().numpy()
    vp_valid = np.zeros((n, ep.vp_valid.shape[1]), bool)
    goal_ids = np.zeros((n, ep.goal_ids.shape[1]), np.int64)
    channel_class = np.full((n, len(channel_names)), -1, np.int64)
    goal_embedding = np.zeros((n, ep.goal_embedding.shape[1]), np.float32)
    for k, sp in enumerate(specs):
        vp, face = vps[k], faces[k]
        vp_xy[k, : len(vp)] = vp
        vp_face[k, : len(vp)] = np.nan
        vp_face[k, : len(face)] = face
        vp_valid[k, : len(vp)] = True
        goal_ids[k, : len(instances[k])] = instances[k]
        for c, ch in enumerate(channel_names):
            name = sp.classes.get(ch)
            if name:
                channel_class[k, c] = ANY_RECEPTACLE_ID if name == ANY_RECEPTACLE_CLASS else class_ids.get(name, -1)
        if embeddings[k] and sp.embed_names:
            vec = np.concatenate([category_embedding(name) for name in sp.embed_names])
            goal_embedding[k, : len(vec)] = vec
    ep.vp_xy[idx] = _tensor(vp_xy, dev)
    ep.vp_face[idx] = _tensor(vp_face, dev)
    ep.vp_valid[idx] = _tensor(vp_valid, dev, torch.bool)
    ep.goal_ids[idx] = _tensor(goal_ids, dev, torch.long)
    ep.to_person[idx] = torch.tensor([bool(sp.to_person) for sp in specs], device=dev)
    ep.channel_class[idx] = _tensor(channel_class, dev, torch.long)
    ep.goal_embedding[idx] = _tensor(goal_embedding, dev)


def write_geodesics(state: EnvState, episode: EpisodeState, grids: GridBatch, ids: Sequence[int],
                    scenes: Sequence[SceneIndex], specs: Sequence[EpisodeSpec], skill_names: Sequence[str]) -> None:
    """Envs ``ids``' geodesic shaping maps to their ``specs``' ``geo_goals`` and their distances
    from where they stand (``skill_names[k]`` keys env ``ids[k]``'s map in its home's cache)."""
    s, ep = state, episode
    geo = np.full((len(specs), *ep.geo.shape[1:]), np.inf, np.float32)
    for k, (scene, sp, skill) in enumerate(zip(scenes, specs, skill_names)):
        if len(sp.geo_goals):
            g = scene.geodesic(sp.geo_goals, f"{skill}:{sp.geo_key}")
            geo[k, : g.shape[0], : g.shape[1]] = g
    idx = torch.as_tensor(list(ids), dtype=torch.long, device=ep.geo.device)
    geo = _tensor(geo, ep.geo.device)
    ep.geo[idx] = geo
    row, col, inside = grids.cell_of(s.scene[idx], s.base_xy[idx])
    d0 = geo[torch.arange(len(specs), device=geo.device), row, col]
    d0 = torch.where(inside, d0, torch.full_like(d0, float("inf")))
    s.geo_prev[idx] = d0
    s.geo_start[idx] = d0
