"""RGB shading: materials from shared palettes, texture from the hit point, per-camera light and noise."""

import numpy as np
import pytest

from vilabot_warp.scene.catalog import CLASS_NAMES, class_color
from vilabot_warp.sensors.camera import pixel_rays_c, world_rays
from vilabot_warp.sensors.shading import (
    AMBIENT,
    DIFFUSE,
    LIGHT_DIR_W,
    TEXTURES,
    Shader,
    build_material_table,
    default_lighting,
    draw_lighting,
    palettes_of,
    texture_factor,
)
from vilabot_warp.sensors.types import CameraIntrinsics, CameraPoses

INTR = CameraIntrinsics(width=8, height=6)
HOMES = [("home_a", [(1, "wall"), (2, "couch"), (3, "apple")]), ("home_b", [(1, "wall"), (2, "couch")])]


def _shader():
    return Shader(CLASS_NAMES, HOMES, pixel_rays_c(INTR))


def _flat(shader, class_name, instance, scene, normal, lighting=None, depth=1.0):
    b, h, w = 1, INTR.height, INTR.width
    cls = np.full((b, h, w), CLASS_NAMES.index(class_name), np.int32)
    inst = np.full((b, h, w), instance, np.int32)
    nrm = np.broadcast_to(np.asarray(normal, np.float32), (b, h, w, 3)).copy()
    return shader.shade(cls, inst, nrm, np.full((b, h, w), depth, np.float32), np.zeros((1, 3), np.float32),
                        np.zeros(1, np.float32), np.zeros(1, np.float32), np.array([scene]), lighting)


def test_plain_material_is_albedo_times_ambient_plus_lambert():
    shader = _shader()
    t = shader.materials
    row = t.instance_offset[0] + 2  # home_a's couch
    t.texture[row] = TEXTURES.index("plain")  # no texture: the light alone
    facing = LIGHT_DIR_W.astype(np.float32)
    lit = _flat(shader, "couch", 2, 0, facing)[0, 0, 0] / 255.0
    away = _flat(shader, "couch", 2, 0, -facing)[0, 0, 0] / 255.0
    albedo = t.albedo[row].astype(float)
    np.testing.assert_allclose(lit, np.clip(albedo * (AMBIENT + DIFFUSE), 0, 1) ** (1 / 2.2), atol=1.5 / 255)
    np.testing.assert_allclose(away, (albedo * AMBIENT) ** (1 / 2.2), atol=1.5 / 255)


def test_nothing_hit_is_black_even_with_noise():
    shader = _shader()
    light = draw_lighting([("h", 0)], noise_std=0.1)
    rgb = _flat(shader, "none", 0, 0, LIGHT_DIR_W, light)
    assert (rgb == 0).all()


def test_materials_are_fixed_by_home_and_instance_and_shared_across_classes():
    a = build_material_table(CLASS_NAMES, HOMES)
    b = build_material_table(CLASS_NAMES, HOMES)
    np.testing.assert_array_equal(a.albedo, b.albedo)
    wall_a, wall_b = a.instance_offset[0] + 1, a.instance_offset[1] + 1
    assert not np.allclose(a.albedo[wall_a], a.albedo[wall_b])  # same class, two homes: two paints
    # The catalogue colour is no longer the colour: no couch keeps its class albedo.
    assert not np.allclose(a.albedo[a.instance_offset[0] + 2], class_color("couch"), atol=0.02)
    # Palettes are shared: every receptacle and structure class draws from at least two, and the
    # union over classes is small, so many classes share each palette.
    assert all(len(palettes_of(c)) >= 2 for c in ("floor", "couch", "counter", "fridge", "apple"))


def test_texture_varies_over_the_surface_and_is_a_function_of_the_point():
    p = np.random.default_rng(0).uniform(-2, 2, (500, 3)).astype(np.float32)
    axis = np.tile(np.array([1.0, 0.0, 0.0], np.float32), (500, 1))
    for name in TEXTURES[1:]:
        kind = np.full(500, TEXTURES.index(name), np.int32)
        f = texture_factor(kind, np.full(500, 20.0, np.float32), np.full(500, 0.2, np.float32), axis, p)
        assert f.std() > 0.02, name
        assert (np.abs(f - 1) <= 0.2 * 3 + 1e-5).all()
        np.testing.assert_array_equal(f, texture_factor(kind, np.full(500, 20.0, np.float32),
                                                        np.full(500, 0.2, np.float32), axis, p))


def test_hit_points_from_depth_lie_on_the_rays():
    shader = _shader()
    poses = CameraPoses(eye_w=np.array([[1.0, 2.0, 1.3]], np.float32), yaw=np.array([0.7], np.float32),
                        pitch=np.array([-0.4], np.float32), scene_index=np.zeros(1, np.int32))
    rays = world_rays(INTR, poses)
    cos = pixel_rays_c(INTR)[..., 0]
    dist = np.linspace(0.5, 4.0, INTR.width * INTR.height).reshape(1, INTR.height, INTR.width).astype(np.float32)
    p = shader.hit_points_w(dist * cos[None], poses.eye_w, poses.yaw, poses.pitch)
    np.testing.assert_allclose(p, poses.eye_w[:, None, None] + rays * dist[..., None], atol=1e-4)


def test_lighting_is_deterministic_per_key_and_differs_between_episodes():
    a = draw_lighting([("h", 0), ("h", 1)])
    b = draw_lighting([("h", 0), ("h", 1)])
    np.testing.assert_array_equal(a.light_dir_w, b.light_dir_w)
    assert not np.allclose(a.light_dir_w[0], a.light_dir_w[1])
    np.testing.assert_allclose(np.linalg.norm(a.light_dir_w, axis=1), 1.0, atol=1e-5)
    assert (a.light_dir_w[:, 2] > 0).all()  # from above
    shader = _shader()
    one = _flat(shader, "wall", 1, 0, [0, 0, 1], draw_lighting([("h", 0)]))
    two = _flat(shader, "wall", 1, 0, [0, 0, 1], draw_lighting([("h", 0)]))
    other = _flat(shader, "wall", 1, 0, [0, 0, 1], draw_lighting([("h", 5)]))
    np.testing.assert_array_equal(one, two)
    assert np.abs(one.astype(int) - other.astype(int)).mean() > 1


@pytest.mark.parametrize("std", [0.0, 0.05])
def test_sensor_noise_has_the_asked_spread(std):
    shader = _shader()
    light = draw_lighting([("h", 3)], noise_std=std)
    quiet = draw_lighting([("h", 3)], noise_std=0.0)
    t = shader.materials
    t.texture[t.instance_offset[0] + 1] = TEXTURES.index("plain")
    diff = (_flat(shader, "wall", 1, 0, [0, 0, 1], light).astype(float)
            - _flat(shader, "wall", 1, 0, [0, 0, 1], quiet).astype(float)) / 255.0
    assert abs(diff.std() - std) < 0.02 + 0.4 * std


def test_default_lighting_is_the_old_fixed_light():
    d = default_lighting(3)
    np.testing.assert_allclose(d.light_dir_w, np.tile(LIGHT_DIR_W, (3, 1)), atol=1e-6)
    assert (d.noise_std == 0).all() and (d.intensity == 1).all()
