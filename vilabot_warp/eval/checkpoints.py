"""The one loader of skill policies trained by ``train/rsl_train.py``: check, then ``act(obs)``.

A checkpoint's folder holds ``config.json`` (the env and rsl-rl configs the run resolved); the
actor is rebuilt from it and acts deterministically (the most likely action). ``read_checkpoint``
is cheap and runs before any home is built, so a wrong path, a policy of another skill or a file
that is not a checkpoint is one clear line at once.
"""

from __future__ import annotations

import json
import pickle
from dataclasses import dataclass
from pathlib import Path

import torch

from vilabot_warp.errors import UserError


@dataclass(frozen=True)
class Checkpoint:
    """A checked checkpoint. Attributes: path; config: the run's ``config.json``; state: the saved dicts."""

    path: Path
    config: dict
    state: dict


def resolve_checkpoint_path(policy: str) -> Path:
    """A ``.pt`` file, or a folder (``checkpoints/<skill>/``): its ``policy.pt`` or newest ``model_*.pt``."""
    path = Path(policy)
    if path.is_dir():
        if (path / "policy.pt").is_file():
            return path / "policy.pt"
        models = sorted(path.glob("model_*.pt"), key=lambda p: int(p.stem.split("_")[-1]) if p.stem.split("_")[-1].isdigit() else -1)
        if models:
            return models[-1]
        raise UserError(f"{policy}: no policy.pt or model_*.pt in that folder")
    if not path.is_file():
        raise UserError(f"no such checkpoint: {policy} (or say --policy heuristic)")
    return path


def read_checkpoint(policy: str, skill: str) -> Checkpoint:
    """Check ``policy`` is an rsl-rl checkpoint of ``skill`` with its config; raise ``UserError`` if not."""
    path = resolve_checkpoint_path(policy)
    conf_path = path.parent / "config.json"
    if not conf_path.is_file():
        raise UserError(f"{policy}: no config.json beside the checkpoint (train/rsl_train.py writes one)")
    try:
        conf = json.loads(conf_path.read_text())
        trained_skill = conf["env"]["skill"]
        conf["train"]["actor"]
    except (ValueError, KeyError, TypeError) as error:
        raise UserError(f"{conf_path}: not a train/rsl_train.py config ({error})") from error
    if trained_skill != skill:
        raise UserError(f"{policy} was trained for skill {trained_skill!r}, not {skill!r}")
    try:
        state = torch.load(path, map_location="cpu", weights_only=False)
    except (RuntimeError, OSError, EOFError, pickle.UnpicklingError, ValueError) as error:
        raise UserError(f"cannot load checkpoint {path}: {type(error).__name__}: {error}") from error
    if not isinstance(state, dict) or "actor_state_dict" not in state:
        raise UserError(f"{path} is not an rsl-rl checkpoint (no actor_state_dict)")
    return Checkpoint(path=path, config=conf, state=state)


def load_policy(policy: str | Checkpoint, env, skill: str | None = None):
    """``act(obs TensorDict) -> (N,) long`` action indices of ``skill`` (default: the env's first).

    ``obs`` may be the env's full observation or already the skill's view (``env.view_for``). A
    checkpoint with a ``memory`` entry in its config (``train/dagger_train.py``) keeps a map per
    env (``skills.learned``): ``act.reset(env_ids)`` must be called at every episode (or stage)
    start of those envs; for the others it does nothing.
    """
    task = env.tasks[env.task_index(skill)] if skill else env.task
    ckpt = policy if isinstance(policy, Checkpoint) else read_checkpoint(str(policy), task.name)
    conf = ckpt.config
    if tuple(conf.get("action_names", task.action_names)) != tuple(task.action_names):
        raise UserError(f"checkpoint {ckpt.path} was trained with actions {conf['action_names']}, "
                        f"the skill has {list(task.action_names)}")

    def view(obs):
        if obs["image"].shape[1] == 1 + len(task.channels):
            return obs  # already the skill's view (the composed runner hands one over)
        return env.view_for(obs, task)

    example = view(env.get_observations())
    try:
        if "memory" in conf:
            act = _memory_policy(conf, ckpt, env, task, view, example)
        else:
            act = _plain_policy(conf, ckpt, env, view, example)
    except (RuntimeError, KeyError, TypeError, ValueError) as error:
        raise UserError(f"checkpoint {ckpt.path} does not fit this env: {type(error).__name__}: {error}") from error
    return act


def _plain_policy(conf, ckpt, env, view, example):
    from rsl_rl.utils import resolve_class

    actor_class, actor_cfg = resolve_class(conf["train"]["actor"])
    actor = actor_class(example, conf["train"]["obs_groups"], "actor", 1, **actor_cfg)
    actor.load_state_dict(ckpt.state["actor_state_dict"])
    actor.to(env.device).eval()

    def act(obs) -> torch.Tensor:
        with torch.no_grad():
            return actor(view(obs).to(env.device))[:, 0].long()

    act.reset = lambda env_ids: None
    return act


def _memory_policy(conf, ckpt, env, task, view, example):
    from vilabot_warp.env.world import intrinsics_of
    from vilabot_warp.skills.learned.memory import MemoryConfig
    from vilabot_warp.skills.learned.policy import LearnedPolicy

    learned = LearnedPolicy(conf["train"], MemoryConfig.from_dict(conf["memory"]), env.num_envs, task.channels,
                            task.action_names, intrinsics_of(env.cfg))
    # Build the actor from a throw-away memory's groups, so the live memory starts empty.
    probe = LearnedPolicy(conf["train"], learned.memory.config, env.num_envs, task.channels, task.action_names,
                          intrinsics_of(env.cfg))
    actor = probe.ensure_actor(probe.groups(example))
    actor.load_state_dict(ckpt.state["actor_state_dict"])
    actor.eval()
    learned.actor = actor

    def act(obs) -> torch.Tensor:
        return learned.act(view(obs)).to(env.device)

    act.reset = learned.reset
    act.learned = learned
    return act
