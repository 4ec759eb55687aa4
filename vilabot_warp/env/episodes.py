"""Writing an episode into the env's state: where the robot starts, and the skill's goal tables.

A plain reset writes both (``write_start`` then ``write_goal``). A composed episode writes the
start once and a new goal at every stage, so the robot's pose, joints, held object and the people
carry over from one skill to the next.
"""

from __future__ import annotations

import numpy as np
import torch

from vilabot_warp.conventions import wrap_angle
from vilabot_warp.env.humans import own_anchor, set_walk
from vilabot_warp.env.scene_index import SceneIndex
from vilabot_warp.env.state import EnvState, EpisodeState
from vilabot_warp.env.task import ANY_RECEPTACLE_CLASS, ANY_RECEPTACLE_ID, EpisodeSpec
from vilabot_warp.robot import arm
from vilabot_warp.robot.base import GridBatch


def _tensor(x, device, dtype=torch.float32) -> torch.Tensor:
    return torch.as_tensor(np.asarray(x), dtype=dtype, device=device)


def write_start(state: EnvState, episode: EpisodeState, i: int, scene: SceneIndex, spec: EpisodeSpec) -> None:
    """Env ``i`` starts a new episode at ``spec``'s pose and joints, holding nothing, with the
    episode's person at their spot (and on their walk, if any)."""
    s, dev = state, state.base_xy.device
    s.base_xy[i] = _tensor(spec.start_xy, dev)
    s.base_yaw[i] = float(wrap_angle(torch.tensor(spec.start_yaw)))
    s.start_xy[i] = s.base_xy[i]
    s.start_yaw[i] = s.base_yaw[i]
    pan, tilt, lift, ext = arm.clamp_joints(*(torch.tensor(float(v)) for v in
                                              (spec.head_pan, spec.head_tilt, spec.lift, spec.extension)))
    s.head_pan[i], s.head_tilt[i], s.lift[i], s.extension[i] = pan, tilt, lift, ext
    s.step[i] = 0
    s.clock[i] = 0
    s.collisions[i] = 0
    s.held[i] = 0
    s.gripper_closed[i] = False
    s.object_motion[i] = 0.0
    s.moved_object[i] = 0
    s.human_id[i] = spec.person
    home = _tensor(scene.center[spec.person, :2], dev) if spec.person else torch.zeros(2, device=dev)
    s.human_home_xy[i] = home
    s.human_xy[i] = home
    s.human_dyaw[i] = 0.0
    anchor = own_anchor(scene, spec.person) if spec.person else -1
    s.human_yaw[i] = float(scene.anchors[anchor, 2]) if anchor >= 0 else 0.0
    s.path_length[i] = 0.0
    set_walk(episode, i, spec.walk_path, 0)


def write_goal(episode: EpisodeState, i: int, spec: EpisodeSpec, channel_names: tuple[str, ...],
               class_ids: dict, embeddings: bool) -> None:
    """Env ``i``'s success tables, semantic channels and goal embedding from ``spec``."""
    ep, dev = episode, episode.vp_xy.device
    vp = np.asarray(spec.viewpoints, np.float32).reshape(-1, 2)
    face = np.asarray(spec.face, np.float32).reshape(-1, 2)[: len(vp)]
    if len(vp) > ep.vp_xy.shape[1]:
        ep.grow_viewpoints(len(vp))
    if len(face) < len(vp):
        face = np.concatenate([face, np.full((len(vp) - len(face), 2), np.nan, np.float32)])
    ep.vp_valid[i] = False
    ep.vp_xy[i, : len(vp)] = _tensor(vp, dev)
    ep.vp_face[i, : len(vp)] = _tensor(face, dev)
    ep.vp_valid[i, : len(vp)] = True
    ids = np.asarray(spec.instances, np.int64)
    if len(ids) > ep.goal_ids.shape[1]:
        ep.grow_goal_ids(len(ids))
    ep.goal_ids[i] = 0
    ep.goal_ids[i, : len(ids)] = _tensor(ids, dev, torch.long)
    ep.to_person[i] = bool(spec.to_person)
    for k, ch in enumerate(channel_names):
        name = spec.classes.get(ch)
        code = ANY_RECEPTACLE_ID if name == ANY_RECEPTACLE_CLASS else class_ids.get(name, -1)
        ep.channel_class[i, k] = code if name else -1
    ep.goal_embedding[i] = 0.0
    if embeddings and spec.embed_names:
        from vilabot_warp.text.embedding import category_embedding

        vec = np.concatenate([category_embedding(n) for n in spec.embed_names])
        ep.goal_embedding[i, : len(vec)] = _tensor(vec, dev)


def write_geodesic(state: EnvState, episode: EpisodeState, grids: GridBatch, i: int, scene: SceneIndex,
                   spec: EpisodeSpec, skill_name: str) -> None:
    """Env ``i``'s geodesic shaping map to ``spec.geo_goals`` and its distance from where it stands."""
    s, ep = state, episode
    ep.geo[i] = float("inf")
    if len(spec.geo_goals):
        g = scene.geodesic(spec.geo_goals, f"{skill_name}:{spec.geo_key}")
        ep.geo[i, : g.shape[0], : g.shape[1]] = _tensor(g, ep.geo.device)
    row, col, inside = grids.cell_of(s.scene[i: i + 1], s.base_xy[i: i + 1])
    d0 = ep.geo[i, row[0], col[0]] if bool(inside[0]) else torch.tensor(float("inf"))
    s.geo_prev[i] = d0
    s.geo_start[i] = d0
