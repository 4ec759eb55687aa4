"""GazeAtObj's final-pose planner (``plan_view``) and centre estimate, on hand-made objects.

The robot has 10-degree turns and tilts and no head pan, so a small object whose bearing falls
between two lattice headings cannot be centred by turning in place: the planner must step aside.
These cases are analytic (a box of points, the pinhole projection), no env, milliseconds.
"""

from __future__ import annotations

import numpy as np

from vilabot_warp.conventions import CAMERA_HEIGHT_M, FORWARD_STEP_M, TURN_STEP_RAD
from vilabot_warp.sensors.camera import project_points
from vilabot_warp.sensors.types import CameraIntrinsics
from vilabot_warp.skills.classical.gaze import GazeConfig, centre_estimate, plan_view

INTR = CameraIntrinsics()
CENTRE_UV = (INTR.width // 2 + 0.5, INTR.height // 2 + 0.5)


def box_points(centre, size, spacing=0.004):
    """(P, 3) points on the five visible faces of an axis-aligned box (all but the bottom)."""
    c, s = np.asarray(centre, float), np.asarray(size, float)
    g = np.arange(-0.5, 0.5 + 1e-9, spacing / s.min())
    a, b = np.meshgrid(g, g)
    a, b = a.ravel(), b.ravel()
    half = 0.5 * s
    faces = [np.stack([a * s[0], b * s[1], np.full_like(a, half[2])], 1)]
    for sign in (-1.0, 1.0):
        faces.append(np.stack([np.full_like(a, sign * half[0]), a * s[1], b * s[2]], 1))
        faces.append(np.stack([a * s[0], np.full_like(a, sign * half[1]), b * s[2]], 1))
    return c + np.concatenate(faces)


def hits(pts, xy, yaw, tilt, hit_px):
    uv = project_points(pts, np.array([xy[0], xy[1], CAMERA_HEIGHT_M]), yaw, tilt, INTR)
    ok = np.isfinite(uv[:, 0])
    return bool(np.any((np.abs(uv[ok, 0] - CENTRE_UV[0]) <= hit_px) & (np.abs(uv[ok, 1] - CENTRE_UV[1]) <= hit_px)))


def apply(action, xy, yaw, tilt):
    if action == "move_forward":
        return xy + FORWARD_STEP_M * np.array([np.cos(yaw), np.sin(yaw)]), yaw, tilt
    turn = {"turn_left": 1, "turn_right": -1}.get(action, 0)
    lift = {"tilt_up": 1, "tilt_down": -1}.get(action, 0)
    return xy, yaw + turn * TURN_STEP_RAD, tilt + lift * TURN_STEP_RAD


def test_plan_view_steps_aside_when_no_turn_or_tilt_centres_the_object():
    cfg = GazeConfig()
    # A 4 cm cube on a 0.75 m table, 0.6 m away, its bearing 5 degrees off the lattice headings:
    # from here the centre ray never lands on it, whatever the turns and tilts.
    bearing = np.deg2rad(5.0)
    centre = np.array([0.6 * np.cos(bearing), 0.6 * np.sin(bearing), 0.77])
    pts = box_points(centre, (0.04, 0.04, 0.04))
    xy, yaw, tilt = np.zeros(2), 0.0, np.deg2rad(-30.0)
    assert not any(hits(pts, xy, yaw + k * TURN_STEP_RAD, tilt + j * TURN_STEP_RAD, cfg.hit_px)
                   for k in range(-18, 18) for j in range(-6, 6))
    plan = plan_view(pts, centre_estimate(pts), xy, yaw, 0.0, tilt, INTR, cfg)
    assert plan and "move_forward" in plan
    for action in plan:
        xy, yaw, tilt = apply(action, xy, yaw, tilt)
    assert hits(pts, xy, yaw, tilt, cfg.hit_px)
    # There it predicts no more moves; a pose it reached and saw miss is not planned again.
    assert plan_view(pts, centre_estimate(pts), xy, yaw, 0.0, tilt, INTR, cfg) == ()
    again = plan_view(pts, centre_estimate(pts), xy, yaw, 0.0, tilt, INTR, cfg, skip_here=True,
                      tried=np.array([[xy[0], xy[1], yaw, tilt]]))
    assert again
    assert np.linalg.norm(xy - centre[:2]) <= cfg.stop_m


def test_plan_view_never_repeats_a_stalled_step_or_crosses_a_seen_obstacle():
    cfg = GazeConfig()
    bearing = np.deg2rad(5.0)
    centre = np.array([0.6 * np.cos(bearing), 0.6 * np.sin(bearing), 0.77])
    pts = box_points(centre, (0.04, 0.04, 0.04))
    # Every forward step from the start stalled before: only turns and tilts are left, and none
    # of them centres the object, so there is no plan.
    headings = np.arange(-18, 18) * TURN_STEP_RAD
    banned = np.stack([np.zeros_like(headings), np.zeros_like(headings), headings], 1)
    assert plan_view(pts, centre, np.zeros(2), 0.0, 0.0, np.deg2rad(-30.0), INTR, cfg, banned=banned) is None
    # A wall of seen points all around 0.15 m out: no leg may start.
    a = np.linspace(-np.pi, np.pi, 200, endpoint=False)
    wall = 0.15 * np.stack([np.cos(a), np.sin(a)], 1)
    assert plan_view(pts, centre, np.zeros(2), 0.0, 0.0, np.deg2rad(-30.0), INTR, cfg, obstacles=wall) is None


def test_centre_estimate_of_a_box_seen_from_its_near_side_is_its_centre():
    # A 0.3 m box seen from -x and above: only its top and near (-x) face are visible.
    centre = np.array([1.0, 0.0, 0.6])
    pts = box_points(centre, (0.3, 0.3, 0.2))
    seen = pts[(pts[:, 2] >= centre[2] + 0.1 - 1e-9) | (pts[:, 0] <= centre[0] - 0.15 + 1e-9)]
    est = centre_estimate(seen)
    assert np.linalg.norm(est[:2] - centre[:2]) < 0.02
    # The points' mean lies on the near side: what the estimate fixes.
    assert seen[:, 0].mean() < centre[0] - 0.03
