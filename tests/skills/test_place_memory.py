"""PlaceObj's learned memory (``skills/learned/place.py``): the classical controller's tests handed
to the student, and the teacher that decides from them.

The teacher must be the classical controller, step for step, however the episode is driven (the
student's actions are what the memory is told), and ``place_rule`` must be the controller's
order of rules."""

from __future__ import annotations

import numpy as np
import pytest

from tests.skills.test_classical import INTR, _table_view
from tests.skills.test_place_controller import NAMES, _controller, _obs
from vilabot_warp.errors import UserError
from vilabot_warp.skills.classical import place
from vilabot_warp.skills.learned.memory import EgoMapMemory, MemoryConfig
from vilabot_warp.skills.learned.place import PLACE_WIDTH, PlaceTeacher
from vilabot_warp.skills.learned.policy import memory_config

CHANNELS = ("target_receptacle", "person")
A = {name: i for i, name in enumerate(NAMES)}


def _memory():
    mem = EgoMapMemory(1, CHANNELS, len(NAMES), INTR, memory_config("place_obj"), NAMES)
    mem.reset([0])
    return mem


def _episode():
    """(obs, action taken) pairs: a low table's edge search, a look back up, then lifting with the
    target hidden by the raised object, a refused extend, and a turn the controller did not ask for."""
    seen, lower = float(np.deg2rad(-30.0)), float(np.deg2rad(-40.0))
    depth, mask = _table_view(0.5, seen)
    low_depth, low_mask = _table_view(0.5, float(np.deg2rad(-50.0)))
    empty = np.zeros_like(mask)
    far_depth, far_mask = _table_view(1.0, seen)
    return [
        (_obs(depth, mask, seen), "tilt_down"),
        (_obs(depth, empty, lower), "tilt_up"),
        (_obs(depth, mask, seen), "turn_right"),  # a student's turn: the memory hears of it
        (_obs(low_depth, low_mask, float(np.deg2rad(-50.0)), lift=0.3), "lift_up"),
        (_obs(low_depth, empty, float(np.deg2rad(-50.0)), lift=0.4), "lift_up"),
        (_obs(low_depth, empty, float(np.deg2rad(-50.0)), lift=0.55), "extend"),
        (_obs(low_depth, empty, float(np.deg2rad(-50.0)), lift=0.55), "extend"),  # refused: unmoved
        (_obs(far_depth, far_mask, seen), "move_forward"),
        (_obs(far_depth, far_mask, seen), "turn_left"),
    ]


def test_the_place_teacher_is_the_classical_controller_step_for_step():
    """Fed the same views and told the same actions taken (some of them not the ones it chose),
    the teacher reading the memory's tests chooses what the classical controller chooses."""
    ctrl, mem = _controller(), _memory()
    teacher = PlaceTeacher(mem, NAMES)
    chosen = []
    for obs, taken in _episode():
        want = int(ctrl.act(obs)[0])
        groups = mem.observe(obs)
        got = int(teacher.act(groups)[0])
        assert got == want, (NAMES[got], NAMES[want], len(chosen))
        chosen.append(NAMES[got])
        ctrl.taken([A[taken]])
        mem.commit([A[taken]], A["move_forward"])
    # The sequence exercises the rules it was written for: edge search, look back, refusal.
    assert chosen[:2] == ["tilt_down", "tilt_up"] and "release" in chosen
    assert groups["memory"].shape[1] == len(NAMES) + 3 + PLACE_WIDTH


def test_every_test_is_decided_whichever_rule_fires():
    """A low table 0.5 m ahead fills the bottom row: the controller searches for its near edge
    (tilt down). The arm's tests are decided all the same: with the lift at 0.3 m, lift up to clear
    the 0.45 m top by 0.12 m; so a student must learn that the edge search comes first."""
    mem = _memory()
    seen = float(np.deg2rad(-30.0))
    depth, mask = _table_view(0.5, seen)
    t = mem.place.observe(_obs(depth, mask, seen, lift=0.3))[0]
    assert place.place_rule(t, A) == (A["tilt_down"], place.RULE_EDGE)
    assert t[place.SEEN] == 1 and t[place.EDGE_LOOK] == 1 and t[place.ARM_IN] == 1
    assert t[place.LIFT_SIDE] == 1 and t[place.TO_PERSON] == 0
    t = mem.place.observe(_obs(depth, mask, seen, lift=0.58))[0]  # within 0.06 m of 0.57 m
    assert t[place.LIFT_SIDE] == 0


def test_place_rule_keeps_the_controllers_order():
    """With every test set (but the flip, which stops the face rule), each rule fires only when
    those before it are off."""
    t = np.ones(PLACE_WIDTH, np.float32)
    t[place.FLIPPED] = 0
    order = [(place.REFUSED, "release"), (place.TURN_SIDE, "turn_left"), (place.TOP_LOOK, "tilt_up"),
             (place.EDGE_LOOK, "tilt_down"), (place.STEP, "move_forward"), (place.LIFT_SIDE, "lift_up"),
             (place.EXTEND, "extend")]
    for column, name in order:
        assert place.place_rule(t, A)[0] == A[name], name
        t[column] = 0
    assert place.place_rule(t, A)[0] == A["release"]
    # Not seen: look back, else keep to the arm goal, else search (down, then turn).
    t = np.ones(PLACE_WIDTH, np.float32)
    t[[place.REFUSED, place.SEEN]] = 0
    for column, name in [(place.LOOK_BACK, "tilt_up"), (place.RESUME, "lift_up"), (place.SEARCH_DOWN, "tilt_down")]:
        assert place.place_rule(t, A)[0] == A[name], name
        t[column] = 0
    assert place.place_rule(t, A)[0] == A["turn_left"]
    # A flip, or the arm out, stops the face rule: a turn would sweep the arm sideways.
    t = np.zeros(PLACE_WIDTH, np.float32)
    t[[place.SEEN, place.ARM_IN]] = 1
    t[place.TURN_SIDE] = -1
    assert place.place_rule(t, A)[0] == A["turn_right"]
    t[place.FLIPPED] = 1
    assert place.place_rule(t, A)[0] == A["release"]


def test_bad_place_memories_are_refused():
    with pytest.raises(UserError, match="action names"):
        EgoMapMemory(1, CHANNELS, len(NAMES), INTR, MemoryConfig(fields=False, place_summary=True))
    with pytest.raises(UserError, match="place_summary"):
        PlaceTeacher(EgoMapMemory(1, CHANNELS, len(NAMES), INTR, MemoryConfig(fields=False)), NAMES)
    with pytest.raises(UserError, match="not its memory's"):
        PlaceTeacher(_memory(), tuple(reversed(NAMES)))
    cfg = memory_config("place_obj")
    assert MemoryConfig.from_dict(cfg.to_dict()) == cfg
