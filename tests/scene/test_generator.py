"""The procedural home generator: determinism, rooms, objects on surfaces, people, reachability."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from vilabot_warp.scene import meshes
from vilabot_warp.scene.authoring_cli import (
    DEFAULT_SPLITS,
    SAMPLE_HOMES,
    build,
    default_splits,
    write_samples,
)
from vilabot_warp.scene.catalog import (
    ACTIVITY_POSTURE,
    OBJECT_BY_NAME,
    RECEPTACLE_BY_NAME,
    ROOM_BY_NAME,
)
from vilabot_warp.scene.free_space import build_free_space
from vilabot_warp.scene.generator import HomeConfig, generate_home, generate_layout, room_kind
from vilabot_warp.scene.usd_writer import home_usda_text

REPO = Path(__file__).resolve().parents[2]
NAMES = ("train_000", "train_001", "train_007", "test_000", "test_004", "demo_x")


@pytest.fixture(scope="module")
def homes():
    """name -> (layout, scene geometry, free-space grid, reachable cells)."""
    out = {}
    for name in NAMES:
        layout = generate_layout(name, 0)
        scene = layout.scene_geometry()
        grid = build_free_space(scene)
        reach = grid.reachable_from(scene.robot_start_region_w.mean(axis=0, keepdims=True))
        out[name] = (layout, scene, grid, reach)
    return out


def test_same_seed_same_bytes_other_seed_or_name_differs():
    a = home_usda_text(generate_layout("train_003", 5))
    b = home_usda_text(generate_layout("train_003", 5))
    assert a == b
    assert home_usda_text(generate_layout("train_003", 6)) != a
    assert home_usda_text(generate_layout("train_004", 5)) != a
    geo = generate_home("train_003", 5)
    np.testing.assert_array_equal(geo.vertices_w, generate_layout("train_003", 5).scene_geometry().vertices_w)


def test_committed_samples_match_the_generator(tmp_path):
    """scenes_usd/homes is what `vilabot scenes samples` writes today (regenerate when it fails)."""
    for path in write_samples(tmp_path):
        committed = REPO / "scenes_usd" / "homes" / path.name
        assert committed.read_bytes() == path.read_bytes(), f"regenerate: vilabot scenes samples ({path.name})"
    assert set(SAMPLE_HOMES) == {"demo_home", "test_000"}


def test_splits_file_lists_38_train_and_11_test_homes():
    data = json.loads(DEFAULT_SPLITS.read_text())
    assert data == default_splits()
    assert len(data["train"]) == 38 and len(data["test"]) == 11
    assert not set(data["train"]) & set(data["test"])


def test_rooms_kinds_and_tiling(homes):
    counts = set()
    for layout, scene, _, _ in homes.values():
        kinds = [r.kind for r in layout.rooms]
        counts.add(len(kinds))
        assert 4 <= len(kinds) <= 8
        assert "kitchen" in kinds and "living_room" in kinds
        assert set(kinds) <= set(ROOM_BY_NAME)
        assert all(room_kind(r.name) == r.kind for r in layout.rooms)
        classes = [i.class_name for i in scene.instances]
        assert "tv" in classes and "tv_stand" in classes and "couch" in classes
        # Rooms tile the house: areas add up to the bounding rectangle, no two overlap.
        lo = np.min([r.lo for r in layout.rooms], axis=0)
        hi = np.max([r.hi for r in layout.rooms], axis=0)
        areas = [(r.hi[0] - r.lo[0]) * (r.hi[1] - r.lo[1]) for r in layout.rooms]
        assert sum(areas) == pytest.approx(float(np.prod(hi - lo)), rel=1e-6)
        for a in layout.rooms:
            for b in layout.rooms:
                if a.index < b.index:
                    ox = min(a.hi[0], b.hi[0]) - max(a.lo[0], b.lo[0])
                    oy = min(a.hi[1], b.hi[1]) - max(a.lo[1], b.lo[1])
                    assert ox <= 1e-9 or oy <= 1e-9
        # Every room has its floor, and every required receptacle of its kind.
        for room in layout.rooms:
            assert f"/World/structure/floor_{room.name}" in [i.prim for i in scene.instances]
            here = {i.class_name for i in scene.instances if i.attributes.get("room") == room.name}
            required = set(ROOM_BY_NAME[room.kind].required)
            assert required <= here, (room.name, required - here)
        assert 15_000 <= scene.num_triangles <= 45_000
    assert len(counts) >= 2  # not always the same size


def _supporting_heights(scene, receptacle, x, y) -> np.ndarray:
    """Heights of the receptacle's triangles right under (x, y) (a vertical ray cast down)."""
    tri = scene.vertices_w[scene.triangles[scene.face_instance == receptacle.id]].astype(np.float64)
    a, b, c = tri[:, 0], tri[:, 1], tri[:, 2]
    det = (b[:, 1] - c[:, 1]) * (a[:, 0] - c[:, 0]) + (c[:, 0] - b[:, 0]) * (a[:, 1] - c[:, 1])
    ok = np.abs(det) > 1e-12
    det = np.where(ok, det, 1.0)
    l1 = ((b[:, 1] - c[:, 1]) * (x - c[:, 0]) + (c[:, 0] - b[:, 0]) * (y - c[:, 1])) / det
    l2 = ((c[:, 1] - a[:, 1]) * (x - c[:, 0]) + (a[:, 0] - c[:, 0]) * (y - c[:, 1])) / det
    l3 = 1.0 - l1 - l2
    inside = ok & (l1 >= -1e-9) & (l2 >= -1e-9) & (l3 >= -1e-9)
    z = l1 * a[:, 2] + l2 * b[:, 2] + l3 * c[:, 2]
    return z[inside]


def test_objects_rest_on_receptacle_surfaces_without_overlap(homes):
    for layout, scene, _, _ in homes.values():
        by_prim = {i.prim: i for i in scene.instances}
        objects = [i for i in scene.instances if i.class_name in OBJECT_BY_NAME]
        assert len(objects) >= 20
        for obj in objects:
            rec = by_prim[obj.attributes["on_receptacle"]]
            assert rec.class_name in OBJECT_BY_NAME[obj.class_name].found_on
            bottom = obj.aabb_min[2]
            assert min(abs(bottom - h) for h in RECEPTACLE_BY_NAME[rec.class_name].surface_heights) <= 1e-3
            assert bottom <= HomeConfig().max_object_surface_m + 1e-3  # within the lift's reach, below the camera
            assert np.all(obj.aabb_min[:2] >= rec.aabb_min[:2] - 1e-6)
            assert np.all(obj.aabb_max[:2] <= rec.aabb_max[:2] + 1e-6)
            # Not floating: the receptacle has a surface right under the object, at its bottom.
            cx, cy = (obj.aabb_min[:2] + obj.aabb_max[:2]) / 2
            under = _supporting_heights(scene, rec, cx, cy)
            assert np.any(np.abs(under - bottom) <= 1e-3), obj.prim
            # Nothing of the receptacle (a board above, a TV) pokes into the object.
            inner_lo, inner_hi = obj.aabb_min + 2e-3, obj.aabb_max - 2e-3
            for other in (rec, *[i for i in scene.instances if i.class_name == "tv"]):
                v = scene.vertices_w[np.unique(scene.triangles[scene.face_instance == other.id])]
                assert not np.any(np.all((v > inner_lo) & (v < inner_hi), axis=1)), (obj.prim, other.prim)
        lo = np.array([o.aabb_min for o in objects])
        hi = np.array([o.aabb_max for o in objects])
        overlap = np.all((lo[:, None] < hi[None] - 1e-4) & (lo[None] < hi[:, None] - 1e-4), axis=2)
        np.fill_diagonal(overlap, False)
        assert not overlap.any()


def test_people_have_activities_that_fit_their_room(homes):
    for layout, scene, _, _ in homes.values():
        people = scene.instances_of_class("person")
        assert 1 <= len(people) <= 3 and len(people) == layout.num_people
        rooms = {r.name: r for r in layout.rooms}
        grouped = {i.prim: i for i in layout.instances if i.grouped}
        for k, person in enumerate(people):
            room = rooms[person.attributes["room"]]
            activity = person.attributes["activity"]
            assert activity in ROOM_BY_NAME[room.kind].activities
            assert person.attributes["posture"] == ACTIVITY_POSTURE[activity]
            parts = {p.name for p in grouped[person.prim].parts}
            assert {"head", "torso", "left_upper_arm", "right_lower_arm", "left_upper_leg", "right_lower_leg"} <= parts
            anchor = scene.human_anchors_w[k]
            assert int(anchor[3]) == room.index
            assert person.aabb_min[0] <= anchor[0] <= person.aabb_max[0]
            assert person.aabb_min[1] <= anchor[1] <= person.aabb_max[1]
            assert 1.2 <= person.aabb_max[2] <= 1.9
        assert len(scene.human_anchors_w) > len(people)  # alternatives to walk to


def test_a_seated_person_sits_on_a_seat(homes):
    seated = 0
    for layout, scene, _, _ in homes.values():
        for k, person in enumerate(scene.instances_of_class("person")):
            if person.attributes["posture"] != "sitting":
                continue
            seated += 1
            x, y = scene.human_anchors_w[k][:2]
            seats = [i for i in scene.instances if i.class_name in ("couch", "armchair", "chair")
                     and i.aabb_min[0] <= x <= i.aabb_max[0] and i.aabb_min[1] <= y <= i.aabb_max[1]]
            assert len(seats) == 1
            pelvis = next(p for i in layout.instances if i.prim == person.prim for p in i.parts if p.name == "pelvis")
            seat_z = RECEPTACLE_BY_NAME[seats[0].class_name].surface_heights[0]
            assert pelvis.vertices[:, 2].min() >= seat_z - 1e-3
    assert seated >= 1


def test_viewpoints_and_people_are_reachable_from_the_start_region(homes):
    for layout, scene, grid, reach in homes.values():
        (x0, y0), (x1, y1) = scene.robot_start_region_w
        assert x1 > x0 and y1 > y0
        centre = scene.robot_start_region_w.mean(axis=0)
        assert grid.is_free_w(centre)
        start_room = [r for r in layout.rooms if r.lo[0] <= centre[0] <= r.hi[0] and r.lo[1] <= centre[1] <= r.hi[1]]
        assert start_room[0].kind in ("hallway", "living_room")
        receptacles = [i for i in scene.instances if i.class_name in RECEPTACLE_BY_NAME]
        assert len(receptacles) >= 8
        lo_d, hi_d = HomeConfig().viewpoint_near_m, HomeConfig().viewpoint_distance_m[1]
        rooms = {r.name: r for r in layout.rooms}
        for rec in receptacles:
            assert len(rec.viewpoints_w) >= 1, rec.prim
            room = rooms[rec.attributes["room"]]
            for x, y, yaw in rec.viewpoints_w:
                r, c = grid.world_to_cell(np.array([x, y]))
                assert reach[r, c], rec.prim
                assert room.lo[0] < x < room.hi[0] and room.lo[1] < y < room.hi[1]  # not through a wall
                dx = max(rec.aabb_min[0] - x, 0.0, x - rec.aabb_max[0])
                dy = max(rec.aabb_min[1] - y, 0.0, y - rec.aabb_max[1])
                assert lo_d - 1e-3 <= np.hypot(dx, dy) <= hi_d + 1e-3
                # Facing it: a ray along the yaw hits the receptacle's footprint.
                ts = np.linspace(0.0, hi_d + 0.05, 200)
                px, py = x + ts * np.cos(yaw), y + ts * np.sin(yaw)
                hit = ((px >= rec.aabb_min[0] - 1e-3) & (px <= rec.aabb_max[0] + 1e-3)
                       & (py >= rec.aabb_min[1] - 1e-3) & (py <= rec.aabb_max[1] + 1e-3))
                assert hit.any(), rec.prim
        # People: a cell within reach of each person's spot, reachable along a roomy route
        # (route_clearance_m from every obstacle), and a roomy-reachable viewpoint per receptacle.
        roomy = build_free_space(scene, robot_radius_m=HomeConfig().route_clearance_m)
        roomy_reach = roomy.reachable_from(scene.robot_start_region_w.mean(axis=0, keepdims=True))
        assert not np.any(roomy_reach & ~reach)
        cells = grid.cell_to_world(np.argwhere(roomy_reach))
        for a in scene.human_anchors_w[: layout.num_people]:
            assert np.hypot(cells[:, 0] - a[0], cells[:, 1] - a[1]).min() <= HomeConfig().person_reach_m
        for rec in receptacles:
            vp_cells = roomy.world_to_cell(np.asarray(rec.viewpoints_w)[:, :2])
            assert roomy_reach[vp_cells[:, 0], vp_cells[:, 1]].any(), rec.prim
        # Every room can be entered.
        for room in layout.rooms:
            (ix0, iy0), (ix1, iy1) = room.interior()
            assert np.any((cells[:, 0] > ix0) & (cells[:, 0] < ix1) & (cells[:, 1] > iy0) & (cells[:, 1] < iy1))


def test_walls_have_doorways_cut(homes):
    layout, _scene, grid, reach = homes["train_000"]
    assert layout.doors
    for door in layout.doors:
        x, y = door.center
        # The doorway is open: free and reachable right in it.
        r, c = grid.world_to_cell(np.array([x, y]))
        assert reach[r, c], door
        # And the wall is closed to the robot half a metre past each jamb.
        off = door.width / 2 + 0.5
        for s in (-1, 1):
            px, py = (x + s * off, y) if door.horizontal else (x, y + s * off)
            assert not grid.is_free_w(np.array([px, py]))


def test_door_frame_and_wall_meshes_are_closed():
    m = meshes.wall((0.0, 0.0), (5.0, 0.0), [(2.0, 1.0)])
    assert m.is_watertight and m.is_winding_consistent
    assert m.volume == pytest.approx(5.0 * 0.1 * 2.5 - 1.0 * 0.1 * 2.1, rel=1e-6)


def test_build_two_homes_on_one_or_two_workers_gives_the_same_files(tmp_path):
    splits = tmp_path / "splits.json"
    splits.write_text(json.dumps({"seed": 2, "train": ["train_a"], "test": ["test_a"]}))
    one = build(tmp_path / "one", "all", None, splits, workers=1, progress=False)
    two = build(tmp_path / "two", "all", None, splits, workers=2, progress=False)
    assert one == two and [h["name"] for h in one["homes"]] == ["train_a", "test_a"]
    for name in ("train_a", "test_a", "index"):
        ext = ".json" if name == "index" else ".usda"
        assert (tmp_path / "one" / f"{name}{ext}").read_bytes() == (tmp_path / "two" / f"{name}{ext}").read_bytes()
    row = one["homes"][0]
    assert row["people"] >= 1 and row["has_tv"] and row["triangles"] > 0
    # Round trip through the loader: what the index says is what the file holds.
    load_stage = pytest.importorskip("vilabot_warp.scene.usd_loader").load_stage
    loaded = load_stage(tmp_path / "one" / "train_a.usda")
    assert loaded.num_triangles == row["triangles"] and loaded.num_instances == row["instances"]
    assert len(loaded.instances_of_class("person")) == row["people"]
    expected = generate_home("train_a", 2)
    np.testing.assert_array_equal(loaded.vertices_w, expected.vertices_w)
    np.testing.assert_array_equal(loaded.face_instance, expected.face_instance)
    assert loaded.attributes == expected.attributes


def test_show_draws_a_top_down_png(tmp_path):
    from matplotlib.image import imread

    from vilabot_warp.cli import main

    out = tmp_path / "demo.png"
    assert main(["scenes", "show", str(REPO / "scenes_usd" / "homes" / "demo_home.usda"), "--out", str(out)]) == 0
    img = imread(out)
    assert img.shape[0] > 300 and img.shape[1] > 300
    # The free-space green (0.75, 0.93, 0.75) covers a good part of the picture.
    green = np.all(np.abs(img[..., :3] - np.array([0.75, 0.93, 0.75])) < 0.02, axis=-1)
    assert green.mean() > 0.1


def test_bad_input_is_one_line_and_exit_2(tmp_path, capsys):
    from vilabot_warp.cli import main

    assert main(["scenes", "show", str(tmp_path / "missing.usda"), "--out", str(tmp_path / "x.png")]) == 2
    bad = tmp_path / "splits.json"
    bad.write_text("{not json")
    assert main(["scenes", "build", "--out", str(tmp_path / "h"), "--splits", str(bad)]) == 2
    bad.write_text(json.dumps({"train": "train_000"}))
    assert main(["scenes", "build", "--out", str(tmp_path / "h"), "--splits", str(bad)]) == 2
    assert main(["scenes", "build", "--out", str(tmp_path / "h"), "--workers", "0"]) == 2
    assert main(["scenes", "build", "--out", str(bad)]) == 2  # a file, not a directory
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 5 and all(line.startswith("vilabot scenes: error:") for line in err)


def test_people_watching_tv_face_the_tv(homes):
    watching = 0
    for _, scene, _, _ in homes.values():
        stands = scene.instances_of_class("tv_stand")
        for k, person in enumerate(scene.instances_of_class("person")):
            if person.attributes["activity"] != "watching_tv":
                continue
            watching += 1
            x, y, yaw = scene.human_anchors_w[k][:3]
            to_tv = [(s.aabb_min[:2] + s.aabb_max[:2]) / 2 - (x, y) for s in stands]
            assert any(np.dot((np.cos(yaw), np.sin(yaw)), d) > 0.3 * np.linalg.norm(d) for d in to_tv)
    assert watching >= 1


def test_doors_join_adjacent_rooms_into_one_connected_home(homes):
    for layout, scene, _, _ in homes.values():
        doors = np.asarray(scene.attributes["doors"])
        bounds = np.asarray(scene.attributes["room_bounds"])
        assert len(doors) >= len(layout.rooms) - 1
        linked = {0}
        for _ in range(len(layout.rooms)):
            for x, y, a, b in doors:
                for i in (int(a), int(b)):  # the door lies on both rooms' boundaries
                    x0, y0, x1, y1 = bounds[i]
                    on_x = min(abs(x - x0), abs(x - x1)) < 1e-4 and y0 < y < y1
                    on_y = min(abs(y - y0), abs(y - y1)) < 1e-4 and x0 < x < x1
                    assert on_x or on_y
                if int(a) in linked or int(b) in linked:
                    linked |= {int(a), int(b)}
        assert linked == set(range(len(layout.rooms)))


def test_free_space_can_leave_people_out(homes):
    layout, scene, grid, _ = homes["train_000"]
    without = build_free_space(scene, ignore_classes=("person",))
    assert np.all(without.free >= grid.free)  # only more room
    for k in range(layout.num_people):
        x, y = scene.human_anchors_w[k][:2]
        person = scene.instances_of_class("person")[k]
        if person.attributes["posture"] != "sitting":  # a seated person's spot is on the seat
            assert without.is_free_w(np.array([x, y])) and not grid.is_free_w(np.array([x, y]))


def test_objects_keep_clear_of_people(homes):
    for _, scene, _, _ in homes.values():
        people = scene.instances_of_class("person")
        for obj in (i for i in scene.instances if i.class_name in OBJECT_BY_NAME):
            for p in people:
                apart = (np.any(obj.aabb_max[:2] <= p.aabb_min[:2]) or np.any(p.aabb_max[:2] <= obj.aabb_min[:2]))
                assert apart, (obj.prim, p.prim)


def test_val_split_is_the_last_train_homes_and_training_leaves_it_out():
    from vilabot_warp.eval.homes import VALIDATION_HOMES, split_scenes, training_homes

    train, seed = split_scenes("train")
    val, val_seed = split_scenes("val")
    assert val == train[-VALIDATION_HOMES:] and val_seed == seed  # generated as in train
    assert training_homes(16) == train[:16]  # the runs before the split are unchanged
    assert len(training_homes(64)) == len(train) - VALIDATION_HOMES
    assert not set(training_homes(64)) & set(val)
    assert training_homes(0) == train[:1]


def test_holdout_split_is_homes_of_no_split_from_the_same_seed():
    from vilabot_warp.eval.homes import HOLDOUT_HOMES, split_scenes

    train, seed = split_scenes("train")
    test, _ = split_scenes("test")
    holdout, holdout_seed = split_scenes("holdout")
    assert len(holdout) == HOLDOUT_HOMES == len(set(holdout)) and holdout_seed == seed
    assert not set(holdout) & (set(train) | set(test))
    # Generated homes of their own: the first is no train or test home's layout.
    from vilabot_warp.scene.generator import generate_home

    first = generate_home(holdout[0], seed)
    assert first.num_triangles > 0 and first.name == holdout[0]
