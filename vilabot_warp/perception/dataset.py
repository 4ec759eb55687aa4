"""The segmenter's images: renders of a split's homes from the robot's viewpoints, cached once.

Each image is drawn from ``views.draw_views`` and lit by its own ``shading.draw_lighting`` (as
one episode is), with the env's sensor noise. The arrays are cached under ``out/perception/`` in
a file keyed by everything they depend on (the homes' content, counts, seed, size, and the source
of the sensors package and the view sampler), so a change to any of them never serves a stale set.
"""

from __future__ import annotations

import hashlib
import pickle
import sys
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from tqdm import tqdm

from vilabot_warp.conventions import rng_for
from vilabot_warp.paths import package_source_hash

#: Additive sensor noise of the renders and of the env's RGB (std, sRGB units in [0, 1]).
SENSOR_NOISE_STD = 0.02


@dataclass(frozen=True)
class SegmentationSet:
    """N rendered views.

    Attributes:
        rgb: (N, H, W, 3) uint8.
        depth: (N, H, W) float16 z-depth, m (0 = no return).
        label: (N, H, W) uint8 class ids (the caster's ``class_names``).
        pitch: (N,) float32 the camera's pitch, rad (the robot knows its head tilt; the segmenter
            turns depth into height above the floor with it).
        scene: (N,) int16 which home of ``homes`` each view is in.
        homes: the home names.
    """

    rgb: np.ndarray
    depth: np.ndarray
    label: np.ndarray
    pitch: np.ndarray
    scene: np.ndarray
    homes: tuple[str, ...]

    def __len__(self) -> int:
        return int(self.rgb.shape[0])


def _source_hash() -> str:
    """sha256 of what turns a home into views: the view sampler, this module and the sensors
    package (the ray caster's depth and labels, the shading's RGB)."""
    import vilabot_warp.sensors as sensors_pkg
    from vilabot_warp.perception import views

    h = hashlib.sha256(package_source_hash(sensors_pkg).encode())
    for mod in (views, sys.modules[__name__]):
        h.update(Path(mod.__file__).read_bytes())
    return h.hexdigest()[:12]


def cache_key(scenes, views_per_home: int, seed: int, width: int, height: int) -> str:
    """The views' cache key: the homes' content (their ``SceneGeometry``, pickled), not only their
    names, since a home's name says nothing of the generator's code or seed that built it (a
    change to the catalogue's meshes kept serving renders of the old homes)."""
    h = hashlib.sha256(f"{views_per_home}|{seed}|{width}x{height}|{_source_hash()}".encode())
    for scene in scenes:
        h.update(scene.name.encode())
        h.update(hashlib.sha256(pickle.dumps(scene, protocol=5)).digest())
    return h.hexdigest()[:16]


def render_set(scenes, views_per_home: int, seed: int, width: int = 160, height: int = 120,
               backend: str = "auto", batch: int = 64, progress: bool = True) -> SegmentationSet:
    """Render ``views_per_home`` views of each home of ``scenes`` (``SceneGeometry``)."""
    from vilabot_warp.conventions import CAMERA_HFOV_DEG
    from vilabot_warp.perception.views import draw_views
    from vilabot_warp.scene.free_space import build_free_space
    from vilabot_warp.sensors.caster import RayCaster
    from vilabot_warp.sensors.shading import draw_lighting
    from vilabot_warp.sensors.types import CameraIntrinsics, CameraPoses

    caster = RayCaster(scenes, CameraIntrinsics(width=width, height=height, hfov_deg=CAMERA_HFOV_DEG),
                       backend=backend, max_dynamic=0)
    n = len(scenes) * views_per_home
    rgb = np.zeros((n, height, width, 3), np.uint8)
    depth = np.zeros((n, height, width), np.float16)
    label = np.zeros((n, height, width), np.uint8)
    pitch = np.zeros(n, np.float32)
    scene_of = np.repeat(np.arange(len(scenes), dtype=np.int16), views_per_home)
    k = 0
    for s, scene in enumerate(tqdm(scenes, desc="rendering views", unit="home", file=sys.stderr,
                                   disable=not progress)):
        grid = build_free_space(scene, robot_radius_m=0.17)
        poses = draw_views(scene, grid, s, views_per_home, rng_for("perception-views", seed, scene.name))
        for a in range(0, views_per_home, batch):
            sl = slice(a, min(a + batch, views_per_home))
            p = CameraPoses(poses.eye_w[sl], poses.yaw[sl], poses.pitch[sl], poses.scene_index[sl])
            light = draw_lighting([(seed, scene.name, "view", v) for v in range(sl.start, sl.stop)],
                                  noise_std=SENSOR_NOISE_STD)
            im = caster.render(p, rgb=True, lighting=light)
            m = sl.stop - sl.start
            rgb[k:k + m], depth[k:k + m], label[k:k + m] = im.rgb, im.depth, im.class_id
            pitch[k:k + m] = p.pitch
            k += m
    return SegmentationSet(rgb=rgb, depth=depth, label=label, pitch=pitch, scene=scene_of,
                           homes=tuple(s.name for s in scenes))


def cached_set(scenes, views_per_home: int, seed: int, cache_dir: str | Path = "out/perception",
               width: int = 160, height: int = 120, progress: bool = True) -> SegmentationSet:
    """``render_set``, read from (or written to) ``cache_dir`` when it was rendered before."""
    names = tuple(s.name for s in scenes)
    path = Path(cache_dir) / f"views-{cache_key(scenes, views_per_home, seed, width, height)}.npz"
    if path.is_file():
        with np.load(path) as z:
            return SegmentationSet(rgb=z["rgb"], depth=z["depth"], label=z["label"], pitch=z["pitch"],
                                   scene=z["scene"], homes=names)
    data = render_set(scenes, views_per_home, seed, width, height, progress=progress)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(path.stem + ".tmp.npz")
    np.savez(tmp, rgb=data.rgb, depth=data.depth, label=data.label, pitch=data.pitch, scene=data.scene)
    tmp.replace(path)
    return data
