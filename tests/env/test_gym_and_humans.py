"""The Gymnasium wrapper (gymnasium's own checker, terminal observations) and V2 walking people."""

import numpy as np
import pytest
import torch

from vilabot_warp.env.box_home import PERSON_XY
from vilabot_warp.env.config import EnvConfig
from vilabot_warp.env.world import build_world
from vilabot_warp.errors import UserError
from vilabot_warp.skills import make_env
from vilabot_warp.skills.gym_env import HomeGymEnv


@pytest.fixture(scope="module")
def world():
    return build_world(EnvConfig(num_envs=1, scenes=("box_home",)))


def test_gymnasium_env_checker_passes(world):
    from gymnasium.utils.env_checker import check_env

    env = HomeGymEnv(EnvConfig(scenes=("box_home",), skill="find_per", max_episode_steps=20), world=world)
    check_env(env, skip_render_check=True)


def test_gym_episode_ends_and_needs_a_reset(world):
    env = HomeGymEnv(EnvConfig(scenes=("box_home",), skill="find_per", max_episode_steps=5), world=world)
    obs, info = env.reset(seed=3)
    assert obs["image"].shape == (2, 120, 160) and info["action_names"][0] == "stop"
    for k in range(5):
        obs, _reward, terminated, truncated, info = env.step(1)
        assert not terminated
    assert truncated
    with pytest.raises(UserError):
        env.step(1)
    obs2, _ = env.reset(seed=3)
    obs3, _ = HomeGymEnv(EnvConfig(scenes=("box_home",), skill="find_per"), world=world).reset(seed=3)
    assert np.array_equal(obs2["image"], obs3["image"])


def test_v2_person_walks_to_another_spot_along_free_space(world):
    cfg = EnvConfig(num_envs=2, scenes=("box_home",), skill="find_per", humans_walk=True,
                    human_walk_prob=1.0, human_speed_m_per_step=0.1, max_episode_steps=400)
    env = make_env(cfg, world=world)
    start = env.state.human_xy.clone()
    assert torch.allclose(start, torch.tensor(PERSON_XY, dtype=torch.float32).expand(2, 2))
    turn = torch.full((2,), env.action_index("turn_left"))
    positions = []
    for _ in range(60):
        env.step(turn)
        positions.append(env.state.human_xy.clone())
    p = torch.stack(positions)  # (T, N, 2)
    steps = torch.linalg.norm(p[1:] - p[:-1], dim=-1)
    assert (steps <= 0.1 + 1e-4).all()  # human speed
    # ends at the other anchor (3.0, 1.0)
    assert torch.allclose(p[-1], torch.tensor([3.0, 1.0]).expand(2, 2), atol=1e-4)
    # the walk stays on free space (after leaving the person's own spot, which the grid blocks)
    scene = env.scenes[0]
    moved = p[10:].reshape(-1, 2).numpy()
    assert scene.is_free(moved).all()
    assert env.episode.walk_len.min() > 1


def test_start_walk_sets_the_person_off_mid_episode(world):
    env = make_env(EnvConfig(num_envs=1, scenes=("box_home",), skill="find_per", max_episode_steps=400), world=world)
    turn = torch.full((1,), env.action_index("turn_left"))
    for _ in range(3):
        env.step(turn)
    assert torch.allclose(env.state.human_xy[0], torch.tensor(PERSON_XY, dtype=torch.float32))
    assert env.start_walk([0]).all()
    for _ in range(5):
        env.step(turn)
    moved = torch.linalg.norm(env.state.human_xy[0] - torch.tensor(PERSON_XY, dtype=torch.float32))
    assert 0.3 < moved.item() <= 0.5 + 1e-4  # 5 steps at 0.1 m/step
