"""Geometry the skills' success tests share (facing, nearness, rings of goal points).

The task contract and its vocabulary (``SkillTask``, ``EpisodeSpec``, ``StageGoal``, ``Outcome``,
``NoEpisode``, the action and channel names) live in the leaf module ``vilabot_warp.env.task``;
they are re-exported here so a skill file needs one import.
"""

from __future__ import annotations

import numpy as np
import torch

from vilabot_warp.conventions import wrap_angle
from vilabot_warp.env.task import (  # noqa: F401 (re-exported for the skill files)
    ACTION_CODE,
    ACTIONS,
    CHANNELS,
    NAV_ACTIONS,
    EpisodeSpec,
    NoEpisode,
    Outcome,
    SkillTask,
    StageGoal,
)


def facing(base_xy: torch.Tensor, cam_yaw: torch.Tensor, points: torch.Tensor,
           half_fov_rad: float) -> torch.Tensor:
    """(N, K) bool: ``points`` (N, K, 2) lie within ``half_fov_rad`` of the camera heading (N,).

    NaN points count as faced (no facing requirement).
    """
    d = points - base_xy[:, None, :]
    bearing = torch.atan2(d[..., 1], d[..., 0])
    ok = wrap_angle(bearing - cam_yaw[:, None]).abs() <= half_fov_rad
    return ok | torch.isnan(points[..., 0])


def near_any(base_xy: torch.Tensor, points: torch.Tensor, valid: torch.Tensor, radius_m: float,
             face_ok: torch.Tensor | None = None) -> torch.Tensor:
    """(N,) bool: some valid point k of (N, K, 2) within ``radius_m`` (and faced, when given)."""
    d = torch.linalg.norm(points - base_xy[:, None, :], dim=-1)
    hit = valid & (d <= radius_m)
    if face_ok is not None:
        hit &= face_ok
    return hit.any(dim=1)


def far_start(scene, rng: np.random.Generator, geo: np.ndarray, min_distance_m: float) -> tuple[np.ndarray, float]:
    """A start pose (xy (2,), yaw) at least ``min_distance_m`` of geodesic distance from the goal of
    ``geo``; ``NoEpisode`` (the env draws again) when the start region offers none.

    ``SceneIndex.sample_start`` falls back to a nearer start after its tries; a navigation episode
    must not take it: a start within the success radius lets ``stop`` at step 0 succeed (it did in
    3 of 110 FindTar episodes on the test homes).
    """
    xy, yaw = scene.sample_start(rng, geo, min_distance_m=min_distance_m)
    if not scene.distance_at(geo, xy) >= min_distance_m:
        raise NoEpisode(f"no start {min_distance_m} m or more from the goal")
    return xy, yaw


def ring_points(center_xy: np.ndarray, radii=(0.6, 0.9), num: int = 16) -> np.ndarray:
    """(len(radii) * num, 2) points on circles around ``center_xy``, m."""
    a = np.linspace(0.0, 2 * np.pi, num, endpoint=False)
    rows = [center_xy[None, :] + r * np.stack([np.cos(a), np.sin(a)], axis=-1) for r in radii]
    return np.concatenate(rows).astype(np.float32)
