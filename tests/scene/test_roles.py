"""Roles for a home written outside the project: its labelled prims become receptacles, objects
and people by geometry and labels, so the skills can draw episodes in it."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from usd_fixtures import write_outside_living_room

from vilabot_warp.scene.catalog import OBJECT_BY_NAME, RECEPTACLE_BY_NAME
from vilabot_warp.scene.usd_loader import load_stage

ROOM = "/World/LivingRoom"


@pytest.fixture(scope="module")
def room(tmp_path_factory):
    return load_stage(write_outside_living_room(tmp_path_factory.mktemp("outside")))


def by_prim(geometry):
    return {i.prim: i for i in geometry.instances}


def test_labels_not_ours_get_roles_and_catalogue_classes(room):
    inst = by_prim(room)
    table = inst[f"{ROOM}/Table"]
    # A 0.77 m top of 1.2 x 0.8 m: a receptacle, named like a table of that height.
    assert table.attributes["label"] == "table" and table.attributes["role"] == "receptacle"
    assert table.class_name in ("kitchen_table", "dining_table", "desk")
    shelving = inst[f"{ROOM}/Shelving"]
    assert (shelving.class_name, shelving.attributes["label"]) == ("shelf", "horizontal shelving")
    # Small things resting on a surface are objects on that receptacle.
    assert inst[f"{ROOM}/Apple"].attributes == {"on_receptacle": f"{ROOM}/Table"}
    remote = inst[f"{ROOM}/RemoteControl"]
    assert remote.class_name in OBJECT_BY_NAME and remote.attributes["role"] == "object"
    assert remote.attributes["on_receptacle"] == f"{ROOM}/Couch"
    # People by their labels; structure that spells our own class in other words is that class
    # ("Floor": floor), and keeps no role of a thing to find.
    person = inst[f"{ROOM}/Person"]
    assert (person.class_name, person.attributes["label"]) == ("person", "woman")
    floor, wall = inst[f"{ROOM}/Floor"], inst[f"{ROOM}/Wall_N"]
    assert (floor.class_name, floor.attributes) == ("floor", {"label": "Floor", "role": "structure"})
    assert (wall.class_name, wall.attributes) == ("wall", {})
    # Every triangle carries its instance's (new) class id.
    for i in room.instances:
        assert (room.face_class[room.face_instance == i.id] == i.class_id).all()
        assert room.class_names[i.class_id] == i.class_name


def test_receptacles_get_viewpoints_facing_them_from_free_space(room):
    from vilabot_warp.scene.free_space import build_free_space

    grid = build_free_space(room, robot_radius_m=0.17, ignore_classes=("person",))
    receptacles = [i for i in room.instances if i.class_name in RECEPTACLE_BY_NAME]
    assert {i.prim.rsplit("/", 1)[1] for i in receptacles} == {"Table", "Couch", "Shelving", "Chair_1", "Chair_2"}
    for rec in receptacles:
        vps = rec.viewpoints_w
        assert len(vps) >= 10, rec.prim
        assert grid.is_free_w(vps[:, :2]).all()
        nearest = np.clip(vps[:, :2], rec.aabb_min[:2], rec.aabb_max[:2])
        gap = np.linalg.norm(vps[:, :2] - nearest, axis=1)
        assert (gap > 0).all() and (gap <= 0.9 + 1e-5).all()
        facing = np.arctan2(nearest[:, 1] - vps[:, 1], nearest[:, 0] - vps[:, 0])
        np.testing.assert_allclose(np.cos(vps[:, 2] - facing), 1.0, atol=1e-5)


def test_the_env_can_draw_object_and_person_episodes_there(room):
    from vilabot_warp.env.scene_index import SceneIndex
    from vilabot_warp.scene.free_space import build_free_space

    index = SceneIndex(room, build_free_space(room, robot_radius_m=0.17), 0)
    inst = by_prim(room)
    assert set(index.objects.tolist()) == {inst[f"{ROOM}/Apple"].id, inst[f"{ROOM}/RemoteControl"].id}
    assert index.object_on[inst[f"{ROOM}/Apple"].id] == inst[f"{ROOM}/Table"].id
    assert index.people.tolist() == [inst[f"{ROOM}/Person"].id]


def test_the_planner_sees_the_home_s_own_names(room):
    from vilabot_warp.planner.cli import scene_vocabulary

    objects, receptacles = scene_vocabulary(room)
    assert set(objects) == {"apple", "remote_control"}
    assert set(receptacles) == {"table", "couch", "horizontal_shelving", "chair"}


def test_a_home_of_ours_loads_unchanged():
    home = Path(__file__).resolve().parents[2] / "scenes_usd" / "homes" / "demo_home.usda"
    if not home.exists():
        pytest.skip("no committed demo home")
    with_roles, without = load_stage(home), load_stage(home, roles=False)
    assert with_roles.class_names == without.class_names
    for a, b in zip(with_roles.instances, without.instances):
        assert (a.class_name, a.attributes.keys()) == (b.class_name, b.attributes.keys())
        np.testing.assert_array_equal(a.viewpoints_w, b.viewpoints_w)
    np.testing.assert_array_equal(with_roles.face_class, without.face_class)


def test_the_shipped_segmenter_runs_there(tmp_path):
    """``--seg pred`` in a home from outside: its own labels come after the catalogue's classes,
    so the shipped segmenter (trained on the catalogue's) segments it in its own class ids."""
    import torch

    from vilabot_warp.env.config import EnvConfig
    from vilabot_warp.skills import make_env

    path = write_outside_living_room(tmp_path)
    env = make_env(EnvConfig(num_envs=1, scenes=(path.stem,), scenes_dir=str(tmp_path), segmentation="pred",
                             skill="find_obj"))
    names = env.segmenter.class_names
    assert len(env.world.caster.class_names) > len(names)
    assert env.world.caster.class_names[:len(names)] == names
    assert env.segmenter_vocabulary.shape == (1, len(names))
    for _ in range(3):
        env.step(torch.full((1,), env.action_names.index("turn_left"), dtype=torch.long))
        labels = env.class_image.numpy()
        assert labels.min() >= 0 and labels.max() < len(names)
        assert (labels[env.depth.numpy() > 0] > 0).any()  # it answers, not only "none"
