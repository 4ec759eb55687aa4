"""rsl-rl ``VecEnv`` with the learned policy's memory groups: PPO on a DAgger-trained actor.

The actor of ``train/dagger_train.py`` reads its own map memory (``EgoMapMemory``: ``egomap``,
``memory`` and, for the short-horizon skills, ``view``) besides ``proprio`` and ``goal``. rsl-rl's
runner only sees what the env returns, so ``MemoryVecEnv`` keeps that memory beside the env: it
folds every observation in once, hands the groups on with the env's ``privileged`` group (for an
asymmetric critic), remembers each action taken, and starts an env's memory afresh where its
episode ended (the env resets itself, so the observation after a done is the new episode's).
"""

from __future__ import annotations

import torch
from rsl_rl.env import VecEnv
from tensordict import TensorDict

from vilabot_warp.env.vec_env import HomeVecEnv
from vilabot_warp.env.world import intrinsics_of
from vilabot_warp.skills.learned.memory import MemoryConfig
from vilabot_warp.skills.learned.policy import LearnedPolicy


class MemoryVecEnv(VecEnv):
    """Args:
        vec: the env as rsl-rl sees it without memory.
        train: the actor's rsl-rl config (``config.json["train"]`` of the DAgger run): only its
            groups matter here.
        memory: the memory the actor was trained with (``config.json["memory"]``).
    """

    def __init__(self, vec: HomeVecEnv, train: dict, memory: MemoryConfig):
        env = vec.env
        self.vec = vec
        self.num_envs, self.num_actions, self.num_categories = vec.num_envs, vec.num_actions, vec.num_categories
        self.max_episode_length, self.device, self.cfg = vec.max_episode_length, vec.device, vec.cfg
        self.policy = LearnedPolicy(train, memory, env.num_envs, env.task.channels, env.task.action_names,
                                    intrinsics_of(env.cfg))
        self.policy.reset(torch.arange(env.num_envs))
        self._obs: TensorDict | None = None

    @property
    def episode_length_buf(self) -> torch.Tensor:
        return self.vec.episode_length_buf

    @episode_length_buf.setter
    def episode_length_buf(self, value: torch.Tensor) -> None:
        self.vec.episode_length_buf = value

    def _groups(self, obs: TensorDict) -> TensorDict:
        groups = self.policy.groups(obs)  # folds this observation into the maps: once a step
        groups["privileged"] = obs["privileged"].detach().cpu()
        return groups.to(self.device)

    def get_observations(self) -> TensorDict:
        if self._obs is None:
            self._obs = self._groups(self.vec.get_observations())
        return self._obs

    def step(self, actions: torch.Tensor):
        self.get_observations()  # the first step's observation is folded in before acting on it
        self.policy.commit(actions.reshape(self.num_envs, -1)[:, 0].long().cpu())
        obs, reward, dones, extras = self.vec.step(actions)
        self.policy.reset(torch.nonzero(dones).flatten().cpu())
        self._obs = self._groups(obs)
        return self._obs, reward, dones, extras
