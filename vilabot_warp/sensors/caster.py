"""RayCaster: a batch of pinhole cameras in several homes, cast in one call.

The camera model is in ``vilabot_warp.sensors.camera``. ``render`` returns fresh numpy arrays
each call (copies: they stay valid after the next call).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from vilabot_warp.errors import UserError
from vilabot_warp.scene.geometry import SceneGeometry
from vilabot_warp.sensors.camera import pixel_rays_c, validate_intrinsics, validate_poses
from vilabot_warp.sensors.scene_set import build_scene_set
from vilabot_warp.sensors.shading import Lighting, Shader
from vilabot_warp.sensors.types import CameraIntrinsics, CameraPoses, DynamicInstances, SensorImages

BACKENDS = ("auto", "warp", "taichi")
#: Most DynamicInstances slots per camera (the Taichi kernel's fixed-size slot mask).
MAX_DYNAMIC = 16


class RayCaster:
    """Depth, class, instance (and optionally RGB) images for B cameras.

    Args:
        scenes: the homes; ``CameraPoses.scene_index`` indexes them. Their ``class_names`` must be
            prefix-compatible (one vocabulary); ``class_names`` is the longest.
        intrinsics: the one camera model of the batch.
        backend: "warp", "taichi" or "auto" (the faster on this device: Taichi's BVH on the CPU,
            Warp on CUDA).
        device: "cpu" or "cuda" / "cuda:N".
        max_dynamic: slots per camera a ``DynamicInstances`` may fill.
    """

    def __init__(self, scenes: Sequence[SceneGeometry], intrinsics: CameraIntrinsics,
                 backend: str = "auto", device: str = "cpu", max_dynamic: int = 4):
        if backend not in BACKENDS:
            raise UserError(f"unknown ray-cast backend {backend!r}; choose one of {', '.join(BACKENDS)}")
        if not (isinstance(max_dynamic, (int, np.integer)) and 0 <= max_dynamic <= MAX_DYNAMIC):
            raise UserError(f"max_dynamic must be an integer in 0..{MAX_DYNAMIC}, got {max_dynamic!r}")
        validate_intrinsics(intrinsics)
        if not (device == "cpu" or device.startswith("cuda")):
            raise UserError(f"unknown device {device!r}; use cpu or cuda")
        self.intrinsics = intrinsics
        self.device = device
        self.max_dynamic = int(max_dynamic)
        self.scene_set = build_scene_set(scenes)
        if backend == "auto":
            backend = "taichi" if device == "cpu" else "warp"
        self.backend = backend
        rays_c = pixel_rays_c(intrinsics)
        if backend == "warp":
            from vilabot_warp.sensors.warp_backend import WarpBackend
            self._impl = WarpBackend(self.scene_set, rays_c, intrinsics.max_range_m, device)
        else:
            from vilabot_warp.sensors.taichi_backend import TaichiBackend
            self._impl = TaichiBackend(self.scene_set, rays_c, intrinsics.max_range_m, device)
        # A home written elsewhere keeps its authored colours (scene.usd_colors); ours draw materials.
        homes = [(s.name, [(i.id, i.class_name, i.attributes.get("display_color")) for i in s.instances])
                 for s in scenes]
        self._shader = Shader(self.class_names, homes, rays_c)

    @property
    def class_names(self) -> tuple[str, ...]:
        return self.scene_set.class_names

    def render(self, poses: CameraPoses, dynamic: DynamicInstances | None = None,
               rgb: bool = False, lighting: Lighting | None = None) -> SensorImages:
        """Cast every camera of ``poses``; ``dynamic`` moves people and objects per camera.

        ``rgb`` also shades the colour image (``sensors.shading``), under ``lighting`` (one light
        and noise level per camera; the fixed default light without noise when None).
        """
        poses = validate_poses(poses, self.scene_set.num_scenes)
        slot_ids, slot_mesh, slot_motion = self.scene_set.resolve_dynamic(
            dynamic, poses.scene_index, self.max_dynamic)
        depth, cls, inst, normal = self._impl.cast(
            poses.eye_w, poses.yaw, poses.pitch, poses.scene_index, slot_ids, slot_mesh, slot_motion)
        image = None
        if rgb:
            image = self._shader.shade(cls, inst, normal, depth, poses.eye_w, poses.yaw, poses.pitch,
                                       poses.scene_index, lighting)
        return SensorImages(depth=depth, class_id=cls, instance_id=inst, rgb=image)
