"""What every classical controller is: ``Controller``, and the checks their constructors share.

A controller drives one skill for a batch of ``num_envs`` envs from the observations alone (the
TensorDict the env returns: ``image``, ``proprio``, maybe ``goal``) plus what its constructor is
told (channel names, action names, camera intrinsics, the terminal action). It never reads the
env's internals.
"""

from __future__ import annotations

from typing import Protocol, runtime_checkable

import numpy as np
import torch

from vilabot_warp.errors import UserError


@runtime_checkable
class Controller(Protocol):
    """The heuristic controller of one skill, for a batch of envs.

    ``reset(env_ids)`` at every episode start of those envs (a tensor, a sequence or a scalar of
    env indices); ``act(obs, active)`` once per env step: (N,) long action indices into the
    skill's ``action_names``. ``active`` (N,) bool, optional: the envs whose actions matter (an
    evaluator's envs that have run their share of episodes are not); a controller may skip the
    others' work and give them any valid action, or ignore it.

    ``taken(actions)``, after ``act``, only where another driver chose what the env executed (a
    DAgger student, or a user steering): (N,) long action indices. A controller remembers its own
    last action to read the next observation (did a forward step stall? was an arm motion
    refused?); without this it would read a student's turn as its own blocked forward step, mark
    an obstacle that is not there, and label the student's states from that false map.
    """

    num_envs: int

    def reset(self, env_ids) -> None: ...

    def act(self, obs, active=None) -> torch.Tensor: ...

    def taken(self, actions) -> None: ...


def env_id_array(env_ids) -> np.ndarray:
    """(K,) int64 numpy env indices from a tensor, a sequence or a scalar (``reset``'s argument)."""
    return np.asarray(env_ids.cpu() if isinstance(env_ids, torch.Tensor) else env_ids, np.int64).reshape(-1)


#: ``taken``'s argument, (N,) int64 numpy action indices from a tensor or a sequence: the same
#: conversion as ``env_id_array``'s.
action_array = env_id_array


def require_channels(owner: str, need, channels) -> None:
    """UserError unless every semantic channel in ``need`` is one of the skill's ``channels``."""
    missing = [c for c in need if c not in channels]
    if missing:
        raise UserError(f"{owner} needs semantic channels {missing}; the skill has {tuple(channels)}")


def require_actions(owner: str, need, action_names) -> dict[str, int]:
    """The skill's action name -> index table, or UserError when an action in ``need`` is missing."""
    missing = [a for a in need if a not in action_names]
    if missing:
        raise UserError(f"{owner} needs actions {missing}; the skill has {tuple(action_names)}")
    return {a: i for i, a in enumerate(action_names)}
