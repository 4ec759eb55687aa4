"""A composed episode in the env: one robot runs FindPer and then FindObj without a reset, and
the envs of one batch can be in different skills at the same step."""

from __future__ import annotations

import numpy as np
import pytest
import torch

from vilabot_warp.env.config import EnvConfig
from vilabot_warp.env.task import StageGoal
from vilabot_warp.env.world import build_world, intrinsics_of
from vilabot_warp.skills import make_env, make_skill
from vilabot_warp.skills.classical import make_controller


@pytest.fixture(scope="module")
def world():
    return build_world(EnvConfig(scenes=("box_home",), caster_backend="warp"))


def _run_stage(env, ctrl, task, max_steps=200):
    """Step env 0 with ``ctrl`` until its stage ends; (success, steps)."""
    obs = env.get_observations()
    for _ in range(max_steps):
        obs, _, dones, extras = env.step(ctrl.act(env.view_for(obs, task)))
        if bool(dones[0]):
            return bool(extras["success"][0]), int(extras["episode_steps"][0])
    return False, max_steps


def test_find_per_then_find_obj_in_one_env_without_a_reset(world):
    cfg = EnvConfig(num_envs=1, scenes=("box_home",), max_episode_steps=200, auto_reset=False,
                    caster_backend="warp")
    env = make_env(cfg, world=world, skills=("find_per", "find_obj"))
    assert env.channel_names == ("goal_object", "start_receptacle", "person")
    intr = intrinsics_of(cfg)
    per, obj = make_skill("find_per"), make_skill("find_obj")
    ctrl_per = make_controller("find_per", 1, per.channels, per.action_names, intr)
    ctrl_obj = make_controller("find_obj", 1, obj.channels, obj.action_names, intr)
    ok, steps_per = _run_stage(env, ctrl_per, per)
    assert ok and steps_per > 1
    s = env.state
    pose = (s.base_xy.clone(), s.base_yaw.clone(), s.head_tilt.clone())
    clock = int(s.clock[0])
    scene = env.scenes[0]
    goal = StageGoal(object_category="book", start_receptacle="couch", person=int(s.human_id[0]))
    spec = obj.stage_goal(scene, goal, s.base_xy[0].numpy(), s.human_xy[0].numpy())
    obs = env.begin_stage(0, "find_obj", spec)
    # The robot carries on from where FindPer left it; only the skill's counters restart.
    assert torch.equal(s.base_xy, pose[0]) and torch.equal(s.base_yaw, pose[1]) and torch.equal(s.head_tilt, pose[2])
    assert int(s.step[0]) == 0 and int(s.clock[0]) == clock and env.task_of(0).name == "find_obj"
    assert obs["proprio"][0, :2].abs().max() == 0  # the pose observation is relative to the stage start
    view = env.view_for(obs, obj)
    assert view["image"].shape[1] == 3 and view["goal"].shape[1] == 2 * 384
    _, steps_obj = _run_stage(env, ctrl_obj, obj)
    assert int(s.clock[0]) == clock + steps_obj
    # It drove to the new goal (box_home has only two hand-set couch viewpoints, so the 0.1 m
    # test is luck there; the generated homes have a 0.1 m lattice of them).
    vps = torch.from_numpy(spec.viewpoints)
    assert torch.linalg.norm(vps - s.base_xy[0], dim=1).min() < 0.35
    # The success table is the stage's: stopping on a couch viewpoint facing the book succeeds.
    book = torch.from_numpy(scene.center[spec.instances[0], :2])
    s.base_xy[0] = vps[0]
    s.base_yaw[0] = torch.atan2(book[1] - vps[0, 1], book[0] - vps[0, 0])
    s.head_pan[0] = 0.0
    env.refresh()
    _, _, dones, extras = env.step(torch.tensor([env.action_index("stop")]))
    assert bool(dones[0]) and bool(extras["success"][0])


def test_envs_of_one_batch_step_different_skills_with_their_own_actions(world):
    cfg = EnvConfig(num_envs=2, scenes=("box_home",), max_episode_steps=50, auto_reset=False, caster_backend="warp")
    env = make_env(cfg, world=world, skills=("find_per", "pick_obj"))
    place = env.draw_episode(0, 0)
    env.state.skill[1] = env.task_index("pick_obj")
    env.set_episode(1, make_skill("pick_obj").sample_episode(env.scenes[0], np.random.default_rng(3)))
    env.set_episode(0, place)
    assert [env.task_of(i).name for i in range(2)] == ["find_per", "pick_obj"]
    # Action 4 is tilt_up for PickObj; FindPer has only 4 actions, so 4 is refused for env 0.
    with pytest.raises(Exception, match="find_per"):
        env.step(torch.tensor([4, 4]))
    tilt = float(env.state.head_tilt[1])
    yaw0 = float(env.state.base_yaw[0])
    env.step(torch.tensor([2, env.action_index("tilt_up", 1)]))  # env 0 turns left, env 1 tilts up
    assert float(env.state.base_yaw[0]) != yaw0
    assert float(env.state.head_tilt[1]) > tilt
    # Env 1 grasps (its terminal action); env 0 keeps going.
    _, _, dones, _ = env.step(torch.tensor([1, env.action_index("grasp", 1)]))
    assert dones.tolist() == [False, True]


def test_an_untold_start_receptacle_marks_every_receptacle(world):
    """V1.2 / V2.2: FindObj's start-receptacle channel marks every receptacle (the candidates)."""
    cfg = EnvConfig(num_envs=1, scenes=("box_home",), auto_reset=False, caster_backend="warp")
    env = make_env(cfg, world=world, skills=("find_per", "find_obj"))
    s, scene = env.state, env.scenes[0]
    obj = make_skill("find_obj")
    spec = obj.stage_goal(scene, StageGoal(object_category="cup", start_receptacle=None),
                          s.base_xy[0].numpy(), s.human_xy[0].numpy())
    s.base_xy[0] = torch.tensor([3.0, 2.5])
    s.base_yaw[0] = float(np.pi)  # facing the table and the counter
    env.refresh()
    view = env.view_for(env.begin_stage(0, "find_obj", spec), obj)
    names = env.world.caster.class_names
    cls = env.class_image[0]
    receptacles = torch.zeros_like(cls, dtype=torch.bool)
    for name in ("counter", "dining_table", "couch"):
        receptacles |= cls == names.index(name)
    assert receptacles.any()
    assert torch.equal(view["image"][0, 2].bool(), receptacles)
    assert len(spec.viewpoints) > 0  # the cup's table viewpoints count
