"""``Controller.taken``: when another driver (a DAgger student) chose what the env executed, the
classical controllers read the next observation through that action, not through their own.

Without it a controller that chose ``move_forward`` while the student turned sees a base that did
not move and reads a blocked step: the navigator marks an obstacle that is not there, PickObj stops
walking, PlaceObj releases. DAgger then labels the student's states from that false memory."""

from __future__ import annotations

import numpy as np
import torch

from tests.skills.test_classical import INTR, _still_obs, _table_view, render_wall_and_floor
from tests.skills.test_place_controller import _controller as place_controller
from tests.skills.test_place_controller import _obs as place_obs
from vilabot_warp.skills.classical.find_target import FindTargetController
from vilabot_warp.skills.classical.gaze import GazeController
from vilabot_warp.skills.classical.nav import NavConfig
from vilabot_warp.skills.classical.pick import PickController
from vilabot_warp.skills.classical.semantic_map import MapConfig

NAV = ("stop", "move_forward", "turn_left", "turn_right")


def _navigator():
    """A navigator whose map is all explored, open floor but for an unseen patch 2 m ahead: it
    walks straight at that frontier (the camera sees nothing, so the map stays as set)."""
    cfg = NavConfig(map=MapConfig(size_cells=160), initial_spin_steps=0)
    ctrl = FindTargetController(1, ("target_receptacle",), NAV, INTR, cfg)
    ctrl.reset([0])
    g, cell = cfg.map.size_cells, cfg.map.cell_m
    rr, cc = np.mgrid[:g, :g]
    x, y = (cc - g // 2 + 0.5) * cell, (rr - g // 2 + 0.5) * cell
    explored = ~((x > 2.0) & (x < 2.6) & (np.abs(y) < 0.4))
    ctrl.map.explored.assign(explored[None].astype(np.uint8))
    return ctrl


def test_navigator_marks_no_bump_for_a_forward_step_it_did_not_take():
    """Held still, its forward step reads as blocked (a bump box ahead); told the step taken was a
    turn, it marks nothing."""
    obs = _still_obs(1, INTR)
    for tell in (False, True):
        ctrl = _navigator()
        assert NAV[int(ctrl.act(obs)[0])] == "move_forward"
        if tell:
            ctrl.taken(torch.tensor([NAV.index("turn_left")]))
        ctrl.act(obs)
        assert ctrl.bumps[0].any() != tell, tell


def test_navigator_still_marks_a_blocked_step_it_was_told_of():
    obs = _still_obs(1, INTR)
    ctrl = _navigator()
    ctrl.act(obs)
    ctrl.taken([NAV.index("move_forward")])
    ctrl.act(obs)
    assert ctrl.bumps[0].any()


def _pick_view():
    """A target 3 m ahead in the middle of the view (beyond reach: the controller walks)."""
    depth, _ = render_wall_and_floor(np.array([0.0, 0.0, 1.31]), 0.0, 0.0, 3.0)
    obs = _still_obs(1, INTR, depth)
    obs["image"][0, 1, 12:18, 17:23] = 1.0
    return obs


def test_pick_keeps_walking_after_a_turn_it_did_not_choose():
    names = ("grasp", "move_forward", "turn_left", "turn_right")
    for tell in (False, True):
        ctrl = PickController(1, ("goal_object",), names, INTR, terminal="grasp")
        ctrl.reset([0])
        assert names[int(ctrl.act(_pick_view())[0])] == "move_forward"
        if tell:
            ctrl.taken([names.index("turn_left")])
        ctrl.act(_pick_view())
        assert bool(ctrl.blocked[0]) != tell, tell


def test_place_does_not_release_for_a_step_it_did_not_take():
    """The refusal test of ``test_place_gives_up_at_once_when_a_step_is_refused``, with the step
    replaced by a turn: the base did not move because it was not asked to."""
    tilt = float(np.deg2rad(-30.0))
    depth, mask = _table_view(1.0, tilt)
    names = place_controller().actions
    ctrl = place_controller()
    assert int(ctrl.act(place_obs(depth, mask, tilt))[0]) == names["move_forward"]
    ctrl.taken([names["turn_left"]])
    assert int(ctrl.last_turns[0, 1]) != 0  # the turn memory holds the turn taken
    assert int(ctrl.act(place_obs(depth, mask, tilt))[0]) != names["release"]


def test_gaze_drops_its_plan_when_another_action_was_taken():
    names = ("stop", "move_forward", "turn_left", "turn_right", "tilt_up", "tilt_down")
    ctrl = GazeController(1, ("goal_object",), names, INTR, terminal="stop")
    ctrl.reset([0])
    ctrl.act(_still_obs(1, INTR))
    ctrl.queue[0], ctrl.planned[0] = ["turn_left", "move_forward"], True
    ctrl.taken([int(ctrl.memory.last_action[0])])  # what it chose: the plan goes on
    assert ctrl.queue[0] == ["turn_left", "move_forward"] and ctrl.planned[0]
    other = names.index("tilt_up") if ctrl.memory.last_action[0] != names.index("tilt_up") else 0
    ctrl.taken([other])
    assert ctrl.queue[0] == [] and not ctrl.planned[0] and ctrl.memory.last_action[0] == other
