"""rsl-rl 5.5 ``VecEnv`` adapter over ``HomeEnv``.

Observation groups (TensorDict): ``image`` (N, 1 + C, H, W) depth m + semantic channels,
``proprio`` (N, 10), and ``goal`` (N, 384 k) for skills with category embeddings. Self-resetting;
``extras["time_outs"]`` marks time-limit ends, ``extras["log"]`` holds the raw reward terms and
``/success/<skill>`` over the episodes that ended. Actions: (N, 1) float action indices from
``CategoricalDistribution`` (``num_actions`` is 1; ``num_categories`` is the skill's action count).
"""

from __future__ import annotations

import dataclasses

import torch
from rsl_rl.env import VecEnv
from tensordict import TensorDict

from vilabot_warp.env.batched_env import HomeEnv


class HomeVecEnv(VecEnv):
    """Args: env: the batched env to expose to rsl-rl."""

    def __init__(self, env: HomeEnv):
        self.env = env
        self.num_envs = env.num_envs
        self.num_actions = 1
        self.num_categories = env.num_actions
        self.max_episode_length = env.max_episode_length
        self.device = env.device
        self.cfg = dataclasses.asdict(env.cfg)

    @property
    def episode_length_buf(self) -> torch.Tensor:
        return self.env.episode_length_buf

    @episode_length_buf.setter
    def episode_length_buf(self, value: torch.Tensor) -> None:
        self.env.episode_length_buf = value

    def get_observations(self) -> TensorDict:
        return self.env.get_observations()

    def step(self, actions: torch.Tensor):
        obs, reward, dones, extras = self.env.step(actions.reshape(self.num_envs, -1)[:, 0])
        return obs, reward, dones.long(), {"time_outs": extras["time_outs"], "log": extras["log"]}
