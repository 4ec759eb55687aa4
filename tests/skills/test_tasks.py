"""Each skill's success test on scripted cases in box_home that must pass and must fail."""

import dataclasses
import math

import numpy as np
import pytest
import torch

from vilabot_warp.env.box_home import PERSON_XY
from vilabot_warp.env.config import EnvConfig
from vilabot_warp.env.world import build_world
from vilabot_warp.robot import arm
from vilabot_warp.skills import make_env

APPLE = np.array([0.64, 0.29, 0.94])


@pytest.fixture(scope="module")
def world():
    return build_world(EnvConfig(num_envs=1, scenes=("box_home",)))


def env_for(world, skill):
    return make_env(EnvConfig(num_envs=1, scenes=("box_home",), skill=skill, max_episode_steps=100), world=world)


def spec_where(env, pred):
    for k in range(200):
        spec = env.draw_episode(0, k)
        if pred(spec):
            return spec
    raise AssertionError("no such episode")


def run(env, spec, xy, yaw, actions, tilt=None, pan=0.0):
    """Start ``spec`` with the base at (xy, yaw), take ``actions`` by name; the last step's success."""
    env.set_episode(0, spec)
    s = env.state
    s.base_xy[0] = torch.tensor(xy, dtype=torch.float32)
    s.base_yaw[0] = yaw
    s.head_pan[0] = pan
    if tilt is not None:
        s.head_tilt[0] = tilt
    env.refresh()
    for name in actions:
        _, _, done, extras = env.step(torch.tensor([env.action_index(name)]))
    assert bool(done[0]) == (actions[-1] == env.skill.terminal_action)
    return bool(extras["success"][0])


def tilt_at(xy, target):
    return math.atan2(target[2] - 1.31, math.dist(xy, target[:2]))


# ---- FindPer ---------------------------------------------------------------------------------------
def test_find_per(world):
    env = env_for(world, "find_per")
    spec = env.draw_episode(0, 0)
    px, py = PERSON_XY
    assert run(env, spec, (px - 0.9, py), 0.0, ["stop"])
    assert not run(env, spec, (px - 1.1, py), 0.0, ["stop"])  # too far
    assert not run(env, spec, (px - 0.9, py), math.pi, ["stop"])  # facing away
    assert not run(env, spec, (px - 0.9, py), math.radians(25), ["stop"])  # just outside hfov/2
    assert run(env, spec, (px - 0.9, py), math.radians(18), ["stop"])
    assert run(env, spec, (px - 0.9, py), math.pi / 2, ["stop"], pan=-math.pi / 2)  # head turned to them
    assert not run(env, spec, (px - 0.9, py), 0.0, ["move_forward"])  # not stopped: no success yet


# ---- FindObj ---------------------------------------------------------------------------------------
def test_find_obj(world):
    env = env_for(world, "find_obj")
    spec = spec_where(env, lambda s: s.classes["goal_object"] == "apple")
    assert spec.classes["start_receptacle"] == "counter"
    assert run(env, spec, (0.64, 0.95), -math.pi / 2, ["stop"])
    assert run(env, spec, (0.70, 0.90), -math.pi / 2, ["stop"])  # 0.078 m from the viewpoint
    assert not run(env, spec, (0.64, 1.10), -math.pi / 2, ["stop"])  # 0.15 m from the viewpoint
    assert not run(env, spec, (0.64, 0.95), math.pi / 2, ["stop"])  # facing away from the apple
    assert not run(env, spec, (1.55, 1.7), math.pi / 2, ["stop"])  # a viewpoint of another receptacle


def test_find_obj_counts_every_viewpoint_of_a_many_receptacle_episode(world):
    # A category on several receptacles brings all their viewpoints (up to 1024 each): the
    # env's tables grow rather than drop the ones past their initial width.
    env = env_for(world, "find_obj")
    spec = spec_where(env, lambda s: s.classes["goal_object"] == "apple")
    far = np.tile(np.array([[9.0, 9.0]], np.float32), (600, 1))
    padded = dataclasses.replace(spec, viewpoints=np.concatenate([far, np.asarray(spec.viewpoints, np.float32)]),
                                 face=np.concatenate([far, np.asarray(spec.face, np.float32)]))
    assert run(env, padded, (0.64, 0.95), -math.pi / 2, ["stop"])
    assert env.vp_xy.shape[1] >= 600 + len(spec.viewpoints)
    assert not run(env, padded, (0.64, 1.10), -math.pi / 2, ["stop"])


# ---- GazeAtObj --------------------------------------------------------------------------------------
def test_gaze_at_obj(world):
    env = env_for(world, "gaze_at_obj")
    spec = spec_where(env, lambda s: s.classes["goal_object"] == "apple")
    xy = (0.64, 0.95)
    assert run(env, spec, xy, -math.pi / 2, ["stop"], tilt=tilt_at(xy, APPLE))
    assert not run(env, spec, xy, -math.pi / 2, ["stop"], tilt=tilt_at(xy, APPLE) + math.radians(20))
    far = (0.64, 1.25)  # 0.96 m from the apple, still centred on it
    assert not run(env, spec, far, -math.pi / 2, ["stop"], tilt=tilt_at(far, APPLE))
    # tilting the head down onto the apple, then stopping, succeeds
    assert run(env, spec, xy, -math.pi / 2, ["tilt_down", "stop"], tilt=tilt_at(xy, APPLE) + math.radians(10))


def test_gaze_at_obj_goal_instances_past_the_initial_table_width_count(world):
    # An episode may list more goal instances than goal_ids starts with (16): the table grows.
    env = env_for(world, "gaze_at_obj")
    spec = spec_where(env, lambda s: s.classes["goal_object"] == "apple")
    padded = dataclasses.replace(spec, instances=np.array([0] * 20 + list(spec.instances), np.int64))
    xy = (0.64, 0.95)
    assert run(env, padded, xy, -math.pi / 2, ["stop"], tilt=tilt_at(xy, APPLE))
    assert env.goal_ids.shape[1] >= 20 + len(spec.instances)


# ---- PickObj -----------------------------------------------------------------------------------------
def test_pick_obj(world):
    env = env_for(world, "pick_obj")
    spec = spec_where(env, lambda s: s.classes["goal_object"] == "apple")
    xy = (0.64, 0.95)
    assert run(env, spec, xy, -math.pi / 2, ["grasp"], tilt=tilt_at(xy, APPLE))
    assert not run(env, spec, xy, math.pi / 2, ["grasp"], tilt=tilt_at(xy, APPLE))  # not visible
    far = (0.64, 1.5)  # visible but 1.21 m away
    assert not run(env, spec, far, -math.pi / 2, ["grasp"], tilt=tilt_at(far, APPLE))


def test_a_held_object_moves_with_the_gripper(world):
    env = env_for(world, "find_tar")
    assert env.state.held[0] > 0
    for name in ["move_forward", "turn_left", "turn_left", "move_forward"]:
        env.step(torch.tensor([env.action_index(name)]))
        s = env.state
        g = arm.gripper_point_w(s.base_xy, s.base_yaw, s.lift, s.extension)[0]
        c = env.inst_center[s.scene[0], s.held[0]]
        assert torch.allclose(c + s.object_motion[0, :3], g, atol=1e-5)
        assert s.moved_object[0] == s.held[0]


# ---- FindTar -----------------------------------------------------------------------------------------
def test_find_tar(world):
    env = env_for(world, "find_tar")
    spec = spec_where(env, lambda s: s.classes["target_receptacle"] == "couch")
    assert run(env, spec, (4.0, 3.9), 0.0, ["stop"])
    assert run(env, spec, (3.6, 3.9), 2.0, ["stop"])  # facing does not matter
    assert not run(env, spec, (4.0, 3.7), 0.0, ["stop"])  # 0.2 m off
    assert not run(env, spec, (0.64, 0.95), 0.0, ["stop"])  # a counter viewpoint


# ---- PlaceObj ----------------------------------------------------------------------------------------
def test_place_obj_on_a_receptacle(world):
    env = env_for(world, "place_obj")
    spec = spec_where(env, lambda s: not s.to_person and s.classes["target_receptacle"] == "dining_table")
    up3, ext4 = ["lift_up"] * 3, ["extend"] * 4
    assert run(env, spec, (1.55, 1.7), math.pi / 2, up3 + ext4 + ["release"])
    # extending into the table first is refused and counts a collision: fails even if it ends well
    assert not run(env, spec, (1.55, 1.7), math.pi / 2, ["extend"] + up3 + ext4 + ["release"])
    # releasing over the floor fails
    assert not run(env, spec, (1.55, 1.7), math.pi / 2, up3 + ["release"])
    # too high above the table (0.35 m limit): lift to 1.1
    assert not run(env, spec, (1.55, 1.7), math.pi / 2, ["lift_up"] * 5 + ext4 + ["release"])


def test_place_obj_hand_over_to_the_person(world):
    env = env_for(world, "place_obj")
    spec = spec_where(env, lambda s: s.to_person)
    px, py = PERSON_XY
    assert run(env, spec, (px - 0.9, py), 0.0, ["extend"] * 3 + ["release"])
    assert not run(env, spec, (px - 0.9, py), 0.0, ["release"])  # arm not held out
    assert not run(env, spec, (px - 0.9, py), math.pi / 2, ["extend"] * 3 + ["release"])  # held out sideways


def test_the_held_object_is_rendered_at_the_gripper_not_where_it_was(world):
    env = env_for(world, "find_tar")
    spec = env.draw_episode(0, 0)
    apple = int(env.scenes[0].instances_of_class("apple")[0])
    xy = (0.64, 0.95)
    look_at_spot = tilt_at(xy, APPLE)

    spec.held = 0
    env.set_episode(0, spec)
    run(env, spec, xy, -math.pi / 2, ["turn_left", "turn_right"], tilt=look_at_spot)
    assert apple in env.instance_image[0].unique().tolist()  # on the counter, in view

    spec.held = apple
    run(env, spec, xy, -math.pi / 2, ["turn_left", "turn_right"], tilt=look_at_spot)
    assert apple not in env.instance_image[0].unique().tolist()  # gone from the counter

    # hold it out in front of the camera: arm fully out at 1.1 m, head tilted to the gripper
    s = env.state
    s.base_xy[0] = torch.tensor([3.0, 2.5])
    s.base_yaw[0] = 0.0
    s.lift[0], s.extension[0] = arm.LIFT_MAX_M, arm.ARM_EXTENSION_MAX_M
    s.head_tilt[0] = math.atan2(arm.LIFT_MAX_M - 1.31, arm.ARM_REACH_M)
    env.refresh()
    h, w = env.instance_image.shape[1:]
    assert int(env.instance_image[0, h // 2, w // 2]) == apple
