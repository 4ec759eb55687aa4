"""What the classical controllers read from one observation, decoded once per ``act``.

``Observation.from_obs`` turns the env's TensorDict (``vilabot_warp.skills.base``: ``image``
(N, 1 + C, H, W) depth then the skill's binary channels, ``proprio`` (N, 10)) into numpy: depth,
the named channel masks, the proprio fields, the head camera's pose and, on first use, every
pixel's point in the start frame (the depth unprojected). ``ForwardMemory`` tells a forward step
that did not move; ``nearest_blob`` picks one instance out of a category's mask.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np
import torch
from scipy import ndimage

from vilabot_warp.conventions import CAMERA_HEIGHT_M
from vilabot_warp.sensors.types import CameraIntrinsics
from vilabot_warp.skills.classical.semantic_map import unproject


def read_proprio(proprio: torch.Tensor) -> dict[str, np.ndarray]:
    """Split the (N, 10) ``proprio`` group into named float64 / bool numpy arrays (``skills.base``)."""
    p = proprio.detach().cpu().numpy().astype(np.float64)
    return {
        "xy": p[:, 0:2],
        "yaw": np.arctan2(p[:, 2], p[:, 3]),
        "pan": p[:, 4],
        "tilt": p[:, 5],
        "lift": p[:, 6],
        "extension": p[:, 7],
        "gripper_closed": p[:, 8] > 0.5,
        "holding": p[:, 9] > 0.5,
    }


@dataclass(frozen=True, eq=False)
class Observation:
    """One batch's observation (N envs, H x W images), numpy. Frame: the episode-start base frame
    (x forward at the start, y left, z up from the floor), which the proprio pose is relative to.

    Attributes:
        depth: (N, H, W) float32 z-depth, m; 0 = no return.
        masks: channel name -> (N, H, W) bool, the channel's pixels.
        xy: (N, 2) float64 base centre, m.
        yaw: (N,) float64 base yaw, rad.
        pan, tilt: (N,) float64 head joints, rad.
        lift, extension: (N,) float64 arm joints, m.
        gripper_closed, holding: (N,) bool.
        intrinsics: the head camera's.
    """

    depth: np.ndarray
    masks: dict[str, np.ndarray]
    xy: np.ndarray
    yaw: np.ndarray
    pan: np.ndarray
    tilt: np.ndarray
    lift: np.ndarray
    extension: np.ndarray
    gripper_closed: np.ndarray
    holding: np.ndarray
    intrinsics: CameraIntrinsics

    @classmethod
    def from_obs(cls, obs, channels, intrinsics: CameraIntrinsics) -> Observation:
        """Decode the env's observation; ``channels`` names the image's channels after depth."""
        image = obs["image"].detach().cpu().numpy()
        masks = {c: image[:, 1 + k] > 0.5 for k, c in enumerate(channels)}
        return cls(depth=image[:, 0].astype(np.float32), masks=masks, intrinsics=intrinsics,
                   **read_proprio(obs["proprio"]))

    @property
    def num_envs(self) -> int:
        return int(self.depth.shape[0])

    @cached_property
    def valid(self) -> np.ndarray:
        """(N, H, W) bool, pixels with a depth return."""
        return self.depth > 0

    @cached_property
    def cam_yaw(self) -> np.ndarray:
        """(N,) float64 heading of the head camera (base yaw + pan), rad."""
        return self.yaw + self.pan

    @cached_property
    def camera(self) -> np.ndarray:
        """(N, 5) float32 head camera rows (x m, y m, height m, yaw rad, pitch rad), the form
        ``SemanticMap.update`` and ``unproject`` take."""
        n = self.num_envs
        return np.stack([self.xy[:, 0], self.xy[:, 1], np.full(n, CAMERA_HEIGHT_M), self.cam_yaw, self.tilt],
                        axis=1).astype(np.float32)

    @cached_property
    def points(self) -> np.ndarray:
        """(N, H, W, 3) float32 each pixel's point, m (NaN where no return): the depth unprojected."""
        return unproject(self.depth, self.camera, self.intrinsics)

    def stack(self, names) -> np.ndarray:
        """(N, len(names), H, W) bool, the masks of ``names`` in that order."""
        if not names:
            return np.zeros((self.num_envs, 0) + self.depth.shape[1:], bool)
        return np.stack([self.masks[c] for c in names], axis=1)


class ForwardMemory:
    """Per env, the last action taken and where the base stood then: did a forward step move?"""

    def __init__(self, num_envs: int, forward_action: int):
        self.forward_action = forward_action
        self.last_action = np.full(num_envs, -1, np.int64)
        self.last_xy = np.zeros((num_envs, 2))

    def reset(self, env_ids: np.ndarray) -> None:
        self.last_action[env_ids] = -1

    def stalled(self, xy: np.ndarray, min_move_m: float) -> np.ndarray:
        """(N,) bool: the last action was the forward step and the base moved less than ``min_move_m``."""
        moved = np.linalg.norm(xy - self.last_xy, axis=1)
        return (self.last_action == self.forward_action) & (moved < min_move_m)

    def record(self, actions: np.ndarray, xy: np.ndarray, envs=slice(None)) -> None:
        """Remember ``actions`` (N,) and ``xy`` (N, 2) for the envs ``envs`` (default all)."""
        self.last_action[envs] = actions[envs]
        self.last_xy[envs] = xy[envs]


def nearest_blob(mask: np.ndarray, points: np.ndarray, xy: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The connected blob of ``mask`` (H, W) whose points lie nearest ``xy`` horizontally
    (several instances of a category may show): its (H, W) bool mask and (P, 3) finite points
    (all False and (0, 3) when the mask is empty). ``points``: (H, W, 3) unprojected depth."""
    best = (np.zeros(mask.shape, bool), np.zeros((0, 3)))
    best_d = np.inf
    for blob, pts in blobs(mask, points):
        d = float(np.linalg.norm(pts[:, :2].mean(axis=0) - xy))
        if d < best_d:
            best, best_d = (blob, pts), d
    return best


def blobs(mask: np.ndarray, points: np.ndarray):
    """Each connected blob of ``mask`` (H, W) that has finite points: ((H, W) bool, (P, 3) points)."""
    labels, count = ndimage.label(mask)
    for k in range(1, count + 1):
        blob = labels == k
        pts = points[blob]
        pts = pts[np.isfinite(pts[:, 0])]
        if len(pts):
            yield blob, pts


def unique_rows(rows: np.ndarray, return_index: bool = False):
    """``np.unique(rows, axis=0[, return_index=True])`` of an (n, k) int64 array, the same rows in
    the same (lexicographic) order and the same first indices, through one int64 key per row where
    the columns' ranges fit in 62 bits (numpy's row-wise unique sorts a void view, ~10x slower: it
    was most of GazeAtObj's step)."""
    rows = np.asarray(rows, dtype=np.int64)
    if rows.ndim != 2 or len(rows) == 0:
        return np.unique(rows, axis=0, return_index=return_index)
    low = rows.min(axis=0)
    span = rows.max(axis=0) - low + 1
    if float(np.prod(span.astype(np.float64))) >= 2.0**62:
        return np.unique(rows, axis=0, return_index=return_index)
    key = np.zeros(len(rows), np.int64)
    for k in range(rows.shape[1]):  # mixed radix, first column most significant: lexicographic
        key = key * span[k] + (rows[:, k] - low[k])
    _, first = np.unique(key, return_index=True)
    return (rows[first], first) if return_index else rows[first]
