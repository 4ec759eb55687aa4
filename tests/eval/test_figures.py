"""The Fig. 1 picture and the episode video, from a short trace recorded by stepping a real env in
the box home: the re-rendered camera is the env's own, the PNG is a sane picture, the MP4 has one
frame per row."""

from __future__ import annotations

import itertools

import imageio.v2 as imageio
import numpy as np
import pytest
import torch

from vilabot_warp.env.config import EnvConfig
from vilabot_warp.env.world import intrinsics_of
from vilabot_warp.eval.episode_trace import EpisodeTrace, TraceRecorder
from vilabot_warp.eval.figures import (
    class_palette,
    depth_to_rgb,
    draw_episode_figure,
    path_spans,
    render_rows,
)
from vilabot_warp.scene.catalog import OBJECT_BY_NAME
from vilabot_warp.skills import make_env, make_skill
from vilabot_warp.skills.classical import make_controller


@pytest.fixture(scope="module")
def episode():
    """(env, trace, the env's own depth and class images at every row): FindPer by its classical
    controller, then a few turns and steps booked as FindObj and PickObj stages."""
    cfg = EnvConfig(num_envs=1, scenes=("box_home",), skill="find_per", caster_backend="warp",
                    max_episode_steps=60, auto_reset=False)
    env = make_env(cfg)
    per = make_skill("find_per")
    ctrl = make_controller("find_per", 1, per.channels, per.action_names, intrinsics_of(cfg))
    rec = TraceRecorder("box_home", 0, "V1.1", "Move the book to the couch", int(env.state.human_id[0]))
    seen = []

    def record(stage):
        rec.record(env, 0, stage)
        seen.append((env.images.depth[0].copy(), env.images.class_id[0].copy()))

    obs = env.get_observations()
    for _ in range(60):
        record(0)
        obs, _, dones, extras = env.step(ctrl.act(obs))
        if bool(dones[0]):
            break
    record(0)
    rec.end_stage("find_per", bool(extras["success"][0]), -1, "the person")
    turn, forward = env.action_index("turn_left"), env.action_index("move_forward")
    for stage, (name, actions, ok) in enumerate([("find_obj", [turn] * 5 + [forward] * 3, True),
                                                 ("pick_obj", [turn] * 2, False)], start=1):
        for a in actions:
            env.step(torch.tensor([a]))
            record(stage)
        rec.end_stage(name, ok, stage - 1, "book on a couch")
    trace = rec.finish(["Find book", "Pick it", "Find couch", "Place it", "Done"])
    return env, trace, seen


def test_the_re_rendered_camera_is_the_envs_own(episode):
    env, trace, seen = episode
    rows = np.arange(len(trace.base_xy))
    images = render_rows(trace, env.world.caster, rows, 0)
    depth = np.stack([d for d, _ in seen])
    cls = np.stack([c for _, c in seen])
    assert np.allclose(images.depth, depth, atol=1e-4)
    assert (images.class_id == cls).mean() > 0.999
    assert images.rgb.shape == depth.shape + (3,) and images.rgb.max() > 0


def test_the_moved_object_and_the_person_are_drawn_where_the_trace_says(episode):
    env, trace, _ = episode
    caster = env.world.caster
    row = int(trace.stage_end[0])  # FindPer's end: the robot faces the person
    assert trace.person in render_rows(trace, caster, [row], 0).instance_id
    moved = EpisodeTrace(**trace.__dict__)
    moved.person_motion = np.tile(np.array([0, 0, -50.0, 0], np.float32), (len(trace.base_xy), 1))
    # A catalogue object carried to 1 m in front of the camera, at eye height minus a little.
    obj = next(i for i in env.scenes[0].scene.instances if i.class_name in OBJECT_BY_NAME)
    centre = 0.5 * (obj.aabb_min + obj.aabb_max)
    yaw = trace.base_yaw[row] + trace.head_pan[row]
    target = np.array([*(trace.base_xy[row] + [np.cos(yaw), np.sin(yaw)]), 1.1])
    moved.moved_object = np.full_like(trace.moved_object, obj.id)
    moved.object_motion = np.tile(np.array([*(target - centre), 0.0], np.float32), (len(trace.base_xy), 1))
    seen = render_rows(moved, caster, [row], 0).instance_id
    assert trace.person not in seen and obj.id in seen


def test_the_path_is_cut_by_stage_into_legs(episode):
    _, trace, _ = episode
    spans = path_spans(trace)
    assert [s[0] for s in spans] == [0, 1, 1]  # to the person, then to the object
    assert spans[0][1] == 0 and spans[-1][2] == len(trace.base_xy) - 1
    assert all(a[2] == b[1] for a, b in itertools.pairwise(spans))


def test_episode_figure_is_a_sane_png(episode, tmp_path):
    env, trace, _ = episode
    out = draw_episode_figure(trace, env.scenes[0], env.world.caster, tmp_path / "fig" / "ep.png")
    image = imageio.imread(out)
    assert out.exists() and image.shape[0] > 500 and image.shape[1] > 600
    assert image[..., :3].std() > 20  # a picture, not a blank page


def test_episode_video_has_a_frame_per_row_and_the_camera_panels(episode, tmp_path):
    from vilabot_warp.eval.video import EpisodeFrames, write_episode_video

    env, trace, seen = episode
    caster = env.world.caster
    frames = EpisodeFrames(trace, env.scenes[0], caster)
    first = next(iter(frames))
    assert first.shape == (*frames.size, 4) and frames.size[0] % 16 == 0 and frames.size[1] % 16 == 0
    z = frames.zoom

    def panel(name, frame):
        top, left, h, w = frames.boxes[name]
        return frame[top:top + h:z, left:left + w:z, :3]

    depth0, cls0 = seen[0]
    assert np.array_equal(panel("segmentation", first), class_palette(caster.class_names)[cls0])
    assert np.array_equal(panel("depth", first), depth_to_rgb(depth0, frames.depth_range_m))
    rgb0 = render_rows(trace, caster, [0], 0).rgb[0]
    assert np.array_equal(panel("rgb", first), rgb0)

    out = write_episode_video(trace, env.scenes[0], caster, tmp_path / "ep.mp4", fps=10)
    reader = imageio.get_reader(out)
    try:
        assert reader.count_frames() == len(trace.base_xy)
        decoded = reader.get_data(0)
    finally:
        reader.close()
    assert decoded.shape == (*frames.size, 3)
    # H.264 is lossy: the decoded camera panel is close to the render, not equal.
    assert np.abs(panel("rgb", decoded).astype(int) - rgb0).mean() < 6
