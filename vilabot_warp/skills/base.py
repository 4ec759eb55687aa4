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


def ring_points(center_xy: np.ndarray, radii=(0.6, 0.9), num: int = 16) -> np.ndarray:
    """(len(radii) * num, 2) points on circles around ``center_xy``, m."""
    a = np.linspace(0.0, 2 * np.pi, num, endpoint=False)
    rows = [center_xy[None, :] + r * np.stack([np.cos(a), np.sin(a)], axis=-1) for r in radii]
    return np.concatenate(rows).astype(np.float32)
