"""Generate a home, write it as USD, load it back: the loader gives the generator's SceneGeometry."""

from __future__ import annotations

import numpy as np
import pytest

from vilabot_warp.scene.catalog import CLASS_NAMES
from vilabot_warp.scene.generator import generate_layout
from vilabot_warp.scene.usd_loader import load_stage
from vilabot_warp.scene.usd_writer import write_home


@pytest.fixture(scope="module")
def home(tmp_path_factory):
    layout = generate_layout("roundtrip_home", 3)
    path = write_home(layout, tmp_path_factory.mktemp("homes") / "roundtrip_home.usda")
    return layout.scene_geometry(), load_stage(path)


def test_same_triangles_and_labels(home):
    expected, loaded = home
    assert loaded.num_triangles == expected.num_triangles > 0
    # Written as float32 world points, read back without any transform: exactly equal.
    np.testing.assert_array_equal(loaded.vertices_w, expected.vertices_w)
    np.testing.assert_array_equal(loaded.triangles, expected.triangles)
    np.testing.assert_array_equal(loaded.face_class, expected.face_class)
    np.testing.assert_array_equal(loaded.face_instance, expected.face_instance)
    assert loaded.class_names == expected.class_names == CLASS_NAMES  # every label is catalogued
    assert (loaded.up_axis, loaded.meters_per_unit) == ("Z", 1.0)


def test_same_instances_viewpoints_and_metadata(home):
    expected, loaded = home
    assert [(i.id, i.prim, i.class_name, i.class_id) for i in loaded.instances] == [
        (i.id, i.prim, i.class_name, i.class_id) for i in expected.instances]
    for got, want in zip(loaded.instances, expected.instances):
        np.testing.assert_allclose(got.aabb_min, want.aabb_min, atol=1e-6, err_msg=got.prim)
        np.testing.assert_allclose(got.aabb_max, want.aabb_max, atol=1e-6, err_msg=got.prim)
        np.testing.assert_array_equal(got.viewpoints_w, want.viewpoints_w, err_msg=got.prim)
        for key, value in want.attributes.items():
            if key == "viewpoints":
                np.testing.assert_allclose(got.attributes[key], value, atol=1e-6)
            else:
                assert got.attributes[key] == value, (got.prim, key)
    np.testing.assert_array_equal(loaded.human_anchors_w, expected.human_anchors_w)
    np.testing.assert_array_equal(loaded.robot_start_region_w, expected.robot_start_region_w)
    # A generated home has people, receptacles with viewpoints, and objects on receptacles.
    assert loaded.instances_of_class("person")
    assert any(len(i.viewpoints_w) for i in loaded.instances)
    on = [i.attributes["on_receptacle"] for i in loaded.instances if "on_receptacle" in i.attributes]
    assert on and set(on) <= {i.prim for i in loaded.instances}
    assert loaded.attributes["rooms"] and len(loaded.attributes["room_bounds"]) == len(
        loaded.attributes["rooms"])

