"""RGB shading of a cast: catalogue albedo with per-instance variation, Lambert plus ambient.

Every backend returns a world normal per pixel (turned to face the camera); the shading is done
here once, in numpy, so the backends' RGB images agree exactly whenever their ids and normals do.
"""

from __future__ import annotations

import numpy as np

from vilabot_warp.conventions import seed_for
from vilabot_warp.scene.catalog import class_color

#: Direction towards the light (world, unit): from above, a little from +X and +Y.
LIGHT_DIR_W = np.array([0.35, 0.25, 0.90]) / np.linalg.norm([0.35, 0.25, 0.90])
AMBIENT = 0.35
DIFFUSE = 0.65
#: Per-instance albedo is scaled by 1 +- this, per channel.
INSTANCE_VARIATION = 0.08
#: Instance ids below this get a precomputed jitter; a larger id is hashed on the fly.
_TABLE_SIZE = 4096


def class_albedo_table(class_names: tuple[str, ...]) -> np.ndarray:
    """(C, 3) float32 linear albedo per class id (from ``catalog.class_color``)."""
    return np.array([class_color(n) for n in class_names], np.float32)


def instance_jitter(instance_ids: np.ndarray) -> np.ndarray:
    """(N, 3) float32 in [1 - v, 1 + v], a fixed function of the instance id (0 -> 1)."""
    ids = np.asarray(instance_ids, np.int64)
    out = np.empty(ids.shape + (3,), np.float32)
    for i, iid in np.ndenumerate(np.unique(ids)):
        rng = np.random.default_rng(seed_for("instance-albedo", int(iid)))
        out[ids == iid] = 1.0 + INSTANCE_VARIATION * (2.0 * rng.random(3) - 1.0)
    out[ids == 0] = 1.0
    return out


class Shader:
    """Turns (class, instance, normal) images into uint8 RGB."""

    def __init__(self, class_names: tuple[str, ...]):
        self.albedo = class_albedo_table(class_names)
        self.jitter = instance_jitter(np.arange(_TABLE_SIZE))

    def shade(self, class_id: np.ndarray, instance_id: np.ndarray, normal_w: np.ndarray) -> np.ndarray:
        """(B, H, W, 3) uint8 sRGB-ish (gamma 2.2) colour; black where nothing was hit."""
        cls = np.clip(class_id, 0, self.albedo.shape[0] - 1)
        albedo = self.albedo[cls]
        inst = instance_id
        small = inst < _TABLE_SIZE
        jitter = np.empty(inst.shape + (3,), np.float32)
        jitter[small] = self.jitter[inst[small]]
        if not small.all():
            jitter[~small] = instance_jitter(inst[~small])
        lambert = np.clip(normal_w @ LIGHT_DIR_W.astype(np.float32), 0.0, 1.0)
        light = (AMBIENT + DIFFUSE * lambert)[..., None]
        linear = np.clip(albedo * jitter * light, 0.0, 1.0)
        rgb = np.round(255.0 * linear ** (1.0 / 2.2)).astype(np.uint8)
        rgb[class_id == 0] = 0
        return rgb
