"""RGB shading: catalogue albedo x (ambient + Lambert), per-instance jitter fixed by the id."""

import numpy as np

from vilabot_warp.scene.catalog import CLASS_NAMES, class_color
from vilabot_warp.sensors.shading import AMBIENT, LIGHT_DIR_W, Shader, instance_jitter


def test_lambert_plus_ambient():
    shader = Shader(CLASS_NAMES)
    wall = CLASS_NAMES.index("wall")
    facing = LIGHT_DIR_W.astype(np.float32)
    away = -facing
    cls = np.full((1, 1, 3), wall, np.int32)
    inst = np.zeros((1, 1, 3), np.int32)  # instance 0: no jitter
    normal = np.stack([facing, away, np.zeros(3, np.float32)])[None, None]
    normal = normal.reshape(1, 1, 3, 3)
    rgb = shader.shade(cls, inst, normal)[0, 0].astype(float) / 255.0
    albedo = np.array(class_color("wall"))
    np.testing.assert_allclose(rgb[0], np.clip(albedo, 0, 1) ** (1 / 2.2), atol=2 / 255)
    np.testing.assert_allclose(rgb[1], (albedo * AMBIENT) ** (1 / 2.2), atol=2 / 255)
    assert (shader.shade(np.zeros((1, 1, 1), np.int32), inst[..., :1], normal[..., :1, :]) == 0).all()


def test_instance_jitter_is_small_and_fixed():
    j = instance_jitter(np.arange(1, 200))
    assert np.abs(j - 1).max() <= 0.08 + 1e-6 and np.abs(j - 1).max() > 0.02
    np.testing.assert_array_equal(j, instance_jitter(np.arange(1, 200)))
    assert (instance_jitter(np.array([0])) == 1).all()
