"""RGB shading of a cast: per-instance materials, procedural texture, per-camera light, sensor noise.

The colour must not give the class away (a per-pixel colour lookup would then segment the image,
and a learned segmenter would be tested on nothing). So:

- every instance draws a *material* from palettes that many classes share (wood, fabric,
  plastic, metal, painted; the pickable objects and plants also have a "natural" palette around
  their catalogue colour), fixed by (home name, instance id, class);
- the material's texture (wood grain, fabric weave, speckle, brushed stripes) is a function of
  the world hit point, which the z-depth and the pixel ray give (``eye + depth / cos * ray``);
- each camera has its own light (direction, intensity, tint, ambient) and sensor noise
  (``Lighting``): the env draws one per episode, seeded from (home, episode), so everything is
  deterministic from the seed as before.

Every backend returns a world normal per pixel (turned to face the camera); the shading is done
here once, in numpy, so the backends' RGB images agree exactly whenever their ids, depth and
normals do.
"""

from __future__ import annotations

import colorsys
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from vilabot_warp.conventions import rng_for, seed_for
from vilabot_warp.scene.catalog import (
    OBJECT_BY_NAME,
    PERSON_CLASS,
    class_color,
)

#: Direction towards the light (world, unit) of ``default_lighting``: from above, a little from +X and +Y.
LIGHT_DIR_W = np.array([0.35, 0.25, 0.90]) / np.linalg.norm([0.35, 0.25, 0.90])
AMBIENT = 0.35
DIFFUSE = 0.65

#: Texture kinds (index into ``TEXTURES``).
TEXTURES = ("plain", "grain", "weave", "speckle", "brushed")
#: palette -> (hue range, saturation range, value range, texture, texture amplitude range).
PALETTES: dict[str, tuple] = {
    "wood": ((0.04, 0.11), (0.35, 0.75), (0.22, 0.80), "grain", (0.12, 0.30)),
    "fabric": ((0.0, 1.0), (0.15, 0.75), (0.18, 0.85), "weave", (0.08, 0.22)),
    "plastic": ((0.0, 1.0), (0.35, 0.95), (0.30, 0.95), "speckle", (0.03, 0.10)),
    "metal": ((0.0, 1.0), (0.0, 0.12), (0.40, 0.92), "brushed", (0.08, 0.20)),
    "painted": ((0.0, 1.0), (0.03, 0.45), (0.45, 0.97), "speckle", (0.02, 0.06)),
}
#: Which palettes a class draws from. Classes share them on purpose; see the module docstring.
_SEATS = ("fabric", "wood", "plastic", "painted")
_CASES = ("wood", "painted", "metal", "plastic")
_WET = ("painted", "metal", "plastic")
CLASS_PALETTES: dict[str, tuple[str, ...]] = {
    "wall": ("painted", "fabric"),  # paint or wallpaper
    "floor": ("wood", "fabric", "painted", "plastic"),  # boards, carpet, tiles, vinyl
    "ceiling": ("painted",),
    "door_frame": ("wood", "painted", "metal"),
    PERSON_CLASS: ("fabric",),  # clothes
    "chair": _SEATS, "couch": _SEATS, "armchair": _SEATS, "bench": _SEATS, "bed": _SEATS,
    "fridge": _WET, "sink": _WET, "toilet": _WET, "bathtub": _WET, "bathroom_counter": _CASES,
    "tv": ("plastic", "metal"),
    "plant": ("natural", "plastic", "painted"),
}
#: Pickable objects: their "natural" colour (catalogue colour, hue and value jittered) or a shared palette.
OBJECT_PALETTES = ("natural", "natural", "plastic", "metal", "painted", "fabric", "wood")
DEFAULT_PALETTES = _CASES


@dataclass(frozen=True)
class Lighting:
    """Per camera: the light and the sensor noise.

    Attributes:
        light_dir_w: (B, 3) float32 unit direction towards the light, world.
        intensity: (B,) float32 scale of the direct light.
        tint: (B, 3) float32 per-channel colour of the light (mean about 1).
        ambient: (B,) float32 ambient term.
        noise_std: (B,) float32 std of the additive Gaussian sensor noise, in [0, 1] sRGB units.
        noise_seed: (B,) int64 seed of each camera's noise draw.
    """

    light_dir_w: np.ndarray
    intensity: np.ndarray
    tint: np.ndarray
    ambient: np.ndarray
    noise_std: np.ndarray
    noise_seed: np.ndarray


def default_lighting(num_cameras: int) -> Lighting:
    """The fixed light of a plain ``render`` (the one light of the kit before issue 13), no noise."""
    b = int(num_cameras)
    return Lighting(light_dir_w=np.tile(LIGHT_DIR_W.astype(np.float32), (b, 1)),
                    intensity=np.ones(b, np.float32), tint=np.ones((b, 3), np.float32),
                    ambient=np.full(b, AMBIENT, np.float32), noise_std=np.zeros(b, np.float32),
                    noise_seed=np.zeros(b, np.int64))


def draw_lighting(keys: Sequence[tuple], noise_std: float = 0.02) -> Lighting:
    """One random light per camera, each drawn from ``rng_for("light", *key)`` (e.g. (home, episode))."""
    rows = []
    for key in keys:
        rng = rng_for("light", *key)
        elevation = rng.uniform(np.deg2rad(25.0), np.deg2rad(85.0))
        azimuth = rng.uniform(0.0, 2.0 * np.pi)
        d = [np.cos(elevation) * np.cos(azimuth), np.cos(elevation) * np.sin(azimuth), np.sin(elevation)]
        tint = 1.0 + rng.uniform(-0.15, 0.15, 3)
        rows.append((d, rng.uniform(0.55, 1.35), tint / tint.mean(), rng.uniform(0.18, 0.5),
                     seed_for("noise", *key) & 0x7FFFFFFFFFFFFFFF))
    return Lighting(light_dir_w=np.array([r[0] for r in rows], np.float32).reshape(-1, 3),
                    intensity=np.array([r[1] for r in rows], np.float32),
                    tint=np.array([r[2] for r in rows], np.float32).reshape(-1, 3),
                    ambient=np.array([r[3] for r in rows], np.float32),
                    noise_std=np.full(len(rows), noise_std, np.float32),
                    noise_seed=np.array([r[4] for r in rows], np.int64))


def palettes_of(class_name: str) -> tuple[str, ...]:
    if class_name in OBJECT_BY_NAME:
        return OBJECT_PALETTES
    return CLASS_PALETTES.get(class_name, DEFAULT_PALETTES)


def draw_material(rng: np.random.Generator, class_name: str) -> tuple[np.ndarray, int, float, float, np.ndarray]:
    """(albedo (3,) linear, texture index, frequency per m, amplitude, axis (3,) unit) for one instance."""
    options = palettes_of(class_name)
    palette = options[int(rng.integers(len(options)))]
    if palette == "natural":
        h, s, v = colorsys.rgb_to_hsv(*(np.clip(class_color(class_name), 0, 1) ** (1 / 2.2)))
        h = (h + rng.uniform(-0.06, 0.06)) % 1.0
        s = float(np.clip(s * rng.uniform(0.6, 1.2), 0, 1))
        v = float(np.clip(v * rng.uniform(0.6, 1.15), 0, 1))
        texture, amp = "speckle", rng.uniform(0.02, 0.08)
    else:
        (h0, h1), (s0, s1), (v0, v1), texture, (a0, a1) = PALETTES[palette]
        h, s, v = rng.uniform(h0, h1), rng.uniform(s0, s1), rng.uniform(v0, v1)
        amp = rng.uniform(a0, a1)
    albedo = np.array(colorsys.hsv_to_rgb(h, s, v), np.float64) ** 2.2  # sRGB-ish -> linear
    freq = {"grain": rng.uniform(5.0, 14.0), "weave": rng.uniform(25.0, 45.0),
            "speckle": rng.uniform(20.0, 60.0), "brushed": rng.uniform(40.0, 90.0)}.get(texture, 1.0)
    theta = rng.uniform(0.0, np.pi)
    axis = np.array([np.cos(theta), np.sin(theta), rng.uniform(-0.3, 0.3)])
    return albedo, TEXTURES.index(texture), float(freq), float(amp), axis / np.linalg.norm(axis)


@dataclass(frozen=True)
class MaterialTable:
    """Every material of a set of homes, flat.

    Row ``instance_offset[s] + i`` is instance ``i`` (>= 1) of home ``s``; row ``class_offset[s] + c``
    is what home ``s``'s geometry of class ``c`` with no instance (id 0) looks like.

    Attributes:
        albedo: (M, 3) float32 linear albedo.
        texture: (M,) int32 index into ``TEXTURES``.
        freq: (M,) float32 texture frequency, 1/m.
        amp: (M,) float32 texture amplitude (relative).
        axis: (M, 3) float32 unit texture direction (grain, stripes).
        instance_offset, class_offset: (S,) int64 first rows of each home's instances and classes.
    """

    albedo: np.ndarray
    texture: np.ndarray
    freq: np.ndarray
    amp: np.ndarray
    axis: np.ndarray
    instance_offset: np.ndarray
    class_offset: np.ndarray
    num_instances: np.ndarray


def build_material_table(class_names: tuple[str, ...], homes: Sequence[tuple[str, Sequence[tuple]]]
                         ) -> MaterialTable:
    """Materials of ``homes`` = [(home name, [(instance id, class name[, authored colour]), ...]), ...].

    An authored colour ((3,) linear RGB, or None: none), what a USD home written elsewhere gives
    its prim, replaces the drawn albedo of that instance; its texture is still drawn."""
    rows, inst_off, cls_off, counts = [], [], [], []
    for name, instances in homes:
        cls_off.append(len(rows))
        for c in class_names:
            rows.append(draw_material(rng_for("material", name, 0, c), c))
        inst_off.append(len(rows) - 1)  # instance i is row inst_off + i (ids start at 1)
        by_id = {int(item[0]): (item[1], item[2] if len(item) > 2 else None) for item in instances}
        top = max(by_id, default=0)
        for i in range(1, top + 1):
            c, authored = by_id.get(i, ("unlabeled", None))
            albedo, *rest = draw_material(rng_for("material", name, i, c), c)
            if authored is not None:
                albedo = np.clip(np.asarray(authored, np.float64), 0.0, 1.0)
            rows.append((albedo, *rest))
        counts.append(top)
    return MaterialTable(albedo=np.array([r[0] for r in rows], np.float32),
                         texture=np.array([r[1] for r in rows], np.int32),
                         freq=np.array([r[2] for r in rows], np.float32),
                         amp=np.array([r[3] for r in rows], np.float32),
                         axis=np.array([r[4] for r in rows], np.float32),
                         instance_offset=np.array(inst_off, np.int64), class_offset=np.array(cls_off, np.int64),
                         num_instances=np.array(counts, np.int64))


def _hash01(ix: np.ndarray, iy: np.ndarray, iz: np.ndarray) -> np.ndarray:
    """A fixed pseudo-random value in [0, 1) per integer lattice cell."""
    h = (ix * 73856093) ^ (iy * 19349663) ^ (iz * 83492791)
    h = (h ^ (h >> 13)) * 1274126177
    return ((h ^ (h >> 16)) & 0xFFFF).astype(np.float32) / 65536.0


def texture_factor(kind: np.ndarray, freq: np.ndarray, amp: np.ndarray, axis: np.ndarray,
                   p: np.ndarray) -> np.ndarray:
    """(N,) float32 multiplicative texture at world points ``p`` (N, 3) m of materials (N,) rows."""
    out = np.ones(p.shape[0], np.float32)
    along = np.einsum("nk,nk->n", p, axis)
    for k, name in enumerate(TEXTURES):
        m = kind == k
        if name == "plain" or not m.any():
            continue
        q, f, a, u = p[m], freq[m], amp[m], along[m]
        if name == "grain":  # rings along the axis, bent by a slow wave across it
            bend = 0.35 * np.sin(1.7 * f * (q[:, 0] + q[:, 1] + q[:, 2]) - 2.0 * u)
            t = 0.5 + 0.5 * np.sin(2 * np.pi * (f * u + bend))
            val = 2.0 * t ** 3 - 1.0
        elif name == "weave":
            s = np.sin(2 * np.pi * f[:, None] * q)
            val = s[:, 0] * s[:, 1] + s[:, 1] * s[:, 2] + s[:, 2] * s[:, 0]
        elif name == "speckle":
            # Half a cell off the lattice: floors at z = 0 and walls at x = 0 would otherwise sit on
            # a cell boundary, where 1e-5 m of depth noise (Warp against Taichi) flips the cell.
            cell = np.floor(q * f[:, None] + 0.5).astype(np.int64)
            val = 2.0 * _hash01(cell[:, 0], cell[:, 1], cell[:, 2]) - 1.0
        else:  # brushed: thin stripes along the axis
            cell = np.floor(u * f + 0.5).astype(np.int64)
            val = 2.0 * _hash01(cell, cell * 7 + 1, cell * 13 + 5) - 1.0
        out[m] = 1.0 + a * val
    return out


class Shader:
    """Turns a cast (class, instance, depth, normal, camera) into uint8 RGB.

    Args:
        class_names: the class vocabulary.
        homes: [(home name, [(instance id, class name[, authored colour or None]), ...]), ...] in
            scene-index order; an instance of a home not listed (or beyond its table) shades with
            its class's default; an authored colour is that instance's albedo.
        rays_c: (H, W, 3) float32 unit pixel rays in the camera frame (``camera.pixel_rays_c``).
    """

    def __init__(self, class_names: tuple[str, ...], homes: Sequence, rays_c: np.ndarray):
        self.class_names = tuple(class_names)
        self.materials = build_material_table(self.class_names, homes)
        self.rays_c = np.asarray(rays_c, np.float32)

    def material_rows(self, class_id: np.ndarray, instance_id: np.ndarray, scene_index: np.ndarray) -> np.ndarray:
        """(B, H, W) int64 rows of ``self.materials``."""
        t = self.materials
        s = np.asarray(scene_index, np.int64)[:, None, None]
        cls = np.clip(class_id, 0, len(self.class_names) - 1)
        known = (instance_id > 0) & (instance_id <= t.num_instances[s])
        return np.where(known, t.instance_offset[s] + instance_id, t.class_offset[s] + cls)

    def hit_points_w(self, depth: np.ndarray, eye_w: np.ndarray, yaw: np.ndarray, pitch: np.ndarray) -> np.ndarray:
        """(B, H, W, 3) float32 world hit points from z-depth and the pixel rays."""
        from vilabot_warp.sensors.camera import camera_axes_w

        f, left, up = (a.astype(np.float32) for a in camera_axes_w(yaw, pitch))
        r = self.rays_c
        dist = depth / np.maximum(r[None, ..., 0], 1e-6)  # ray length = z-depth / cos
        d_w = (r[None, ..., 0:1] * f[:, None, None] + r[None, ..., 1:2] * left[:, None, None]
               + r[None, ..., 2:3] * up[:, None, None])
        return np.asarray(eye_w, np.float32)[:, None, None] + d_w * dist[..., None]

    def shade(self, class_id: np.ndarray, instance_id: np.ndarray, normal_w: np.ndarray, depth: np.ndarray,
              eye_w: np.ndarray, yaw: np.ndarray, pitch: np.ndarray, scene_index: np.ndarray,
              lighting: Lighting | None = None) -> np.ndarray:
        """(B, H, W, 3) uint8 sRGB-ish (gamma 2.2) colour; black where nothing was hit."""
        b = class_id.shape[0]
        light = default_lighting(b) if lighting is None else lighting
        hit = class_id > 0
        rows = self.material_rows(class_id, instance_id, scene_index)[hit]
        t = self.materials
        p = self.hit_points_w(depth, eye_w, yaw, pitch)[hit]
        tex = texture_factor(t.texture[rows], t.freq[rows], t.amp[rows], t.axis[rows], p)
        cam = np.nonzero(hit)[0]
        lambert = np.clip(np.einsum("nk,nk->n", normal_w[hit], light.light_dir_w[cam]), 0.0, 1.0)
        shade = (light.ambient[cam] + DIFFUSE * light.intensity[cam] * lambert)[:, None] * light.tint[cam]
        linear = np.clip(t.albedo[rows] * tex[:, None] * shade, 0.0, 1.0)
        srgb = np.zeros(class_id.shape + (3,), np.float32)
        srgb[hit] = linear ** (1.0 / 2.2)
        for k in np.nonzero(light.noise_std > 0)[0]:
            noise = np.random.default_rng(int(light.noise_seed[k])).standard_normal(srgb.shape[1:], np.float32)
            srgb[k] += (light.noise_std[k] * hit[k])[..., None] * noise
        return np.round(255.0 * np.clip(srgb, 0.0, 1.0)).astype(np.uint8)
