"""``make_controller``: the heuristic controller of a skill, by the skill's name."""

from __future__ import annotations

import dataclasses

from vilabot_warp.errors import UserError
from vilabot_warp.sensors.types import CameraIntrinsics
from vilabot_warp.skills.classical.find_object import FindObjectController
from vilabot_warp.skills.classical.find_person import FindPersonController
from vilabot_warp.skills.classical.find_target import FindTargetController
from vilabot_warp.skills.classical.gaze import GazeController
from vilabot_warp.skills.classical.pick import PickController
from vilabot_warp.skills.classical.place import PlaceController
from vilabot_warp.skills.classical.protocol import Controller

#: Skill name -> navigation controller class (constructor: num_envs, channels, action_names, intrinsics).
NAV_CONTROLLERS = {
    "find_per": FindPersonController,
    "find_obj": FindObjectController,
    "find_tar": FindTargetController,
}
#: Skill name -> controller class whose constructor also takes ``terminal`` (the skill's end action).
TERMINAL_CONTROLLERS = {
    "gaze_at_obj": (GazeController, "stop"),
    "pick_obj": (PickController, "grasp"),
}
#: Skill name -> controller class that takes no terminal action (PlaceObj always releases).
OTHER_CONTROLLERS = {
    "place_obj": PlaceController,
}


def make_controller(skill: str, num_envs: int, channels, action_names, intrinsics: CameraIntrinsics,
                    terminal_action: str | None = None, nav_overrides: dict | None = None) -> Controller:
    """The heuristic controller of ``skill`` for a batch of ``num_envs``: ``act(obs[, active])``
    -> (N,) long action indices into ``action_names``, ``reset(env_ids)``.

    ``channels``: the names of the observation image's channels after depth; ``terminal_action``:
    the skill's end action, where it has a choice (GazeAtObj's ``stop``, PickObj's ``grasp``
    by default); ``nav_overrides``: ``NavConfig`` fields a navigation skill's controller takes
    instead of its defaults (``skill_eval.make_policy``'s ``verify_stop_px`` with ``--seg pred``).
    """
    channels, action_names = tuple(channels), tuple(action_names)
    if skill in NAV_CONTROLLERS:
        cls = NAV_CONTROLLERS[skill]
        config = dataclasses.replace(cls.default_config, **nav_overrides) if nav_overrides else None
        return cls(num_envs, channels, action_names, intrinsics, config)
    if skill in TERMINAL_CONTROLLERS:
        cls, default_terminal = TERMINAL_CONTROLLERS[skill]
        return cls(num_envs, channels, action_names, intrinsics, terminal=terminal_action or default_terminal)
    if skill in OTHER_CONTROLLERS:
        return OTHER_CONTROLLERS[skill](num_envs, channels, action_names, intrinsics)
    known = sorted([*NAV_CONTROLLERS, *TERMINAL_CONTROLLERS, *OTHER_CONTROLLERS])
    raise UserError(f"no heuristic controller for skill {skill!r}; known: {known}")
