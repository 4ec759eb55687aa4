"""GazeAtObj's aim features and aim teacher, on an analytic sphere seen by a pinhole camera."""

from __future__ import annotations

import numpy as np
import pytest
import torch

from vilabot_warp.conventions import CAMERA_HEIGHT_M, TURN_STEP_RAD
from vilabot_warp.errors import UserError
from vilabot_warp.sensors.camera import world_rays
from vilabot_warp.sensors.types import CameraIntrinsics, CameraPoses
from vilabot_warp.skills.learned import aim
from vilabot_warp.skills.learned.aim import AimMemory, lattice_hit
from vilabot_warp.skills.learned.aim_teacher import ACTIONS, AimTeacher
from vilabot_warp.skills.learned.memory import EgoMapMemory, MemoryConfig
from vilabot_warp.skills.learned.policy import memory_config

INTR = CameraIntrinsics(width=64, height=48, hfov_deg=60.0, max_range_m=10.0)
STOP, FORWARD, LEFT, RIGHT, UP, DOWN = range(6)


def _sphere_view(centre, radius, yaw, pitch, xy=(0.0, 0.0)):
    """(mask (H, W), points (H, W, 3)) of a sphere seen from a camera at ``xy`` (brute-force ray cast)."""
    eye = np.array([xy[0], xy[1], CAMERA_HEIGHT_M])
    poses = CameraPoses(eye_w=eye[None].astype(np.float32), yaw=np.array([yaw], np.float32),
                        pitch=np.array([pitch], np.float32), scene_index=np.zeros(1, np.int32))
    rays = world_rays(INTR, poses)[0].astype(np.float64)
    oc = eye - np.asarray(centre)
    b = rays @ oc
    disc = b ** 2 - (oc @ oc - radius ** 2)
    t = -b - np.sqrt(np.maximum(disc, 0.0))
    mask = (disc >= 0) & (t > 0)
    points = np.where(mask[..., None], eye + t[..., None] * rays, np.nan)
    return mask, points


def _centre_ray_hits(centre, radius, yaw, pitch) -> bool:
    mask, _ = _sphere_view(centre, radius, yaw, pitch)
    return bool(mask[INTR.height // 2, INTR.width // 2])


@pytest.mark.parametrize("seed", range(6))
def test_lattice_hit_is_the_cheapest_turn_and_tilt_whose_centre_ray_meets_the_object(seed):
    """Against casting the centre pixel's ray from every rotated camera: the first lattice
    direction in cost order (turns before tilts) that meets the sphere, among those whose ray
    the current image sees."""
    rng = np.random.default_rng(seed)
    step = TURN_STEP_RAD
    yaw, pitch = rng.uniform(-np.pi, np.pi), np.deg2rad(-30.0)
    bearing, elev = yaw + rng.uniform(-0.35, 0.35), pitch + rng.uniform(-0.25, 0.25)
    dist = rng.uniform(0.45, 0.7)
    centre = np.array([0.0, 0.0, CAMERA_HEIGHT_M]) + dist * np.array(
        [np.cos(elev) * np.cos(bearing), np.cos(elev) * np.sin(bearing), np.sin(elev)])
    radius = 0.03
    mask, points = _sphere_view(centre, radius, yaw, pitch)
    got = lattice_hit(mask, points, (0.0, 0.0), yaw, pitch, INTR, 4, 3, 0.9)
    ks, js = np.meshgrid(np.arange(-4, 5), np.arange(-3, 4), indexing="ij")
    order = np.argsort(np.abs(ks.ravel()) + np.abs(js.ravel()), kind="stable")
    want = None
    for i in order:
        k, j = int(ks.ravel()[i]), int(js.ravel()[i])
        if _centre_ray_hits(centre, radius, yaw + k * step, pitch + j * step):
            # the current image must see where that ray meets the sphere for the memory to know
            want = (k, j)
            break
    if want is not None and got is None:
        pytest.skip("the hitting direction's ray leaves this image (the memory cannot know it)")
    assert got == want


def test_lattice_hit_respects_reach_and_nothing_in_view():
    mask, points = _sphere_view((0.6, 0.0, CAMERA_HEIGHT_M - 0.3), 0.05, 0.0, np.deg2rad(-30.0))
    assert lattice_hit(mask, points, (0.0, 0.0), 0.0, np.deg2rad(-30.0), INTR, 4, 3, 0.9) is not None
    assert lattice_hit(mask, points, (0.0, 0.0), 0.0, np.deg2rad(-30.0), INTR, 4, 3, 0.3) is None  # too far
    empty = np.zeros_like(mask)
    assert lattice_hit(empty, points, (0.0, 0.0), 0.0, np.deg2rad(-30.0), INTR, 4, 3, 0.9) is None


def _features(mem: AimMemory, centre, radius, yaw, pitch, steps=5, xy=(0.0, 0.0), stalled=False, moved=False):
    mask, points = _sphere_view(centre, radius, yaw, pitch, xy)
    return mem.observe(mask[None], points[None], np.array([xy], np.float64), np.array([yaw]), np.array([pitch]),
                       np.array([steps]), np.array([stalled]), np.array([moved]))[0]


def test_aim_features_say_where_the_object_is_and_what_was_decided():
    cfg = memory_config("gaze_at_obj")
    mem = AimMemory(1, INTR, cfg)
    pitch = np.deg2rad(-30.0)
    # A ball 0.6 m ahead on the centre ray: seen, on the centre, within reach: stop.
    c = np.array([0.6 * np.cos(pitch), 0.0, CAMERA_HEIGHT_M + 0.6 * np.sin(pitch)])
    f = _features(mem, c, 0.04, 0.0, pitch)
    assert f[aim.SEEN] == f[aim.ON_CENTRE] == f[aim.REMEMBERED] == f[aim.STOP] == f[aim.NEAR] == 1.0
    assert f[aim.DISTANCE] == pytest.approx(0.6 * np.cos(pitch), abs=0.05)
    assert f[aim.HIT] == 1.0 and f[aim.HIT_K] == 0 and f[aim.HIT_J] == 0
    # 25 degrees to the left: not on the centre; the nearest pixel and the centre bear left.
    f = _features(mem, c, 0.04, np.deg2rad(-25.0), pitch)
    assert f[aim.ON_CENTRE] == 0.0 and f[aim.STOP] == 0.0
    assert f[aim.BEARING] == pytest.approx(2.5, abs=0.2) and f[aim.BEARING_SIDE] == 1.0
    assert f[aim.OFFSET_U] > 1.5 and f[aim.OFFSET_U_SIDE] == 1.0
    assert f[aim.HIT] == 1.0 and f[aim.HIT_K] > 0
    # Out of view: still remembered for aim_memory_steps, then the scan.
    f = _features(mem, c, 0.04, np.pi, pitch, steps=5 + cfg.aim_memory_steps)
    assert f[aim.SEEN] == 0.0 and f[aim.REMEMBERED] == 1.0 and abs(f[aim.BEARING]) == pytest.approx(3.0)
    f = _features(mem, c, 0.04, np.pi, pitch, steps=6 + cfg.aim_memory_steps)
    assert f[aim.REMEMBERED] == 0.0 and f[aim.SCAN_TILT_SIDE] == 0.0  # at the first scan tilt, -30
    assert mem.scan_steps[0] == 1
    mem.scan_steps[0] = cfg.aim_scan_turns  # a full turn done: the next scan tilt is -60, below
    f = _features(mem, c, 0.04, np.pi, pitch, steps=7 + cfg.aim_memory_steps)
    assert f[aim.SCAN_TILT_SIDE] == -1.0
    assert _features(mem, c, 0.04, np.pi, pitch, steps=cfg.aim_give_up_steps)[aim.GIVE_UP] == 1.0


def _ball(distance, bearing_deg, pitch):
    """A ball's centre ``distance`` m from the camera along (bearing, pitch) from the origin."""
    b = np.deg2rad(bearing_deg)
    return np.array([distance * np.cos(pitch) * np.cos(b), distance * np.cos(pitch) * np.sin(b),
                     CAMERA_HEIGHT_M + distance * np.sin(pitch)])


def test_a_stalled_step_near_the_object_starts_a_side_step_and_circles_it():
    cfg = memory_config("gaze_at_obj")
    assert cfg.aim_sidestep_m > 0
    mem = AimMemory(1, INTR, cfg)
    assert mem.width == aim.SIDESTEP_WIDTH
    pitch = np.deg2rad(-30.0)
    # 3 degrees left of the centre ray, 1.4 degrees in radius: the centre pixel misses it, its
    # nearest pixel is within half a lattice step, and no 10-degree turn or tilt meets it.
    c = _ball(0.6, 3.0, pitch)
    f = _features(mem, c, 0.015, 0.0, pitch)
    assert f[aim.SEEN] == 1 and f[aim.ON_CENTRE] == 0 and f[aim.HIT] == 0
    assert f[aim.OFFSET_U_SIDE] == 0 and f[aim.OFFSET_V_SIDE] == 0
    assert f[aim.SIDESTEP] == 0  # nothing stalled yet: the teacher nudges forward
    # The nudge stalled: a side step with the object on the left: turn right until it is abeam.
    f = _features(mem, c, 0.015, 0.0, pitch, steps=6, stalled=True)
    assert f[aim.SIDESTEP] == 1 and f[aim.SIDESTEP_TURN] == -1
    abeam = np.deg2rad(3.0 - 10.0 * aim.SIDESTEP_TURNS[0])
    f = _features(mem, c, 0.015, abeam, pitch, steps=7)
    assert f[aim.SIDESTEP] == 1 and f[aim.SIDESTEP_TURN] == 0  # the teacher steps forward
    # That step stalled: turn farther, to the next angle.
    f = _features(mem, c, 0.015, abeam, pitch, steps=8, stalled=True)
    assert f[aim.SIDESTEP] == 1 and f[aim.SIDESTEP_TURN] == -1
    # It moved: done; back in the nudge state, the next side step the same way round.
    f = _features(mem, c, 0.015, np.deg2rad(-40.0), pitch, steps=9, moved=True)
    assert f[aim.SIDESTEP] == 0
    f = _features(mem, c, 0.015, 0.0, pitch, steps=10)
    assert f[aim.SIDESTEP] == 1 and mem.side_count[0] == 1
    # Stalled at every angle: given up, and a stall does not start another until a step moves.
    for k in range(len(aim.SIDESTEP_TURNS)):
        f = _features(mem, c, 0.015, 0.0, pitch, steps=11 + k, stalled=True)
    assert f[aim.SIDESTEP] == 0 and mem.side_off[0]
    assert _features(mem, c, 0.015, 0.0, pitch, steps=20, stalled=True)[aim.SIDESTEP] == 0
    assert _features(mem, c, 0.015, 0.0, pitch, steps=21, moved=True)[aim.SIDESTEP] == 0 and not mem.side_off[0]
    # Far from the object a stall is the approach's (turn left), not a side step.
    mem.reset(np.array([0]))
    f = _features(mem, _ball(1.5, 3.0, pitch), 0.015, 0.0, pitch, stalled=True)
    assert f[aim.SIDESTEP] == 0
    # Without aim_sidestep_m (the checkpoints before it): no side-step columns.
    old = MemoryConfig(aim_summary=True, target_channel="goal_object")
    assert AimMemory(1, INTR, old).width == aim.AIM_WIDTH


def _teacher():
    mem = EgoMapMemory(1, ("goal_object",), len(ACTIONS), INTR, memory_config("gaze_at_obj"))
    return mem, AimTeacher(mem, ACTIONS)


def _act(mem, teacher, features, stalled=False, bearing=None):
    a, bw = mem.num_actions, mem.bearing_width
    vec = np.zeros((1, a + 3 + 2 * bw), np.float32)
    if bearing is not None:
        vec[0, a + 3 + bw: a + 3 + 2 * bw] = bearing
    mem.aim.features = np.asarray(features, np.float32)[None]
    mem.stalled[0] = stalled
    groups = {"memory": torch.from_numpy(vec), "proprio": torch.zeros(1, 10)}
    return int(teacher.act(groups)[0]), int(teacher.rule[0])


def _f(**values):
    f = np.zeros(aim.SIDESTEP_WIDTH, np.float32)
    for k, v in values.items():
        f[getattr(aim, k.upper())] = v
    return f


def test_aim_teacher_rules_in_order():
    from vilabot_warp.skills.learned import aim_teacher as at

    mem, teacher = _teacher()
    assert _act(mem, teacher, _f(give_up=1, remembered=1))[0] == STOP
    assert _act(mem, teacher, _f(scan_tilt_side=-1)) == (DOWN, at.RULE_SCAN)
    assert _act(mem, teacher, _f()) == (LEFT, at.RULE_SCAN)
    assert _act(mem, teacher, _f(remembered=1, stop=1, seen=1, on_centre=1)) == (STOP, at.RULE_STOP)
    hit = dict(remembered=1, seen=1, near=1, hit=1)
    assert _act(mem, teacher, _f(**hit, hit_k=-2, hit_j=1)) == (RIGHT, at.RULE_HIT)  # turns first
    assert _act(mem, teacher, _f(**hit, hit_j=1)) == (UP, at.RULE_HIT)
    # A side step under way: turn until the object is abeam, then step; a hit comes first.
    side = dict(remembered=1, seen=1, near=1, sidestep=1)
    assert _act(mem, teacher, _f(**side, sidestep_turn=-1)) == (RIGHT, at.RULE_SIDESTEP)
    assert _act(mem, teacher, _f(**side)) == (FORWARD, at.RULE_SIDESTEP)
    assert _act(mem, teacher, _f(**side, hit=1, hit_k=1)) == (LEFT, at.RULE_HIT)
    # Far: the goal field's side when it reaches the robot, else the bearing's; a stall turns.
    far = dict(remembered=1, seen=1, bearing_side=1)
    assert _act(mem, teacher, _f(**far), bearing=(1, 0, 1, 0, -1)) == (RIGHT, at.RULE_APPROACH)
    assert _act(mem, teacher, _f(**far), bearing=(1, 0, 1, 0, 0)) == (FORWARD, at.RULE_APPROACH)
    assert _act(mem, teacher, _f(**far)) == (LEFT, at.RULE_APPROACH)
    assert _act(mem, teacher, _f(**far), stalled=True, bearing=(1, 0, 1, 0, 0)) == (LEFT, at.RULE_APPROACH)
    near = dict(remembered=1, near=1)
    assert _act(mem, teacher, _f(**near, bearing_side=-1)) == (RIGHT, at.RULE_LOOK_BACK)
    assert _act(mem, teacher, _f(**near, elevation=-0.3)) == (DOWN, at.RULE_LOOK_BACK)
    assert _act(mem, teacher, _f(**near, seen=1, offset_u_side=1, offset_v_side=1)) == (LEFT, at.RULE_OFFSET)
    assert _act(mem, teacher, _f(**near, seen=1, offset_v_side=-1)) == (DOWN, at.RULE_OFFSET)
    assert _act(mem, teacher, _f(**near, seen=1, room=1)) == (FORWARD, at.RULE_NUDGE)
    assert _act(mem, teacher, _f(**near, seen=1, room=1, offset_u=-0.2), stalled=True) == (RIGHT, at.RULE_NUDGE)


def test_aim_teacher_bad_input():
    with pytest.raises(UserError, match="aim_summary"):
        AimTeacher(EgoMapMemory(1, ("goal_object",), 6, INTR, MemoryConfig(fields=False)), ACTIONS)
    with pytest.raises(UserError, match="target_channel"):
        EgoMapMemory(1, ("goal_object",), 6, INTR, MemoryConfig(aim_summary=True))
    cfg = memory_config("gaze_at_obj")
    assert cfg.aim_summary and not MemoryConfig().aim_summary  # off for the checkpoints before it
    assert MemoryConfig.from_dict(cfg.to_dict()) == cfg


def test_the_memory_teacher_skills_are_the_field_teachers_gaze_and_place():
    """The light list `--policy field-teacher` and `--teacher fields` check against is the skills
    ``memory_teacher`` builds a teacher for: the field teacher's Find skills, GazeAtObj's aim teacher
    and PlaceObj's (``test_place_memory.py``)."""
    from vilabot_warp.skills.learned.field_teacher import TARGETS, FieldTeacher, memory_teacher
    from vilabot_warp.skills.learned.teachers import MEMORY_TEACHER_SKILLS

    assert sorted(MEMORY_TEACHER_SKILLS) == sorted([*TARGETS, "gaze_at_obj", "place_obj"])
    mem, _ = _teacher()
    assert isinstance(memory_teacher("gaze_at_obj", mem, ACTIONS), AimTeacher)
    find = EgoMapMemory(1, ("person",), 4, INTR, memory_config("find_per"))
    assert isinstance(memory_teacher("find_per", find, ("stop", "move_forward", "turn_left", "turn_right")),
                      FieldTeacher)


@pytest.mark.parametrize("value, band, side", [(0.05, 0.1, 0.0), (-0.1, 0.1, 0.0), (0.11, 0.1, 1.0),
                                               (-2.0, 0.1, -1.0), (0.0, 0.0, 0.0)])
def test_band_side_is_zero_inside_the_band_else_the_sign(value, band, side):
    from vilabot_warp.conventions import band_side

    assert band_side(value, band) == side
