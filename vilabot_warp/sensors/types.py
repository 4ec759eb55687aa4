"""Sensor contracts: what a batch of cameras is asked, and what it returns (numpy, CPU).

A batch row ``b`` is one camera (one robot's head camera) in home ``scene_index[b]`` of the
scenes a caster was built with.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from vilabot_warp.conventions import (
    CAMERA_HFOV_DEG,
    POLICY_IMAGE_HEIGHT,
    POLICY_IMAGE_WIDTH,
)


@dataclass(frozen=True)
class CameraIntrinsics:
    """A pinhole camera.

    Attributes:
        width, height: image size, pixels (1..640 x 1..480).
        hfov_deg: horizontal field of view, degrees; the vertical one follows from the aspect.
        max_range_m: returns beyond this read depth 0, class 0 (no return).
    """

    width: int = POLICY_IMAGE_WIDTH
    height: int = POLICY_IMAGE_HEIGHT
    hfov_deg: float = CAMERA_HFOV_DEG
    max_range_m: float = 10.0


@dataclass(frozen=True)
class CameraPoses:
    """B camera poses, world frame.

    Attributes:
        eye_w: (B, 3) float32 optical centre, m.
        yaw: (B,) float32 rad about +Z, CCW from +X.
        pitch: (B,) float32 rad, positive looking up.
        scene_index: (B,) int32 which loaded home each camera is in.
    """

    eye_w: np.ndarray
    yaw: np.ndarray
    pitch: np.ndarray
    scene_index: np.ndarray

    @property
    def num_cameras(self) -> int:
        return int(self.eye_w.shape[0])


@dataclass(frozen=True)
class DynamicInstances:
    """Per camera, up to D instances drawn somewhere other than where the stage put them.

    People who walk and objects that were picked or placed differ per env, so they are not
    baked into the static mesh. A slot moves instance ``instance_id[b, d]`` (0 = empty slot)
    by a rigid motion about its original bounding-box centre c (x, y of the stage's aabb):
    p' = Rz(dyaw) (p - c) + c + (dx, dy, dz). The instance is no longer seen where it was.
    To take an instance out of view, move it far below the floor.

    Attributes:
        instance_id: (B, D) int32 instance ids, 0 = empty.
        motion: (B, D, 4) float32 rows (dx m, dy m, dz m, dyaw rad).
    """

    instance_id: np.ndarray
    motion: np.ndarray


@dataclass(frozen=True)
class SensorImages:
    """What B cameras saw.

    Attributes:
        depth: (B, H, W) float32 z-depth along the optical axis, m; 0 = no return.
        class_id: (B, H, W) int32 class ids (index into the scenes' shared ``class_names``); 0 = none.
        instance_id: (B, H, W) int32 instance ids of the camera's home; 0 = none / unlabeled.
        rgb: (B, H, W, 3) uint8 shaded colour (``sensors.shading``: materials, texture, light), or None when not asked.
    """

    depth: np.ndarray
    class_id: np.ndarray
    instance_id: np.ndarray
    rgb: np.ndarray | None = None
