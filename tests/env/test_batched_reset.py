"""Resetting many envs in one batched write gives each env exactly what resetting it alone gives.

``HomeEnv._write_specs`` gathers the episodes' values in numpy and writes each state field once
(``env.episodes``); the composed evaluation writes one env at a time through the same function.
Both must leave the same state and render the same observations, bit for bit.
"""

import dataclasses

import pytest
import torch

from vilabot_warp.env.config import EnvConfig
from vilabot_warp.env.world import build_world
from vilabot_warp.skills import make_env


@pytest.fixture(scope="module")
def world():
    return build_world(EnvConfig(num_envs=1, scenes=("box_home",)))


def _tensors(env):
    out = {f"state.{f.name}": getattr(env.state, f.name) for f in dataclasses.fields(env.state)}
    out.update({f"episode.{f.name}": v for f in dataclasses.fields(env.episode)
                if torch.is_tensor(v := getattr(env.episode, f.name))})
    return out


@pytest.mark.parametrize("skill", ["find_per", "place_obj", "find_tar", "pick_obj"])
def test_one_batched_reset_equals_resets_one_env_at_a_time(world, skill):
    cfg = EnvConfig(num_envs=6, scenes=("box_home",), skill=skill, image_width=32, image_height=24,
                    humans_walk=True, human_walk_prob=0.5)
    batched, single = make_env(cfg, world=world), make_env(cfg, world=world)
    actions = torch.randint(0, batched.num_actions, (5, 6), generator=torch.Generator().manual_seed(2))
    for a in actions:  # leave some state behind for the reset to overwrite
        batched.step(a)
        single.step(a)
    ids = [0, 2, 3, 5]
    batched.state.episode[ids] += 7  # fresh draws, not the episodes the envs began with
    single.state.episode[ids] += 7
    specs = [batched._draw_spec(i) for i in ids]
    batched._write_specs(ids, specs)
    for i, spec in zip(ids, specs):
        single._write_specs([i], [spec])
    a, b = _tensors(batched), _tensors(single)
    for name in a:
        assert torch.equal(torch.nan_to_num(a[name], nan=-7.0), torch.nan_to_num(b[name], nan=-7.0)), name
    assert torch.equal(batched.refresh()["image"], single.refresh()["image"])
    if skill in ("place_obj", "find_tar"):  # these start holding the object
        assert (batched.state.held[ids] > 0).all()
