"""Load a skill policy trained by ``train/rsl_train.py`` for evaluation: ``act(obs) -> actions``.

The checkpoint's folder holds ``config.json`` (the env and rsl-rl configs the run resolved); the
actor is rebuilt from it and acts deterministically (the most likely action).
"""

from __future__ import annotations

import json
from pathlib import Path

import torch

from vilabot_warp.errors import UserError


def load_policy(path: str, env):
    """``act(obs TensorDict) -> (N,) long`` action indices for ``env`` (a ``HomeEnv``)."""
    from rsl_rl.utils import resolve_class

    ckpt = Path(path)
    conf_path = ckpt.parent / "config.json"
    if not ckpt.is_file():
        raise UserError(f"no such checkpoint: {ckpt}")
    if not conf_path.is_file():
        raise UserError(f"{ckpt} has no config.json beside it; was it written by train/rsl_train.py?")
    conf = json.loads(conf_path.read_text())
    skill = conf["env"]["skill"]
    if skill != env.cfg.skill:
        raise UserError(f"checkpoint {ckpt} is a {skill} policy, the env runs {env.cfg.skill}")
    if tuple(conf.get("action_names", env.action_names)) != tuple(env.action_names):
        raise UserError(f"checkpoint {ckpt} was trained with actions {conf['action_names']}, "
                        f"the env has {list(env.action_names)}")
    actor_class, actor_cfg = resolve_class(conf["train"]["actor"])
    actor = actor_class(env.get_observations(), conf["train"]["obs_groups"], "actor", 1, **actor_cfg)
    state = torch.load(ckpt, map_location=env.device, weights_only=False)
    actor.load_state_dict(state["actor_state_dict"])
    actor.to(env.device).eval()

    def act(obs) -> torch.Tensor:
        with torch.no_grad():
            return actor(obs.to(env.device))[:, 0].long()

    return act
