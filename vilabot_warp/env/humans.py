"""People: the humanoids of a home at their activity spots, and (V2) their scripted walks.

A person is an instance of class ``person`` in the stage, standing or sitting at one of the
home's human anchors. In V2 a person may walk to another anchor after giving the request: the walk
follows the free-space geodesic (steepest descent on the distance map to the destination) at
``speed_m_per_step`` metres per env step, and is planned once, at reset, as one row per step.
The env moves the person's mesh with ``DynamicInstances`` and treats the walking person as a
moving disc the base cannot enter (``walking_blockers``); ``update_humans`` advances every walk. (The static free-space grid still blocks the spot the person
started at: an accepted simplification.)
"""

from __future__ import annotations

import numpy as np
import torch

from vilabot_warp.conventions import wrap_angle
from vilabot_warp.env.scene_index import SceneIndex
from vilabot_warp.env.state import EnvState, EpisodeState

#: Radius of the disc a walking person blocks, m.
PERSON_RADIUS_M = 0.25

_NEIGHBOURS = np.array([[-1, -1], [-1, 0], [-1, 1], [0, -1], [0, 1], [1, -1], [1, 0], [1, 1]])


def own_anchor(scene: SceneIndex, person_id: int) -> int:
    """Index of the anchor nearest the person's stage position (-1 if the home has none)."""
    if len(scene.anchors) == 0:
        return -1
    d = np.linalg.norm(scene.anchors[:, :2] - scene.center[person_id, :2], axis=1)
    return int(np.argmin(d))


def plan_walk(scene: SceneIndex, person_id: int, rng: np.random.Generator,
              speed_m_per_step: float, max_steps: int = 2000) -> np.ndarray | None:
    """(L, 3) rows (x, y, yaw) of a walk from the person's spot to another anchor, one per step;
    None when the home has no other reachable anchor."""
    home = own_anchor(scene, person_id)
    others = [k for k in range(len(scene.anchors)) if k != home]
    if not others:
        return None
    target = scene.anchors[int(rng.choice(others))]
    geo = scene.geodesic(target[None, :2], key=f"anchor:{target[0]:.3f},{target[1]:.3f}")
    free_rc = np.argwhere(np.isfinite(geo))
    if len(free_rc) == 0:
        return None
    start_xy = scene.center[person_id, :2].astype(np.float64)
    cells_xy = scene.cell_center(free_rc.astype(np.float64))
    rc = free_rc[int(np.argmin(np.linalg.norm(cells_xy - start_xy, axis=1)))]
    points = [start_xy]
    h, w = geo.shape
    for _ in range(h * w):
        points.append(scene.cell_center(rc.astype(np.float64)))
        nb = rc + _NEIGHBOURS
        ok = (nb[:, 0] >= 0) & (nb[:, 0] < h) & (nb[:, 1] >= 0) & (nb[:, 1] < w)
        nb = nb[ok]
        vals = geo[nb[:, 0], nb[:, 1]]
        k = int(np.argmin(vals))
        if not vals[k] < geo[rc[0], rc[1]]:
            break
        rc = nb[k]
    points.append(target[:2].astype(np.float64))
    return resample_path(np.asarray(points), speed_m_per_step, float(target[2]), max_steps)


def resample_path(points: np.ndarray, spacing_m: float, final_yaw: float, max_steps: int) -> np.ndarray:
    """(L, 3) rows (x, y, yaw) every ``spacing_m`` along a polyline (P, 2); yaw along the motion,
    ``final_yaw`` at the end."""
    seg = np.linalg.norm(np.diff(points, axis=0), axis=1)
    s = np.concatenate([[0.0], np.cumsum(seg)])
    n = int(min(max_steps, max(1, np.ceil(s[-1] / spacing_m)))) + 1
    t = np.minimum(np.arange(n) * spacing_m, s[-1])
    xy = np.stack([np.interp(t, s, points[:, 0]), np.interp(t, s, points[:, 1])], axis=1)
    d = np.diff(xy, axis=0, append=xy[-1:])
    yaw = np.arctan2(d[:, 1], d[:, 0])
    yaw[-1] = final_yaw
    still = np.linalg.norm(d, axis=1) < 1e-9
    yaw[still] = final_yaw
    return np.concatenate([xy, yaw[:, None]], axis=1).astype(np.float32)


def set_walk(episode: EpisodeState, i: int, path, t0: int) -> None:
    """Env ``i``'s person follows ``path`` (L, 3) rows (x, y, yaw), one per step of the clock from ``t0``."""
    if path is None or len(path) < 2:
        episode.walk_len[i] = 0
        return
    path = torch.as_tensor(np.asarray(path), dtype=torch.float32, device=episode.walk.device)
    if path.shape[0] > episode.walk.shape[1]:
        episode.grow_walk(path.shape[0])
    episode.walk[i, : path.shape[0]] = path
    episode.walk[i, path.shape[0]:] = path[-1]
    episode.walk_len[i] = path.shape[0]
    episode.walk_t0[i] = t0


def set_walks(episode: EpisodeState, ids, paths, t0: int) -> None:
    """``set_walk`` for several envs: ``paths[k]`` (or None) for env ``ids[k]``. The envs whose
    person stays (most of them) are written at once."""
    staying = [i for i, path in zip(ids, paths) if path is None or len(path) < 2]
    if staying:
        episode.walk_len[torch.as_tensor(staying, dtype=torch.long, device=episode.walk_len.device)] = 0
    for i, path in zip(ids, paths):
        if path is not None and len(path) >= 2:
            set_walk(episode, i, path, t0)


def update_humans(state: EnvState, episode: EpisodeState) -> None:
    """Move each walking person to their walk's row for the current clock (the last row once done)."""
    walking = episode.walk_len > 1
    if not walking.any():
        return
    s = state
    k = torch.minimum((s.clock - episode.walk_t0).clamp_min(0), (episode.walk_len - 1).clamp_min(0))
    row = episode.walk.gather(1, k[:, None, None].expand(-1, 1, 3))[:, 0]
    s.human_xy[:] = torch.where(walking[:, None], row[:, :2], s.human_xy)
    s.human_dyaw[:] = torch.where(walking, wrap_angle(row[:, 2] - s.human_yaw), s.human_dyaw)


def walking_blockers(state: EnvState, episode: EpisodeState) -> torch.Tensor | None:
    """(N, 1, 2) the walking people as discs the base may not enter (NaN: none); None when nobody walks."""
    walking = episode.walk_len > 1
    if not walking.any():
        return None
    return torch.where(walking[:, None], state.human_xy, torch.full_like(state.human_xy, float("nan")))[:, None, :]
