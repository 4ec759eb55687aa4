"""The Find skills' field teacher: each rule on a hand-made memory, and its bad input."""

from __future__ import annotations

import numpy as np
import pytest
import torch

from vilabot_warp.errors import UserError
from vilabot_warp.sensors.types import CameraIntrinsics
from vilabot_warp.skills.base import NAV_ACTIONS
from vilabot_warp.skills.learned.field_teacher import FieldTeacher
from vilabot_warp.skills.learned.memory import EgoMapMemory, MemoryConfig
from vilabot_warp.skills.learned.policy import memory_config

INTR = CameraIntrinsics(width=8, height=6, hfov_deg=42.0, max_range_m=10.0)
STOP, FORWARD, LEFT, RIGHT = (NAV_ACTIONS.index(a) for a in ("stop", "move_forward", "turn_left", "turn_right"))


def _setup(skill="find_per", channels=("person",), steps=50):
    mem = EgoMapMemory(1, channels, len(NAV_ACTIONS), INTR, memory_config(skill))
    teacher = FieldTeacher(skill, mem, NAV_ACTIONS)
    mem.steps[0] = steps
    w = mem.raw_fields.shape[-1]
    mem.field_origin[0] = (mem.map.half - w // 2 * mem.pool,) * 2  # the window centred on the start
    return mem, teacher


def _groups(mem, bearings, yaw=0.0, xy=(0.0, 0.0)):
    """The student's groups: the memory vector with ``bearings`` {field: degrees} (others unreachable)."""
    a, nf, b = mem.num_actions, 1 + len(mem.channels), mem.bearing_width
    vec = np.zeros((1, a + 3 + b * nf), np.float32)
    for f, deg in bearings.items():
        r = np.deg2rad(deg)
        vec[0, a + 3 + b * f: a + 6 + b * f] = (np.cos(r), np.sin(r), 1.0)
    proprio = np.array([[xy[0], xy[1], np.sin(yaw), np.cos(yaw), 0.0, 0.0]], np.float32)
    return {"memory": torch.from_numpy(vec), "proprio": torch.from_numpy(proprio)}


def _put_cells(mem, channel, points_xy):
    sem = mem.map.semantic.numpy()
    rc = mem.map.world_to_cell(np.asarray(points_xy, np.float64))
    sem[0, channel, rc[:, 0], rc[:, 1]] = 1
    mem.map.semantic.assign(sem)


def test_spins_first_then_turns_after_a_stall():
    mem, teacher = _setup(steps=3)
    assert int(teacher.act(_groups(mem, {0: 0.0}))[0]) == LEFT  # mapping the surroundings
    mem.steps[0] = 50
    assert int(teacher.act(_groups(mem, {0: 0.0}))[0]) == FORWARD
    mem.stalled[0] = True
    assert int(teacher.act(_groups(mem, {0: 0.0}))[0]) == LEFT


@pytest.mark.parametrize("deg, action", [(0.0, FORWARD), (5.0, FORWARD), (-5.0, FORWARD), (30.0, LEFT),
                                         (-30.0, RIGHT), (170.0, LEFT)])
def test_walks_the_frontier_bearing(deg, action):
    mem, teacher = _setup()
    assert int(teacher.act(_groups(mem, {0: deg}))[0]) == action


def test_the_target_field_comes_before_the_frontier():
    mem, teacher = _setup()
    _put_cells(mem, 0, [(3.0, 3.0)])  # a person seen far off
    assert int(teacher.act(_groups(mem, {0: 40.0, 1: -40.0}))[0]) == RIGHT  # the person's field, not the frontier's


@pytest.mark.parametrize("person_xy, yaw, action", [
    ((0.6, 0.0), 0.0, STOP),  # 0.6 m ahead, faced
    ((0.0, 0.6), 0.0, LEFT),  # to the left: face first
    ((0.0, -0.6), 0.0, RIGHT),
    ((0.0, 0.6), np.pi / 2, STOP),  # ahead of a robot facing +y
])
def test_faces_then_stops_near_the_person(person_xy, yaw, action):
    mem, teacher = _setup()
    _put_cells(mem, 0, [person_xy])
    assert int(teacher.act(_groups(mem, {0: 90.0}, yaw=yaw))[0]) == action


def test_closes_in_inside_the_goal_region_and_stops_when_blocked():
    """0.9 m from the person's seen centroid (past stop_m), inside the person field's goal region:
    walk at them; once a forward step stalls there (their body, a chair), face and stop."""
    mem, teacher = _setup()
    _put_cells(mem, 0, [(0.9, 0.0)])
    w = mem.raw_fields.shape[-1]
    mem.raw_fields[0, 1] = np.full((w, w), np.inf)
    mem.raw_fields[0, 1, w // 2 - 2:w // 2 + 2, w // 2 - 2:w // 2 + 2] = 0.0  # the robot's cells: goal region
    assert int(teacher.act(_groups(mem, {0: 90.0, 1: 90.0}))[0]) == FORWARD  # at the person, not the bearings
    mem.stalled[0] = True
    assert int(teacher.act(_groups(mem, {0: 90.0, 1: 90.0}))[0]) == STOP
    _put_cells(mem, 0, [(0.9, 0.9)])  # the centroid now 22 degrees to the left: face it first
    assert int(teacher.act(_groups(mem, {0: 90.0, 1: 90.0}))[0]) == LEFT


def test_gives_up_after_the_exhausted_turns():
    mem, teacher = _setup()
    turns = [int(teacher.act(_groups(mem, {}))[0]) for _ in range(teacher.config.exhausted_turns + 1)]
    assert turns[:-1] == [LEFT] * teacher.config.exhausted_turns and turns[-1] == STOP
    teacher.reset([0])
    assert int(teacher.act(_groups(mem, {}))[0]) == LEFT


def test_find_obj_needs_the_object_on_a_start_receptacle():
    channels = ("goal_object", "start_receptacle")
    mem, teacher = _setup("find_obj", channels)
    _put_cells(mem, 0, [(0.5, 0.0)])  # an object ahead, no receptacle under it: not the target
    assert int(teacher.act(_groups(mem, {0: -60.0}))[0]) == RIGHT  # so it explores
    _put_cells(mem, 1, [(0.55, 0.0), (0.6, 0.05)])  # now on a start receptacle, 0.5 m off: stop
    assert int(teacher.act(_groups(mem, {0: -60.0}))[0]) == STOP


def test_find_obj_turns_to_a_receptacle_still_to_look_at():
    """A start receptacle 1 m to the left, not looked at: turn to it before the frontier; once it
    is looked at, or when it lies 2 m off (past inspect_stand_m + inspect_cluster_m), the frontier."""
    channels = ("goal_object", "start_receptacle")
    mem, teacher = _setup("find_obj", channels)
    _put_cells(mem, 1, [(0.0, 1.0)])
    assert int(teacher.act(_groups(mem, {0: -60.0}))[0]) == LEFT
    assert int(teacher.act(_groups(mem, {0: -60.0}, yaw=np.pi / 2))[0]) == RIGHT  # faced: on to the frontier
    mem.inspected[0] = mem.pending(0)
    assert int(teacher.act(_groups(mem, {0: -60.0}))[0]) == RIGHT
    mem2, teacher2 = _setup("find_obj", channels)
    _put_cells(mem2, 1, [(0.0, 2.0)])
    assert int(teacher2.act(_groups(mem2, {0: -60.0}))[0]) == RIGHT


def test_bad_input_is_one_clear_error():
    mem = EgoMapMemory(1, ("person",), len(NAV_ACTIONS), INTR, memory_config("find_per"))
    with pytest.raises(UserError, match="Find skills"):
        FieldTeacher("pick_obj", mem, NAV_ACTIONS)
    with pytest.raises(UserError, match="look-ahead"):
        FieldTeacher("find_per", EgoMapMemory(1, ("person",), 4, INTR, MemoryConfig()), NAV_ACTIONS)
    with pytest.raises(UserError, match="no 'target_receptacle'"):
        FieldTeacher("find_tar", mem, NAV_ACTIONS)


def test_skill_eval_refuses_the_field_teacher_for_other_skills():
    from vilabot_warp.eval.skill_eval import check_request

    with pytest.raises(UserError, match="place_obj only, not pick_obj"):
        check_request("pick_obj", "field-teacher", "gt", "auto")
    assert check_request("find_tar", "field-teacher", "gt", "auto") is None
    assert check_request("gaze_at_obj", "field-teacher", "gt", "auto") is None  # the aim teacher
    assert check_request("place_obj", "field-teacher", "gt", "auto") is None  # the classical tests


@pytest.mark.parametrize("skill", ["find_per", "find_obj", "find_tar"])
def test_student_memory_shares_the_teachers_figures(skill):
    """The walk band the student is given is the teacher's walk test, and FindObj's goal field
    keeps the objects the teacher counts as on a start receptacle."""
    from vilabot_warp.skills.learned.field_teacher import default_config
    from vilabot_warp.skills.learned.policy import memory_config

    from vilabot_warp.skills.learned.field_teacher import TARGETS

    memory, teacher = memory_config(skill), default_config(skill)
    assert memory.walk_band_rad == pytest.approx(teacher.heading_tol_rad)
    assert memory.target_channel == TARGETS[skill][0]
    if skill == "find_obj":
        assert memory.goal_on == ("goal_object", "start_receptacle")
    else:
        assert memory.goal_on is None


def test_refuses_a_memory_without_its_target():
    import dataclasses

    config = dataclasses.replace(memory_config("find_per"), target_channel=None)
    with pytest.raises(UserError, match="target_channel"):
        FieldTeacher("find_per", EgoMapMemory(1, ("person",), 4, INTR, config), NAV_ACTIONS)


def _flags(mem, xy=(0.0, 0.0), yaw=0.0):
    rc = mem.map.world_to_cell(np.array([xy], np.float64))
    return mem._decision_flags(np.array([xy], np.float64), np.array([yaw]), rc).numpy()[0].tolist()


@pytest.mark.parametrize("skill", ["find_per", "find_obj", "find_tar"])
def test_the_memory_gives_the_teachers_tests_with_its_thresholds(skill):
    from vilabot_warp.skills.learned.field_teacher import default_config

    cfg, teacher = memory_config(skill), default_config(skill)
    assert cfg.decision_flags and not MemoryConfig().decision_flags  # off for the checkpoints before it
    assert (cfg.flag_spin_steps, cfg.flag_stop_m, cfg.flag_face_rad, cfg.flag_goal_field_m) == \
        (teacher.spin_steps, teacher.stop_m, teacher.face_tol_rad, teacher.goal_field_m)
    assert cfg.flag_stop_to_centre == (skill == "find_per")


def test_decision_flags_decide_as_the_teacher_does():
    """FindObj: a goal object on a start receptacle, a receptacle still to look at; at each pose
    the flags say what the teacher's rules test (spin, near, side at its 12-degree face tolerance,
    the receptacle within inspect_stand_m + inspect_cluster_m), and the teacher acts on them."""
    channels = ("goal_object", "start_receptacle")
    mem, teacher = _setup("find_obj", channels, steps=3)
    assert _flags(mem) == [1.0, 0, 0, 0, 0, 0]  # spinning, nothing mapped
    mem.steps[0] = 50
    _put_cells(mem, 0, [(0.5, 0.0)])
    _put_cells(mem, 1, [(0.55, 0.0)])  # the object 0.5 m ahead, on a start receptacle
    w = mem.raw_fields.shape[-1]
    mem.raw_fields[0] = np.inf  # nowhere in a goal region
    near_cell = mem.pending_summary(0, np.zeros(2))[0]
    # ahead (faced, near), 11 degrees off (still faced), 13 degrees off (turn), 0.7 m off (not near)
    assert _flags(mem)[:4] == [0.0, 1.0, 0.0, 0.0]
    assert int(teacher.act(_groups(mem, {0: -60.0}))[0]) == STOP
    assert _flags(mem, yaw=np.deg2rad(11.0))[3] == 0.0
    assert _flags(mem, yaw=np.deg2rad(-13.0))[3] == 1.0  # the object is to the left of the camera
    assert int(teacher.act(_groups(mem, {0: -60.0}, yaw=np.deg2rad(-13.0)))[0]) == LEFT
    assert _flags(mem, xy=(-0.25, 0.0))[1] == 0.0  # 0.75 m: past stop_m 0.6
    mem.raw_fields[0, 1, w // 2 - 2:w // 2 + 2, w // 2 - 2:w // 2 + 2] = 0.0
    assert _flags(mem)[2] == 1.0  # now inside the goal object's region
    # The receptacle cell is still to be looked at: near within 1.2 m, on which side.
    assert near_cell == pytest.approx(0.55, abs=0.05)
    assert _flags(mem)[4:] == [1.0, 0.0]
    assert _flags(mem, xy=(0.0, 1.2))[4:] == [0.0, -1.0]  # 1.33 m off, to the right of a +x heading
    mem.inspected[0] = mem.pending(0)
    assert _flags(mem)[4:] == [0.0, 0.0]


def test_the_teacher_refuses_a_memory_whose_flags_disagree():
    import dataclasses

    cfg = dataclasses.replace(memory_config("find_per"), flag_stop_m=0.9)
    with pytest.raises(UserError, match="decision flags"):
        FieldTeacher("find_per", EgoMapMemory(1, ("person",), len(NAV_ACTIONS), INTR, cfg), NAV_ACTIONS)
