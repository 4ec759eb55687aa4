"""The classical skills: map kernels on analytic images, frontiers and paths on hand-made maps."""

from __future__ import annotations

import numpy as np
import pytest
import torch
import warp as wp

from vilabot_warp.errors import UserError
from vilabot_warp.sensors.camera import focal_px
from vilabot_warp.sensors.types import CameraIntrinsics
from vilabot_warp.skills.classical import path_planning as pp
from vilabot_warp.skills.classical.frontier import frontier_mask
from vilabot_warp.skills.classical.semantic_map import (
    MapConfig,
    SemanticMap,
    basis_ray,
    camera_basis_kernel,
    camera_ray,
    unproject,
)

INTR = CameraIntrinsics(width=40, height=30, hfov_deg=42.0, max_range_m=10.0)


def pixel_rays(intr: CameraIntrinsics, yaw: float, pitch: float) -> np.ndarray:
    """(H, W, 3) world rays with unit optical-axis component (numpy reference of the kernel's)."""
    f = focal_px(intr)
    u = np.arange(intr.width) + 0.5
    v = np.arange(intr.height) + 0.5
    xn = (u[None, :] - 0.5 * intr.width) / f
    yn = (0.5 * intr.height - v[:, None]) / f
    fwd = np.array([np.cos(yaw) * np.cos(pitch), np.sin(yaw) * np.cos(pitch), np.sin(pitch)])
    right = np.array([np.sin(yaw), -np.cos(yaw), 0.0])
    up = np.cross(right, fwd)
    return fwd + xn[..., None] * right + yn[..., None] * up


def render_wall_and_floor(eye, yaw, pitch, wall_x):
    """z-depth of the floor z = 0 and a wall x = wall_x (facing -x), analytic ray casting."""
    rays = pixel_rays(INTR, yaw, pitch)
    t = np.full(rays.shape[:2], np.inf)
    with np.errstate(divide="ignore", invalid="ignore"):
        t_floor = np.where(rays[..., 2] < 0, -eye[2] / rays[..., 2], np.inf)
        t_wall = np.where(rays[..., 0] > 0, (wall_x - eye[0]) / rays[..., 0], np.inf)
    t = np.minimum(t_floor, t_wall)
    return np.where(np.isfinite(t) & (t < INTR.max_range_m), t, 0.0).astype(np.float32), rays


def test_wall_marks_the_right_cells():
    cfg = MapConfig(size_cells=160)
    eye = np.array([0.0, 0.0, 1.31])
    wall_x = 2.02
    depth, _ = render_wall_and_floor(eye, 0.0, 0.0, wall_x)
    smap = SemanticMap(1, 1, INTR, cfg)
    masks = np.zeros((1, 1, INTR.height, INTR.width), np.uint8)
    masks[0, 0, :, : INTR.width // 2] = 1  # the left half of the image is "class of interest"
    smap.update(depth[None], masks, np.array([[0, 0, 1.31, 0.0, 0.0]], np.float32))
    obstacle = smap.obstacle.numpy()[0].astype(bool)
    explored = smap.explored.numpy()[0].astype(bool)
    semantic = smap.semantic.numpy()[0, 0].astype(bool)
    wall_col = int(np.floor(wall_x / cfg.cell_m)) + 80
    rows, cols = np.nonzero(obstacle)
    assert cols.size > 0 and np.all(cols == wall_col)
    # Wall points at x = wall_x span y = +-wall_x * tan(hfov / 2); heights in the obstacle band.
    half_w = wall_x * np.tan(np.deg2rad(21.0))
    assert abs(rows.min() - (np.floor(-half_w / cfg.cell_m) + 80)) <= 1
    assert abs(rows.max() - (np.floor(half_w / cfg.cell_m) + 80)) <= 1
    # Nothing beyond the wall is explored; the free wedge in front of it is.
    assert not explored[:, wall_col + 1 :].any()
    assert explored[80, 81:wall_col].all()
    # The left half of the image (the +y side of the wall) is the semantic channel.
    srows, scols = np.nonzero(semantic)
    assert np.all(scols == wall_col) and np.all(srows >= 80)


def test_map_matches_numpy_reference():
    """Every obstacle/semantic cell equals a brute-force numpy unprojection's, tilted and turned."""
    cfg = MapConfig(size_cells=200)
    eye = np.array([0.3, -0.2, 1.31])
    yaw, pitch = 0.35, -0.5
    depth, rays = render_wall_and_floor(eye, yaw, pitch, 2.52)  # off a cell boundary
    rng = np.random.default_rng(0)
    masks = (rng.random((1, 2, INTR.height, INTR.width)) < 0.3).astype(np.uint8)
    smap = SemanticMap(1, 2, INTR, cfg)
    smap.update(depth[None], masks, np.array([[*eye, yaw, pitch]], np.float32))
    pts = eye + depth[..., None] * rays
    valid = (depth > 0) & (depth <= cfg.max_depth_m)
    rc = smap.world_to_cell(pts[..., :2])
    ref_obs = np.zeros((200, 200), bool)
    band = valid & (pts[..., 2] >= cfg.obstacle_min_height_m) & (pts[..., 2] < cfg.obstacle_max_height_m)
    ref_obs[rc[band][:, 0], rc[band][:, 1]] = True
    got_obs = smap.obstacle.numpy()[0].astype(bool)
    assert ref_obs.sum() > 20
    assert np.array_equal(got_obs, ref_obs)
    for ch in range(2):
        sel = valid & masks[0, ch].astype(bool)
        ref = np.zeros((200, 200), bool)
        ref[rc[sel][:, 0], rc[sel][:, 1]] = True
        assert np.array_equal(smap.semantic.numpy()[0, ch].astype(bool), ref)


def test_label_counts_match_a_numpy_reference_over_two_frames():
    """With ``count_labels`` every cell counts its points and each channel's labelled points over
    the frames (a brute-force histogram of the same unprojection, twice with two random masks);
    the bool layer is the counts' support, and ``reset`` clears the counts too."""
    cfg = MapConfig(size_cells=200, count_labels=True)
    eye = np.array([0.3, -0.2, 1.31])
    yaw, pitch = 0.35, -0.5
    depth, rays = render_wall_and_floor(eye, yaw, pitch, 2.52)
    rng = np.random.default_rng(3)
    smap = SemanticMap(1, 2, INTR, cfg)
    pts = eye + depth[..., None] * rays
    valid = (depth > 0) & (depth <= cfg.max_depth_m)
    rc = smap.world_to_cell(pts[..., :2])
    ref_points = np.zeros((200, 200), np.int64)
    ref_labels = np.zeros((2, 200, 200), np.int64)
    for _ in range(2):
        masks = (rng.random((1, 2, INTR.height, INTR.width)) < 0.4).astype(np.uint8)
        smap.update(depth[None], masks, np.array([[*eye, yaw, pitch]], np.float32))
        np.add.at(ref_points, (rc[valid][:, 0], rc[valid][:, 1]), 1)
        for ch in range(2):
            sel = valid & masks[0, ch].astype(bool)
            np.add.at(ref_labels[ch], (rc[sel][:, 0], rc[sel][:, 1]), 1)
    assert ref_points.max() > 10
    assert np.array_equal(smap.point_hits.numpy()[0], ref_points)
    assert np.array_equal(smap.label_hits.numpy()[0], ref_labels)
    assert np.array_equal(smap.semantic.numpy()[0].astype(bool), ref_labels > 0)
    smap.reset([0])
    assert not smap.point_hits.numpy().any() and not smap.label_hits.numpy().any()


def test_a_cell_few_views_labelled_is_no_target_with_min_label_share():
    """A target cell 0.4 m ahead that 1 of the 4 points in it labelled: the controller stops at it
    by default, and with ``min_label_share`` 0.5 it is no target (the search turns on), unless
    ``label_share_channels`` leaves its channel out."""
    from vilabot_warp.skills.classical.find_target import FindTargetController
    from vilabot_warp.skills.classical.nav import NavConfig

    channels, names = ("target_receptacle",), ("stop", "move_forward", "turn_left", "turn_right")
    g, half = 96, 48
    for share, held, want_stop in ((0.0, None, True), (0.5, None, False), (0.25, None, True), (0.5, (), True)):
        cfg = NavConfig(map=MapConfig(size_cells=g), initial_spin_steps=0, min_label_share=share,
                        label_share_channels=held)
        ctrl = FindTargetController(1, channels, names, INTR, cfg)
        ctrl.reset([0])
        semantic = np.zeros((1, 1, g, g), np.uint8)
        semantic[0, 0, half - 1:half + 2, half + 8:half + 10] = 1
        ctrl.map.semantic.assign(semantic)
        ctrl.map.explored.assign(np.ones((1, g, g), np.uint8))
        if share > 0:
            ctrl.map.label_hits.assign(semantic.astype(np.int32))
            ctrl.map.point_hits.assign(4 * semantic[:, 0].astype(np.int32))
        act = names[int(ctrl.act(_still_obs(1, INTR))[0])]
        assert (act == "stop") == want_stop, (share, held, act)
    with pytest.raises(UserError, match="person"):  # a channel the controller does not map
        FindTargetController(1, channels, names, INTR, NavConfig(min_label_share=0.5, label_share_channels=("person",)))


def test_unprojection_round_trip():
    rng = np.random.default_rng(1)
    b = 3
    depth = rng.uniform(0.5, 6.0, (b, INTR.height, INTR.width)).astype(np.float32)
    depth[0, 0, 0] = 0.0
    cams = np.stack([rng.uniform(-2, 2, b), rng.uniform(-2, 2, b), np.full(b, 1.31),
                     rng.uniform(-np.pi, np.pi, b), rng.uniform(-0.8, 0.3, b)], axis=1).astype(np.float32)
    pts = unproject(depth, cams, INTR)
    assert np.all(np.isnan(pts[0, 0, 0]))
    f = focal_px(INTR)
    for i in range(b):
        yaw, pitch = float(cams[i, 3]), float(cams[i, 4])
        fwd = np.array([np.cos(yaw) * np.cos(pitch), np.sin(yaw) * np.cos(pitch), np.sin(pitch)])
        right = np.array([np.sin(yaw), -np.cos(yaw), 0.0])
        up = np.cross(right, fwd)
        rel = pts[i].astype(np.float64) - cams[i, :3]
        z = rel @ fwd
        u = 0.5 * INTR.width + f * (rel @ right) / z - 0.5
        v = 0.5 * INTR.height - f * (rel @ up) / z - 0.5
        ok = ~np.isnan(z)
        uu, vv = np.meshgrid(np.arange(INTR.width), np.arange(INTR.height))
        assert np.allclose(z[ok], depth[i][ok], rtol=1e-4)
        assert np.allclose(u[ok], uu[ok], atol=1e-2) and np.allclose(v[ok], vv[ok], atol=1e-2)


def test_reset_clears_only_given_envs():
    smap = SemanticMap(2, 1, INTR, MapConfig(size_cells=120))
    depth, _ = render_wall_and_floor(np.array([0, 0, 1.31]), 0.0, -0.4, 2.0)
    smap.update(np.stack([depth, depth]), np.ones((2, 1, INTR.height, INTR.width), np.uint8),
                np.array([[0, 0, 1.31, 0, -0.4]] * 2, np.float32))
    smap.reset([1])
    assert smap.explored.numpy()[0].any() and not smap.explored.numpy()[1].any()
    assert not smap.semantic.numpy()[1].any()


def test_path_length_matches_analytic():
    free = np.ones((60, 60), bool)
    free[10:50, 30] = False  # a wall with gaps at both ends
    src = np.zeros_like(free)
    src[30, 40] = True
    dist, nxt = pp.grid_dijkstra(free, src)
    # Straight, unobstructed: 8-connected distance = max + (sqrt2 - 1) min.
    assert dist[30, 45] == pytest.approx(5.0)
    assert dist[33, 44] == pytest.approx(4 + (np.sqrt(2) - 1) * 3)
    # Around the wall: from (30, 20) to (30, 40) through the nearer gap, at row 50 (row 9 is 21 away).
    # Octile distance (30,20)->(50,30) + (50,30)->(30,40) = 2 * (20 + (sqrt2-1) * 10).
    expect = 2 * (20 + (np.sqrt(2) - 1) * 10)
    assert dist[30, 20] == pytest.approx(expect, rel=1e-9)
    path = pp.trace_path(nxt, (30, 20))
    assert tuple(path[0]) == (30, 20) and tuple(path[-1]) == (30, 40)
    assert np.all(free[path[:, 0], path[:, 1]])
    steps = np.diff(path, axis=0)
    length = np.sum(np.where(np.abs(steps).sum(1) == 2, np.sqrt(2), 1.0))
    assert length == pytest.approx(expect)
    blocked = free.copy()
    blocked[:, 30] = False
    d2, _ = pp.grid_dijkstra(blocked, src)
    assert np.isinf(d2[30, 20])


def test_frontier_mask_on_hand_made_map():
    explored = np.zeros((40, 40), bool)
    explored[10:30, 10:20] = True
    obstacle = np.zeros_like(explored)
    obstacle[10:30, 10] = True  # the west edge is a wall: no frontier there
    fr = frontier_mask(explored, obstacle)
    assert fr[15, 19] and fr[10, 15] and fr[29, 15]
    assert not fr[15, 10] and not fr[15, 11] and not fr[20, 15]
    # north and south edges (cols 11..19) and the east edge between them (rows 11..28)
    assert fr.sum() == 9 + 9 + 18


def test_heading_action():
    assert pp.heading_action(0.0, (0, 0), (1, 0)) == pp.MOVE_FORWARD
    assert pp.heading_action(0.0, (0, 0), (0, 1)) == pp.TURN_LEFT
    assert pp.heading_action(0.0, (0, 0), (0, -1)) == pp.TURN_RIGHT
    assert pp.heading_action(np.pi - 0.01, (0, 0), (-1, -0.05)) == pp.MOVE_FORWARD
    assert pp.turn_toward(0.0, 0.05) == pp.STOP


def test_fractional_disk_is_the_cells_within_the_radius():
    d = pp.disk(3.5)
    assert d.shape == (9, 9)
    yy, xx = np.mgrid[-4:5, -4:5]
    np.testing.assert_array_equal(d, xx * xx + yy * yy <= 12.25)
    assert not d[4, 0] and d[4, 1] and d[1, 3]  # (0, 4) is 4 cells out, (3, 1) is 3.16
    np.testing.assert_array_equal(pp.disk(4), np.hypot(*np.mgrid[-4:5, -4:5]) <= 4)


def test_tight_plan_passes_a_gap_the_normal_inflation_closes():
    """A gap of 8 free 5 cm cells in a wall: shut at inflate_m (0.22 m, 4 cells), open at
    tight_inflate_m (0.175 m: the cells 4 out stay free)."""
    from vilabot_warp.skills.base import NAV_ACTIONS
    from vilabot_warp.skills.classical.find_person import FindPersonController

    ctrl = FindPersonController(1, ("person",), NAV_ACTIONS, CameraIntrinsics(width=16, height=12))
    obstacle = np.zeros((60, 60), bool)
    obstacle[30, :] = True
    obstacle[30, 25:33] = False
    robot = (10, 30)
    _, normal, _ = ctrl._plan(obstacle, robot)
    _, tight, _ = ctrl._plan(obstacle, robot, tight=True)
    assert not np.isfinite(normal[50, 30])
    assert np.isfinite(tight[50, 30])
    assert tight[50, 30] == pytest.approx(40, abs=1)  # straight through, in cells


def test_find_per_controller_reaches_the_person_in_box_home():
    """The heuristic FindPer controller, on the real env (box_home: one room, one person), stops
    within the success test in every episode, from the same observations a policy gets."""
    from vilabot_warp.env.config import EnvConfig
    from vilabot_warp.env.world import intrinsics_of
    from vilabot_warp.skills import make_env
    from vilabot_warp.skills.classical import make_controller

    env = make_env(EnvConfig(num_envs=3, scenes=("box_home",), skill="find_per", max_episode_steps=200,
                            caster_backend="warp"))
    ctrl = make_controller("find_per", env.num_envs, env.channel_names, env.action_names, intrinsics_of(env.cfg))
    ctrl.reset(torch.arange(env.num_envs))
    obs = env.get_observations()
    outcomes = [None] * env.num_envs
    for _ in range(200):
        obs, _, dones, extras = env.step(ctrl.act(obs))
        for i in torch.nonzero(dones).flatten().tolist():
            if outcomes[i] is None:
                outcomes[i] = (bool(extras["success"][i]), int(extras["episode_steps"][i]))
        if all(o is not None for o in outcomes):
            break
        ctrl.reset(torch.nonzero(dones).flatten())
    assert all(o is not None for o in outcomes), outcomes
    assert all(ok for ok, _ in outcomes), outcomes
    # It stopped on purpose, well before the time-out.
    assert all(steps < 150 for _, steps in outcomes), outcomes


@pytest.mark.parametrize("skill", ["gaze_at_obj", "pick_obj", "place_obj"])
def test_scripted_gaze_pick_and_place_controllers_succeed_in_box_home(skill):
    """GazeAtObj, PickObj and PlaceObj heuristics on the real env (box_home): every episode of a
    batch of six (pick: from beyond arm's reach; place: both onto the counter and handed to the
    person) ends in success."""
    from vilabot_warp.env.config import EnvConfig
    from vilabot_warp.env.world import intrinsics_of
    from vilabot_warp.skills import make_env
    from vilabot_warp.skills.classical import make_controller

    env = make_env(EnvConfig(num_envs=6, scenes=("box_home",), skill=skill, max_episode_steps=100,
                            caster_backend="warp"))
    ctrl = make_controller(skill, env.num_envs, env.channel_names, env.action_names, intrinsics_of(env.cfg),
                           terminal_action=env.task.terminal_action)
    ctrl.reset(torch.arange(env.num_envs))
    obs = env.get_observations()
    outcomes = [None] * env.num_envs
    to_person = env.to_person.clone()
    for _ in range(100):
        obs, _, dones, extras = env.step(ctrl.act(obs))
        for i in torch.nonzero(dones).flatten().tolist():
            if outcomes[i] is None:
                outcomes[i] = bool(extras["success"][i])
        if all(o is not None for o in outcomes):
            break
        ctrl.reset(torch.nonzero(dones).flatten())
    assert outcomes == [True] * env.num_envs
    if skill == "place_obj":
        assert to_person.any() and not to_person.all()


def test_project_points_inverts_unproject():
    from vilabot_warp.sensors.camera import project_points

    intr = CameraIntrinsics(width=40, height=30)
    rng = np.random.default_rng(3)
    depth = rng.uniform(0.5, 4.0, (1, 30, 40)).astype(np.float32)
    camera = np.array([[1.0, -2.0, 1.31, 0.7, -0.4]], np.float32)
    pts = unproject(depth, camera, intr)[0].reshape(-1, 3)
    uv = project_points(pts, camera[0, :3], float(camera[0, 3]), float(camera[0, 4]), intr)
    vv, uu = np.mgrid[0:30, 0:40]
    np.testing.assert_allclose(uv[:, 0], uu.ravel() + 0.5, atol=1e-3)
    np.testing.assert_allclose(uv[:, 1], vv.ravel() + 0.5, atol=1e-3)


def test_skill_eval_cli_bad_input(capsys, tmp_path):
    from vilabot_warp.cli import main
    from vilabot_warp.eval.homes import split_scenes

    names, seed = split_scenes("test")
    assert len(names) == 11 and seed is not None
    assert main(["skill-eval", "--skill", "find_per", "--policy", str(tmp_path / "none.pt")]) == 2
    assert "no such checkpoint" in capsys.readouterr().err
    assert main(["skill-eval", "--skill", "find_per", "--episodes", "0"]) == 2
    assert main(["skill-eval", "--skill", "find_per", "--scenes", str(tmp_path)]) == 2
    assert "no .usda homes" in capsys.readouterr().err
    (tmp_path / "a_file").write_text("")
    assert main(["skill-eval", "--skill", "find_per", "--episodes", "1",
                 "--trace", str(tmp_path / "a_file" / "trace")]) == 2
    assert "cannot make that folder" in capsys.readouterr().err


def test_skill_eval_json_is_the_only_stdout_for_a_scripted_skill(tmp_path):
    """In a fresh process (Warp not yet initialised), ``--json`` prints one parseable object:
    library banners go to stderr even when the scripted controllers are Warp's first user."""
    import json
    import os
    import shutil
    import subprocess
    import sys
    from pathlib import Path

    root = Path(__file__).resolve().parents[2]
    shutil.copy(root / "scenes_usd" / "homes" / "demo_home.usda", tmp_path / "demo_home.usda")
    env = dict(os.environ, TI_SKIP_VERSION_CHECK="ON", HF_HUB_OFFLINE="1")
    out = subprocess.run([sys.executable, "-m", "vilabot_warp.cli", "skill-eval", "--skill", "gaze_at_obj",
                          "--scenes", str(tmp_path), "--episodes", "1", "--max-steps", "10",
                          "--caster-backend", "taichi", "--json"],
                         check=False, capture_output=True, text=True, env=env, cwd=root, timeout=600)
    assert out.returncode == 0, out.stderr[-2000:]
    result = json.loads(out.stdout)
    assert result["skill"] == "gaze_at_obj" and result["episodes"] == 1
    assert result["spl"] is None  # not a navigation skill: no geodesic goal, no SPL


def test_skill_eval_trace_writes_a_record_per_episode_and_a_picture_per_failure(tmp_path):
    """--trace: one JSON line per episode; a PNG for each failure (a 3-step limit makes every
    FindPer episode in box_home time out, far from the person)."""
    import json

    from vilabot_warp.eval.skill_eval import skill_eval

    out = tmp_path / "trace"
    result = skill_eval("find_per", "heuristic", ("box_home",), episodes=3, num_envs=1, max_steps=3,
                        caster_backend="warp", progress=False, trace_dir=out)
    records = [json.loads(line) for line in (out / "episodes.jsonl").read_text().splitlines()]
    assert len(records) == result["episodes"] == 3
    assert [r["episode"] for r in records] == [0, 1, 2]
    assert all(not r["success"] and r["steps"] == 3 for r in records)
    assert all(r["final_distance_to_goal_m"] > 1.0 for r in records)
    pngs = sorted(p.name for p in out.glob("fail_*.png"))
    assert pngs == [f"fail_box_home_{k:04d}.png" for k in range(3)]


@pytest.mark.parametrize("skill", ["find_per", "find_obj", "find_tar", "gaze_at_obj", "pick_obj", "place_obj"])
def test_every_skill_has_a_controller_of_the_protocol(skill):
    """make_controller gives a Controller that acts on an observation of the skill's shape: (N,)
    long actions of the skill."""
    from vilabot_warp.skills.classical import Controller, make_controller
    from vilabot_warp.skills.registry import SKILLS

    task = SKILLS[skill]
    intr = CameraIntrinsics(width=16, height=12)
    ctrl = make_controller(skill, 2, task.channels, task.action_names, intr, terminal_action=task.terminal_action)
    assert isinstance(ctrl, Controller)
    ctrl.reset(torch.arange(2))
    image = torch.zeros(2, 1 + len(task.channels), 12, 16)
    image[:, 0] = 2.0
    proprio = torch.zeros(2, 10)
    proprio[:, 3] = 1.0  # cos of the yaw change
    actions = ctrl.act({"image": image, "proprio": proprio}, np.array([True, False]))
    assert actions.dtype == torch.long and actions.shape == (2,)
    assert all(0 <= int(a) < len(task.action_names) for a in actions)


def test_observation_decodes_the_env_groups():
    from vilabot_warp.conventions import CAMERA_HEIGHT_M
    from vilabot_warp.skills.classical.observation import Observation

    intr = CameraIntrinsics(width=8, height=6)
    image = torch.zeros(2, 3, 6, 8)
    image[:, 0] = 1.5
    image[1, 0, 0, 0] = 0.0
    image[0, 2, 3, 4] = 1.0
    yaw = np.array([0.3, -2.0])
    proprio = torch.zeros(2, 10, dtype=torch.float64)
    proprio[:, 0:2] = torch.tensor([[1.0, 2.0], [-0.5, 0.25]])
    proprio[:, 2], proprio[:, 3] = torch.from_numpy(np.sin(yaw)), torch.from_numpy(np.cos(yaw))
    proprio[:, 4], proprio[:, 5] = 0.1, -0.4
    proprio[1, 9] = 1.0
    ob = Observation.from_obs({"image": image, "proprio": proprio}, ("goal_object", "person"), intr)
    assert ob.num_envs == 2 and ob.depth.dtype == np.float32
    assert ob.masks["person"][0, 3, 4] and ob.masks["person"].sum() == 1 and not ob.masks["goal_object"].any()
    np.testing.assert_allclose(ob.yaw, yaw)
    np.testing.assert_allclose(ob.cam_yaw, yaw + 0.1)
    assert list(ob.holding) == [False, True] and not ob.valid[1, 0, 0] and ob.valid[0, 0, 0]
    np.testing.assert_allclose(ob.camera[:, 2], CAMERA_HEIGHT_M, rtol=1e-6)
    assert ob.points.shape == (2, 6, 8, 3) and np.isnan(ob.points[1, 0, 0]).all()
    assert ob.stack(("person", "goal_object")).shape == (2, 2, 6, 8) and ob.stack(()).shape == (2, 0, 6, 8)
    with pytest.raises(AttributeError):
        ob.depth = ob.depth  # frozen


def test_gaze_and_place_configs_are_frozen_and_hold_the_constants():
    import dataclasses

    from vilabot_warp.skills.classical.gaze import GazeConfig
    from vilabot_warp.skills.classical.place import PlaceConfig

    gaze, place = GazeConfig(), PlaceConfig()
    assert gaze.approach_m == 1.2 and gaze.stop_m == 0.72 and len(gaze.scan_tilts_rad) == 4
    assert gaze.stop_m < 0.8  # the success test's radius, with a margin for the centre estimate
    assert place.handover_lift_m == 0.9 and place.corridor_half_width_m == 0.22
    with pytest.raises(dataclasses.FrozenInstanceError):
        gaze.stop_m = 1.0  # type: ignore[misc]


def _still_obs(n_channels: int, intr: CameraIntrinsics, depth=None) -> dict:
    """One env's observation at the start pose (yaw 0, head level), ``depth`` (H, W) or no returns."""
    proprio = torch.zeros(1, 10, dtype=torch.float64)
    proprio[:, 3] = 1.0  # cos(yaw): yaw 0
    image = torch.zeros(1, 1 + n_channels, intr.height, intr.width)
    if depth is not None:
        image[0, 0] = torch.from_numpy(depth)
    return {"image": image, "proprio": proprio}


def test_nav_controller_recovers_from_a_map_that_walls_it_in():
    """A ring of obstacle cells 0.8 m round the robot (the trail a person who walked past leaves),
    the inside explored: no frontier is reachable. The controller forgets the map near it and
    looks again instead of giving up; without the recovery it stops with STOP_EXHAUSTED."""
    from vilabot_warp.skills.classical.find_target import FindTargetController
    from vilabot_warp.skills.classical.nav import STOP_EXHAUSTED, NavConfig

    intr = INTR
    channels, names = ("target_receptacle",), ("stop", "move_forward", "turn_left", "turn_right")
    # It sees floor up to a wall 3 m ahead: beyond the ring, open space it cannot reach until the
    # ring is forgotten (the camera never sees the ring itself: nothing is there any more).
    depth, _ = render_wall_and_floor(np.array([0.0, 0.0, 1.31]), 0.0, 0.0, 3.0)

    def run(max_recoveries: int) -> tuple[list, FindTargetController]:
        cfg = NavConfig(map=MapConfig(size_cells=96), initial_spin_steps=2, exhausted_turns=2,
                        max_recoveries=max_recoveries)
        ctrl = FindTargetController(1, channels, names, intr, cfg)
        ctrl.reset([0])
        g, half = 96, 48
        rr, cc = np.mgrid[:g, :g]
        r = np.hypot(rr - half, cc - half) * cfg.map.cell_m
        obstacle, explored = (np.abs(r - 0.8) <= 0.06), r <= 0.86
        ctrl.map.obstacle.assign(obstacle[None].astype(np.uint8))
        ctrl.map.explored.assign(explored[None].astype(np.uint8))
        acts = [names[int(ctrl.act(_still_obs(1, intr, depth))[0])] for _ in range(12)]
        return acts, ctrl

    acts, ctrl = run(0)
    assert "stop" in acts and ctrl.stop_reason[0] == STOP_EXHAUSTED and ctrl.path[0] is None
    acts, ctrl = run(1)
    assert "stop" not in acts and ctrl.recoveries[0] == 1 and ctrl.stop_reason[0] == 0
    # The cleared ring no longer blocks: it plans a path to the edge of what it sees.
    assert ctrl.path[0] is not None and len(ctrl.path[0]) > 5
    assert not ctrl.map.obstacle.numpy()[0].any()


def test_nav_controller_clears_bump_marks_under_the_base():
    """A bump mark under the robot's footprint is a stale guess (the base stands there): cleared."""
    from vilabot_warp.skills.classical.find_target import FindTargetController

    intr = CameraIntrinsics(width=8, height=6)
    ctrl = FindTargetController(1, ("target_receptacle",), ("stop", "move_forward", "turn_left", "turn_right"), intr)
    ctrl.reset([0])
    half = ctrl.config.map.size_cells // 2
    ctrl.bumps[0, half - 1:half + 2, half - 1:half + 2] = True  # under the base
    ctrl.bumps[0, half, half + 20] = True  # 1 m ahead: kept
    ctrl.act(_still_obs(1, intr))
    assert not ctrl.bumps[0, half - 1:half + 2, half - 1:half + 2].any() and ctrl.bumps[0, half, half + 20]


def _table_view(edge_x: float, tilt: float):
    """Depth and receptacle mask (H, W) of a 0.45 m table top from x = ``edge_x`` to 2.5 m (legs
    only, nothing under it) over the floor, seen from 1.31 m at head tilt ``tilt``."""
    rays = pixel_rays(INTR, 0.0, tilt)
    eye_z = 1.31
    with np.errstate(divide="ignore", invalid="ignore"):
        t_top = np.where(rays[..., 2] < 0, (0.45 - eye_z) / rays[..., 2], np.inf)
        x_top = t_top * rays[..., 0]
        on_top = np.isfinite(t_top) & (x_top >= edge_x) & (x_top <= 2.5)
        t_floor = np.where(rays[..., 2] < 0, -eye_z / rays[..., 2], np.inf)
    t = np.where(on_top, t_top, t_floor)
    depth = np.where(np.isfinite(t) & (t < INTR.max_range_m), t, 0.0).astype(np.float32)
    return depth, on_top


def test_place_tilts_down_to_see_a_low_tops_near_edge():
    """From 0.5 m a low table's near edge is below the stow-tilt view (the top fills the bottom
    row): PlaceObj looks down before stepping or reaching. From 1.0 m the floor shows below the
    edge: no tilt. Undoing the fix makes it measure the top's first visible row as the edge."""
    from vilabot_warp.skills.classical.place import PlaceController
    from vilabot_warp.skills.place_obj import PlaceObj

    names = PlaceObj.action_names
    tilt = float(np.deg2rad(-30.0))
    for edge_x, want_tilt in ((0.5, True), (1.0, False)):
        depth, mask = _table_view(edge_x, tilt)
        image = torch.zeros(1, 3, INTR.height, INTR.width)
        image[0, 0], image[0, 1] = torch.from_numpy(depth), torch.from_numpy(mask.astype(np.float32))
        proprio = torch.zeros(1, 10, dtype=torch.float64)
        proprio[0, 3], proprio[0, 5], proprio[0, 6], proprio[0, 9] = 1.0, tilt, 0.6, 1.0
        ctrl = PlaceController(1, ("target_receptacle", "person"), names, INTR)
        ctrl.reset([0])
        act = names[int(ctrl.act({"image": image, "proprio": proprio})[0])]
        assert (act == "tilt_down") == want_tilt, (edge_x, act)



@wp.kernel
def _both_rays(camera: wp.array2d(dtype=wp.float32), basis: wp.array2d(dtype=wp.vec3), f: float,
               per_pixel: wp.array3d(dtype=wp.vec3), per_frame: wp.array3d(dtype=wp.vec3)):
    b, v, u = wp.tid()
    cx = 0.5 * float(per_pixel.shape[2])
    cy = 0.5 * float(per_pixel.shape[1])
    per_pixel[b, v, u] = camera_ray(u, v, cx, cy, f, camera[b, 3], camera[b, 4])
    per_frame[b, v, u] = basis_ray(u, v, cx, cy, f, basis[b, 0], basis[b, 1], basis[b, 2])


def test_map_kernels_rays_from_the_per_frame_axes_equal_the_per_pixel_ones_bit_for_bit():
    """The map kernels take the camera's axes once per frame (``camera_basis_kernel``) instead of
    four sines and cosines a pixel; the rays must be the very same floats, or a rerun's maps differ."""
    rng = np.random.default_rng(3)
    n, h, w = 64, 12, 16
    camera = np.zeros((n, 5), np.float32)
    camera[:, 3] = rng.uniform(-7.0, 7.0, n)
    camera[:, 4] = rng.uniform(-1.5, 1.5, n)
    cam = wp.array(camera, dtype=wp.float32, device="cpu")
    basis = wp.empty((n, 3), dtype=wp.vec3, device="cpu")
    wp.launch(camera_basis_kernel, dim=n, inputs=[cam], outputs=[basis], device="cpu")
    per_pixel = wp.zeros((n, h, w), dtype=wp.vec3, device="cpu")
    per_frame = wp.zeros((n, h, w), dtype=wp.vec3, device="cpu")
    wp.launch(_both_rays, dim=(n, h, w), inputs=[cam, basis, 17.3], outputs=[per_pixel, per_frame], device="cpu")
    assert np.array_equal(per_pixel.numpy().view(np.uint32), per_frame.numpy().view(np.uint32))


def test_a_stop_the_frame_does_not_bear_out_strikes_the_target_off():
    """A target cell 0.4 m ahead, faced: the controller stops there. With ``verify_stop_px`` (what
    ``--seg pred`` sets) it stops only while the frame shows that many target pixels; a target
    the frame does not show (one frame's false detection, remembered) is struck off instead, and
    the search goes on."""
    from vilabot_warp.skills.classical.find_target import FindTargetController
    from vilabot_warp.skills.classical.nav import STOP_AT_TARGET, NavConfig

    channels, names = ("target_receptacle",), ("stop", "move_forward", "turn_left", "turn_right")

    def first_action(verify_px: int, frame_px: int):
        cfg = NavConfig(map=MapConfig(size_cells=96), initial_spin_steps=0, verify_stop_px=verify_px)
        ctrl = FindTargetController(1, channels, names, INTR, cfg)
        ctrl.reset([0])
        g, half = 96, 48
        semantic = np.zeros((1, 1, g, g), np.uint8)
        semantic[0, 0, half - 1:half + 2, half + 8:half + 10] = 1  # 0.4-0.5 m straight ahead
        ctrl.map.semantic.assign(semantic)
        ctrl.map.explored.assign(np.ones((1, g, g), np.uint8))
        obs = _still_obs(1, INTR)
        obs["image"][0, 1].view(-1)[:frame_px] = 1.0
        return names[int(ctrl.act(obs)[0])], ctrl

    act, ctrl = first_action(0, 0)
    assert act == "stop" and ctrl.stop_reason[0] == STOP_AT_TARGET
    act, ctrl = first_action(10, 12)
    assert act == "stop" and ctrl.stop_reason[0] == STOP_AT_TARGET
    act, ctrl = first_action(10, 3)
    assert act != "stop" and ctrl.stop_reason[0] == 0
    assert ctrl.rejected[0].sum() == 6 and ctrl.rejected[0][47:50, 56:58].all()
