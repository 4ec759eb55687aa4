"""A Gymnasium ``Env`` for one robot, over ``HomeEnv`` with ``num_envs=1``.

Observations are a ``Dict`` of numpy arrays: ``image`` (1 + C, H, W) float32 (depth m, then the
skill's binary semantic channels), ``proprio`` (10,) float32, and ``goal`` (384 k,) float32 for
skills with category embeddings. Actions: ``Discrete(len(action_names))``; ``info["action_names"]``
names them. ``reset(seed=s)`` restarts the episode stream of seed ``s`` at episode 0;
``reset(options={"episode": k})`` jumps to episode ``k``. Episodes end with ``terminated`` (the
skill's terminal action) or ``truncated`` (the time limit); ``info["success"]`` says whether the
success test passed.

Registered with Gymnasium as ``vilabot/FindPer-v0`` ... ``vilabot/PlaceObj-v0`` by
``vilabot_warp.gym``; ``gymnasium.make(id, **fields)`` passes ``EnvConfig`` fields (``scenes``,
``image_width``, ``seed``, ...) or a whole ``cfg`` through to this class.
"""

from __future__ import annotations

import dataclasses

import gymnasium as gym
import numpy as np
import torch

from vilabot_warp.env.config import EnvConfig
from vilabot_warp.errors import UserError
from vilabot_warp.skills.registry import make_env


class HomeGymEnv(gym.Env):
    """Args: cfg: the env config (``num_envs`` is forced to 1; default ``EnvConfig()``); world:
    optional prebuilt world; segmenter: for predicted segmentation; fields: ``EnvConfig`` fields
    that replace the config's (``skill="find_obj"``, ``scenes=("box_home",)``, ...), as
    ``gymnasium.make`` passes them."""

    metadata = {"render_modes": []}  # noqa: RUF012 (gymnasium reads it as a class attribute)

    def __init__(self, cfg: EnvConfig | None = None, world=None, segmenter=None, **fields):
        known = {f.name for f in dataclasses.fields(EnvConfig)}
        unknown = sorted(set(fields) - known)
        if unknown:
            raise UserError(f"HomeGymEnv: unknown EnvConfig field(s) {', '.join(unknown)}")
        if "scenes" in fields:
            fields["scenes"] = (fields["scenes"],) if isinstance(fields["scenes"], str) else tuple(fields["scenes"])
        cfg = dataclasses.replace(cfg or EnvConfig(), **{**fields, "num_envs": 1, "auto_reset": False})
        self.env = make_env(cfg, world=world, segmenter=segmenter)
        obs = self.env.get_observations()
        spaces = {}
        for key in obs.keys():  # noqa: SIM118 (iterating a TensorDict walks its batch)
            shape = tuple(obs[key].shape[1:])
            low = 0.0 if key == "image" else -np.inf
            spaces[key] = gym.spaces.Box(low=low, high=np.inf, shape=shape, dtype=np.float32)
        self.observation_space = gym.spaces.Dict(spaces)
        self.action_space = gym.spaces.Discrete(self.env.num_actions)
        self._episode = 0
        self._needs_reset = True

    def _obs(self, td) -> dict:
        return {k: td[k][0].cpu().numpy().astype(np.float32) for k in td.keys()}  # noqa: SIM118

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        if seed is not None:
            self.env.seed = int(seed)
            self._episode = 0
        if options and "episode" in options:
            self._episode = int(options["episode"])
        td = self.env.reset_to([0], [self._episode])
        self._episode += 1
        self._needs_reset = False
        return self._obs(td), {"action_names": self.env.action_names, "episode": self._episode - 1}

    def step(self, action):
        if self._needs_reset:
            raise UserError("call reset() before step() (and after an episode ends)")
        a = np.asarray(action).reshape(-1)
        if a.size != 1:
            raise UserError(f"one action expected, got {a.size}")
        td, reward, _done, extras = self.env.step(torch.as_tensor(a))
        terminated = bool(extras["terminated"][0])
        truncated = bool(extras["time_outs"][0])
        self._needs_reset = terminated or truncated
        info = {"success": bool(extras["success"][0]), "collisions": int(self.env.state.collisions[0])}
        return self._obs(td), float(reward[0]), terminated, truncated, info
