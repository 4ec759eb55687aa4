"""RayCaster against analytic boxes, the brute-force reference, and across backends."""

import numpy as np
import pytest

from vilabot_warp.errors import UserError
from vilabot_warp.scene.catalog import CLASS_NAMES
from vilabot_warp.sensors.box_scene import Box, box_scene, furnished_room, room_boxes
from vilabot_warp.sensors.camera import focal_px
from vilabot_warp.sensors.caster import RayCaster
from vilabot_warp.sensors.reference import reference_render
from vilabot_warp.sensors.types import CameraIntrinsics, CameraPoses, DynamicInstances

BACKENDS = ["warp", "taichi"]


def poses_of(eyes, yaws, pitches, scenes=None):
    eyes = np.asarray(eyes, np.float32).reshape(-1, 3)
    b = eyes.shape[0]
    return CameraPoses(eye_w=eyes, yaw=np.asarray(yaws, np.float32).reshape(b),
                       pitch=np.asarray(pitches, np.float32).reshape(b),
                       scene_index=np.zeros(b, np.int32) if scenes is None else np.asarray(scenes, np.int32))


def random_poses(rng, b, scenes=1):
    eyes = np.c_[rng.uniform(0.5, 5.5, b), rng.uniform(0.5, 4.5, b), rng.uniform(0.3, 1.6, b)]
    return poses_of(eyes, rng.uniform(-np.pi, np.pi, b), rng.uniform(-0.7, 0.3, b),
                    rng.integers(0, scenes, b))


@pytest.fixture(scope="module")
def rooms():
    return [furnished_room(0), furnished_room(1)]


@pytest.mark.parametrize("backend", BACKENDS)
def test_wall_at_distance_reads_distance_everywhere(backend):
    d = 2.5
    scene = box_scene([Box("wall", (d, -50.0, -50.0), (d + 0.2, 50.0, 50.0))])
    caster = RayCaster([scene], CameraIntrinsics(width=32, height=24, hfov_deg=60.0), backend=backend)
    out = caster.render(poses_of([0, 0, 1], [0], [0]))
    np.testing.assert_allclose(out.depth, d, atol=1e-5)
    assert (out.class_id == CLASS_NAMES.index("wall")).all() and (out.instance_id == 1).all()


@pytest.mark.parametrize("backend", BACKENDS)
def test_z_depth_is_not_ray_length_at_corners(backend):
    """A floor seen looking straight down: z-depth = height everywhere, ray length grows at corners."""
    intr = CameraIntrinsics(width=20, height=10, hfov_deg=70.0)
    scene = box_scene([Box("floor", (-20, -20, -1), (20, 20, 0))])
    out = RayCaster([scene], intr, backend=backend).render(poses_of([0, 0, 1.5], [0.3], [-np.pi / 2]))
    np.testing.assert_allclose(out.depth, 1.5, atol=1e-5)
    # Facing a wall yawed 30 degrees: z-depth at a pixel is its ray length x cos(angle to axis).
    yaw = np.deg2rad(30.0)
    wall = box_scene([Box("wall", (3.0, -50, -50), (3.1, 50, 50))])
    out = RayCaster([wall], intr, backend=backend).render(poses_of([0, 0, 0], [yaw], [0.1]))
    f = focal_px(intr)
    for r, c in [(0, 0), (0, 19), (9, 0), (9, 19)]:
        x = (c + 0.5 - 10) / f
        y = (r + 0.5 - 5) / f
        dc = np.array([1.0, -x, -y]) / np.linalg.norm([1.0, -x, -y])
        fwd = np.array([np.cos(yaw) * np.cos(0.1), np.sin(yaw) * np.cos(0.1), np.sin(0.1)])
        left = np.array([-np.sin(yaw), np.cos(yaw), 0.0])
        up = np.cross(fwd, left)
        ray = dc[0] * fwd + dc[1] * left + dc[2] * up
        length = 3.0 / ray[0]
        assert out.depth[0, r, c] == pytest.approx(length * dc[0], abs=1e-4)
        assert out.depth[0, r, c] < length - 1e-3


def test_image_orientation():
    """Row 0 is the top, column 0 the left: a box up-left of the axis shows in the top-left."""
    scene = box_scene([Box("wall", (5, -50, -50), (5.1, 50, 50)), Box("couch", (4, 0.3, 0.3), (4.2, 3, 3))])
    out = RayCaster([scene], CameraIntrinsics(width=40, height=30, hfov_deg=60), backend="warp").render(
        poses_of([0, 0, 0], [0], [0]))
    couch = out.class_id[0] == CLASS_NAMES.index("couch")
    rows, cols = np.nonzero(couch)
    assert couch.any() and rows.max() < 15 and cols.max() < 20


@pytest.mark.parametrize("backend", BACKENDS)
def test_max_range_and_miss_read_zero(backend):
    scene = box_scene([Box("wall", (4, -50, -50), (4.1, 50, 50))])
    out = RayCaster([scene], CameraIntrinsics(width=8, height=6, max_range_m=3.0), backend=backend).render(
        poses_of([[0, 0, 0], [0, 0, 0]], [0, np.pi], [0, 0]))
    assert (out.depth == 0).all() and (out.class_id == 0).all() and (out.instance_id == 0).all()


@pytest.mark.parametrize("backend", BACKENDS)
def test_matches_brute_force_reference_with_dynamic(backend, rooms):
    rng = np.random.default_rng(3)
    intr = CameraIntrinsics(width=24, height=18, hfov_deg=70.0)
    b = 6
    poses = random_poses(rng, b, scenes=2)
    movable = [[i.id for i in s.instances if i.class_name in ("person", "apple", "cup", "book")] for s in rooms]
    ids = np.zeros((b, 3), np.int32)
    for cam in range(b):
        choice = rng.choice(movable[poses.scene_index[cam]], 2, replace=False)
        ids[cam, : 1 + cam % 2] = choice[: 1 + cam % 2]
    motion = np.c_[rng.uniform(-1, 1, (b * 3, 2)), rng.uniform(0, 0.3, b * 3), rng.uniform(-3, 3, b * 3)]
    dyn = DynamicInstances(ids, motion.reshape(b, 3, 4).astype(np.float32))
    caster = RayCaster(rooms, intr, backend=backend)
    for dynamic in (None, dyn):
        out = caster.render(poses, dynamic, rgb=True)
        ref, _ = reference_render(rooms, intr, poses, dynamic)
        np.testing.assert_allclose(out.depth, ref.depth, atol=1e-4)
        np.testing.assert_array_equal(out.class_id, ref.class_id)
        np.testing.assert_array_equal(out.instance_id, ref.instance_id)
        assert out.rgb.shape == (b, 18, 24, 3) and out.rgb.dtype == np.uint8
        assert ((out.rgb.sum(-1) > 0) == (out.class_id > 0)).all()


@pytest.mark.parametrize("backend", BACKENDS)
def test_dynamic_person_moves_and_disappears(rooms, backend):
    scene = rooms[0]
    person = scene.instances_of_class("person")[0]
    intr = CameraIntrinsics(width=40, height=30, hfov_deg=60.0)
    caster = RayCaster([scene], intr, backend=backend)
    # Look along -x at the person from 2 m in front of them.
    cx, cy = 0.5 * (person.aabb_min[:2] + person.aabb_max[:2])
    pose = poses_of([cx - 2.0, cy, 1.0], [0.0], [0.0])
    seen = caster.render(pose).instance_id
    assert (seen == person.id).sum() > 50
    gone = caster.render(pose, DynamicInstances(np.array([[person.id]]), np.array([[[0, 0, -100, 0]]], np.float32)))
    assert (gone.instance_id == person.id).sum() == 0
    side = caster.render(pose, DynamicInstances(np.array([[person.id]]), np.array([[[0, 1.0, 0, 0]]], np.float32)))
    cols_home = np.nonzero((seen == person.id).any(axis=1)[0])[0]
    cols_moved = np.nonzero((side.instance_id == person.id).any(axis=1)[0])[0]
    assert cols_moved.size and cols_moved.mean() < cols_home.mean() - 3  # +y is to the camera's left


def test_backends_agree_on_larger_batch(rooms):
    rng = np.random.default_rng(7)
    intr = CameraIntrinsics(width=64, height=48)
    poses = random_poses(rng, 5, scenes=2)
    a = RayCaster(rooms, intr, backend="warp").render(poses, rgb=True)
    b = RayCaster(rooms, intr, backend="taichi").render(poses, rgb=True)
    np.testing.assert_allclose(a.depth, b.depth, atol=1e-4)
    np.testing.assert_array_equal(a.class_id, b.class_id)
    np.testing.assert_array_equal(a.instance_id, b.instance_id)
    # The texture is a function of the hit point, so depth that differs by 1e-4 m moves a few
    # pixels across a speckle or stripe edge; everywhere else the two agree to one level.
    diff = np.abs(a.rgb.astype(int) - b.rgb.astype(int)).max(-1)
    assert (diff <= 1).mean() > 0.99


def test_taichi_batch_split_over_threads_renders_every_row_once(rooms):
    # The Taichi kernel spreads packet rows over its loop (row_stride) so the CPU runtime's
    # 512-iteration blocks reach every core; each camera must still get exactly its own image.
    rng = np.random.default_rng(11)
    intr = CameraIntrinsics(width=40, height=24)
    caster = RayCaster(rooms, intr, backend="taichi")
    poses = random_poses(rng, 70, scenes=2)
    assert caster._impl.row_stride(1) > caster._impl.row_stride(70) > 1 == caster._impl.row_stride(4000)
    batch = caster.render(poses)
    for i in range(70):
        one = caster.render(poses_of(poses.eye_w[i], poses.yaw[i], poses.pitch[i], poses.scene_index[i:i + 1]))
        np.testing.assert_array_equal(batch.depth[i], one.depth[0])
        np.testing.assert_array_equal(batch.instance_id[i], one.instance_id[0])


def test_rgb_materials_are_per_instance_and_fixed():
    scene = box_scene([Box("wall", (3, -50, -50), (3.1, 0.0, 50)), Box("wall", (3, 0.0, -50), (3.1, 50, 50))])
    out = RayCaster([scene], CameraIntrinsics(width=20, height=10), backend="warp").render(
        poses_of([0, 0, 0], [0], [0]), rgb=True)
    left, right = out.rgb[0, 5, 2].astype(int), out.rgb[0, 5, 17].astype(int)
    assert out.instance_id[0, 5, 2] == 2 and out.instance_id[0, 5, 17] == 1
    assert np.abs(left - right).max() > 0  # same class, two instances: two materials (sensors/shading.py)
    again = RayCaster([scene], CameraIntrinsics(width=20, height=10), backend="warp").render(
        poses_of([0, 0, 0], [0], [0]), rgb=True)
    np.testing.assert_array_equal(out.rgb, again.rgb)


def test_bad_input_is_a_user_error(rooms):
    intr = CameraIntrinsics(width=8, height=6)
    with pytest.raises(UserError, match="backend"):
        RayCaster(rooms, intr, backend="optix")
    with pytest.raises(UserError, match="no triangles"):
        RayCaster([box_scene([])], intr, backend="warp")
    with pytest.raises(UserError, match="no scenes"):
        RayCaster([], intr, backend="warp")
    for w, h in [(0, 6), (8, 0), (641, 480), (640, 481)]:
        with pytest.raises(UserError, match="size"):
            RayCaster(rooms, CameraIntrinsics(width=w, height=h), backend="warp")
    other = box_scene(room_boxes(), class_names=("none", "unlabeled", "floor", "wall", "ceiling"))
    with pytest.raises(UserError, match="vocabulary"):
        RayCaster([rooms[0], other], intr, backend="warp")
    caster = RayCaster(rooms, intr, backend="warp")
    with pytest.raises(UserError, match="NaN"):
        caster.render(poses_of([np.nan, 0, 1], [0], [0]))
    with pytest.raises(UserError, match="scene_index"):
        caster.render(poses_of([1, 1, 1], [0], [0], scenes=[2]))
    wall = rooms[0].instances_of_class("wall")[0].id
    with pytest.raises(UserError, match="not a movable"):
        caster.render(poses_of([1, 1, 1], [0], [0]), DynamicInstances(np.array([[wall]]), np.zeros((1, 1, 4), np.float32)))


def test_backends_agree_on_a_generated_home():
    from vilabot_warp.scene.generator import generate_home

    home = generate_home("sensor_test", 0)
    rng = np.random.default_rng(11)
    lo, hi = home.bounds_w()
    b = 4
    poses = poses_of(np.c_[rng.uniform(lo[0] + 1, hi[0] - 1, b), rng.uniform(lo[1] + 1, hi[1] - 1, b),
                           np.full(b, 1.31)], rng.uniform(-np.pi, np.pi, b), rng.uniform(-0.5, 0.0, b))
    people = [i.id for i in home.instances_of_class("person")]
    dyn = None
    if people:
        ids = np.zeros((b, 1), np.int32)
        ids[:, 0] = people[0]
        dyn = DynamicInstances(ids, np.tile(np.array([[[0.4, -0.3, 0.0, 1.0]]], np.float32), (b, 1, 1)))
    intr = CameraIntrinsics(width=80, height=60)
    a = RayCaster([home], intr, backend="warp").render(poses, dyn)
    t = RayCaster([home], intr, backend="taichi").render(poses, dyn)
    np.testing.assert_allclose(a.depth, t.depth, atol=1e-4)
    # Coplanar faces (an object's base on a shelf board, say) may be told apart differently by
    # two tree walks exactly at a tie (measured up to 2.4e-4 between two BVHs); allow 5e-4.
    assert (a.instance_id != t.instance_id).mean() <= 5e-4
    assert (a.class_id != t.class_id).mean() <= 5e-4


def test_too_many_dynamic_slots_is_a_user_error(rooms):
    with pytest.raises(UserError, match="max_dynamic"):
        RayCaster(rooms, CameraIntrinsics(width=8, height=6), backend="warp", max_dynamic=17)
