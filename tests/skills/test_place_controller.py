"""PlaceObj's classical controller on analytic views: what it does when the target's top rises
above the view, when a motion is refused, when the held object hangs in the view, and when the
target leaves the view (tilted away from it, or hidden by the raised object)."""

from __future__ import annotations

import numpy as np
import torch

from tests.skills.test_classical import INTR, _table_view, pixel_rays
from vilabot_warp.skills.classical.place import PlaceController
from vilabot_warp.skills.place_obj import PlaceObj

NAMES = PlaceObj.action_names
EYE_Z = 1.31


def _obs(depth, mask, tilt, lift=0.6, extension=0.0, xy=(0.0, 0.0)):
    image = torch.zeros(1, 3, INTR.height, INTR.width)
    image[0, 0], image[0, 1] = torch.from_numpy(depth), torch.from_numpy(mask.astype(np.float32))
    proprio = torch.zeros(1, 10, dtype=torch.float64)
    proprio[0, 0], proprio[0, 1] = xy
    proprio[0, 3], proprio[0, 5], proprio[0, 6], proprio[0, 7], proprio[0, 9] = 1.0, tilt, lift, extension, 1.0
    return {"image": image, "proprio": proprio}


def _controller():
    ctrl = PlaceController(1, ("target_receptacle", "person"), NAMES, INTR)
    ctrl.reset([0])
    return ctrl


def _act(ctrl, obs) -> str:
    return NAMES[int(ctrl.act(obs)[0])]


def _board_view(board_x: float, board_top: float, tilt: float):
    """Depth and receptacle mask of a headboard: the plane x = ``board_x`` from the floor to
    ``board_top`` m, 2 m wide, over the floor, seen from 1.31 m at head tilt ``tilt``."""
    rays = pixel_rays(INTR, 0.0, tilt)
    with np.errstate(divide="ignore", invalid="ignore"):
        t_board = np.where(rays[..., 0] > 0, board_x / rays[..., 0], np.inf)
        z, y = EYE_Z + t_board * rays[..., 2], t_board * rays[..., 1]
        on_board = np.isfinite(t_board) & (z >= 0) & (z <= board_top) & (np.abs(y) <= 1.0)
        t_floor = np.where(rays[..., 2] < 0, -EYE_Z / rays[..., 2], np.inf)
    t = np.where(on_board, t_board, t_floor)
    depth = np.where(np.isfinite(t) & (t < INTR.max_range_m), t, 0.0).astype(np.float32)
    return depth, on_board


def test_place_looks_up_when_the_targets_top_rises_above_the_view():
    """A 1.0 m headboard 2 m ahead fills the top row at the stow tilt (the top ray meets it at
    0.81 m): tilt up to see its top before lifting. A 0.5 m one ends below the top row: no look-up."""
    tilt = float(np.deg2rad(-30.0))
    for top, want_up in ((1.0, True), (0.5, False)):
        depth, mask = _board_view(2.0, top, tilt)
        assert mask[0].any() == want_up  # the analytic view itself
        act = _act(_controller(), _obs(depth, mask, tilt))
        assert (act == "tilt_up") == want_up, (top, act)


def test_place_gives_up_at_once_when_a_step_is_refused():
    """A table 1.0 m ahead is beyond the arm: the controller steps. If the base did not move the
    step was refused (a bump has failed the place already): release, not step again."""
    tilt = float(np.deg2rad(-30.0))
    depth, mask = _table_view(1.0, tilt)
    ctrl = _controller()
    assert _act(ctrl, _obs(depth, mask, tilt)) == "move_forward"
    assert _act(ctrl, _obs(depth, mask, tilt)) == "release"  # the base stayed
    ctrl = _controller()
    _act(ctrl, _obs(depth, mask, tilt))
    assert _act(ctrl, _obs(depth, mask, tilt, xy=(0.25, 0.0))) != "release"  # it moved: go on


def test_the_held_object_is_not_an_obstacle_to_a_step():
    """Points around the retracted gripper point (0.28 m ahead at the lift's height) are the held
    object: the corridor is clear past them; not holding, they are an obstacle."""
    ctrl = _controller()
    grip = np.array([0.28, 0.0, 0.6])
    held = grip + np.array([[0.0, 0.0, 0.0], [0.1, 0.05, -0.05], [-0.1, -0.1, 0.05]])
    wall = np.array([[1.5, 0.0, 0.5]])
    points = np.concatenate([held, wall])[None]  # (1, P, 3): one image row
    valid = np.ones(points.shape[:2], bool)
    fwd, left = np.array([1.0, 0.0]), np.array([0.0, 1.0])
    assert ctrl._clear_ahead(points, valid, np.zeros(2), fwd, left, True, 0.6) == 1.5
    assert abs(ctrl._clear_ahead(points, valid, np.zeros(2), fwd, left, False, 0.6) - 0.18) < 1e-9


def test_place_looks_back_up_when_tilting_down_lost_the_target():
    """A low top fills the bottom row at -30 deg: tilt down to its near edge. If at -40 deg
    nothing of it shows (a thin top on legs), tilt back up, not turn away; the edge search goes
    no lower than -30 deg after that."""
    seen = float(np.deg2rad(-30.0))
    depth, mask = _table_view(0.5, seen)
    ctrl = _controller()
    assert _act(ctrl, _obs(depth, mask, seen)) == "tilt_down"
    lower = seen - np.deg2rad(10.0)
    assert _act(ctrl, _obs(depth, np.zeros_like(mask), lower)) == "tilt_up"
    assert np.isclose(ctrl.tilt_floor[0], seen)
    assert _act(ctrl, _obs(depth, mask, seen)) != "tilt_down"


def test_place_keeps_to_its_arm_goal_when_the_raised_object_hides_the_target():
    """Lifting the held object into the view can hide the target: with the base and the head
    where they were, the controller carries on lifting and extending to the goal it measured, and
    does not turn (a turn with the arm out sweeps it into furniture)."""
    tilt = float(np.deg2rad(-50.0))
    depth, mask = _table_view(0.5, tilt)
    assert not mask[-1].any()  # the floor shows below the near edge: measured from here
    ctrl = _controller()
    ctrl.top_checked[0] = True  # the look-up is another test's
    assert _act(ctrl, _obs(depth, mask, tilt, lift=0.3)) == "lift_up"
    empty = np.zeros_like(mask)
    assert _act(ctrl, _obs(depth, empty, tilt, lift=0.4)) == "lift_up"
    assert _act(ctrl, _obs(depth, empty, tilt, lift=0.55)) == "extend"
    moved = _obs(depth, empty, tilt, lift=0.55, extension=0.1, xy=(0.1, 0.0))
    assert _act(ctrl, moved) == "turn_left"  # not where it measured: search again


def test_the_targets_top_takes_in_its_parts_beyond_the_pillows():
    """Pillows split a bed's mask: the mattress (0.55 m) and, 0.5 m beyond, the headboard (1.0 m)
    are two blobs of one category; the top is the headboard's. A blob 1.5 m off (another bed,
    1.2 m) is not part of it."""
    row = [("A", 1.0, 0.55), ("A", 1.2, 0.55), ("A", 1.5, 0.55), (None, 0, 0),
           ("B", 2.0, 1.0), ("B", 2.0, 0.9), (None, 0, 0), ("C", 3.0, 1.2), ("C", 3.0, 1.1)]
    mask = np.array([[k is not None for k, _, _ in row]])
    points = np.array([[[x, 0.0, z] if k else [np.nan] * 3 for k, x, z in row]], float)
    mattress = points[0, :3]
    assert _controller()._top_of(mattress, mask, points) == 1.0
