"""PickObj's controller: steer by the target's pixels, walk within reach, grasp. No map."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import torch

from vilabot_warp.conventions import TURN_STEP_RAD
from vilabot_warp.sensors.types import CameraIntrinsics
from vilabot_warp.skills.classical.observation import ForwardMemory, Observation
from vilabot_warp.skills.classical.protocol import (
    action_array,
    env_id_array,
    require_actions,
    require_channels,
)


@dataclass(frozen=True)
class PickConfig:
    """Attributes:
    reach_m: walk closer while the target's nearest point is farther than this horizontally, m ...
    centre_reach_m: ... or the centroid of its seen points is (the grasp test measures the
        object's centre: a towel's or a backpack's near edge can be within reach while its
        centre is not), m.
    search_tilt_rad: while the target is not in view, tilt down to this before turning, rad.
    blocked_move_m: a forward step that moved the base less than this was blocked by furniture:
        no more forward steps this episode (that is as close as it gets), m.
    """

    reach_m: float = 0.7
    centre_reach_m: float = 0.7
    search_tilt_rad: float = float(np.deg2rad(-45.0))
    blocked_move_m: float = 0.05


class PickController:
    """PickObj: centre the target channel's pixels with base turns, walk closer while the target
    is farther than ``reach_m`` (its nearest point) or ``centre_reach_m`` (its seen points'
    centroid; horizontal, from its depth), then take the skill's terminal
    action (``grasp``). While the target is not visible: tilt down to look at the surfaces,
    then turn. Centred means within half a turn step: a 10-degree turn moves the image by about
    a quarter of its width.
    """

    def __init__(self, num_envs: int, channels: tuple[str, ...], action_names: tuple[str, ...],
                 intrinsics: CameraIntrinsics, config: PickConfig | None = None,
                 target_channel: str = "goal_object", terminal: str = "grasp"):
        require_channels(type(self).__name__, (target_channel,), channels)
        need = (terminal, "turn_left", "turn_right")
        self.actions = require_actions(type(self).__name__, need, action_names)
        self.num_envs = num_envs
        self.channels = tuple(channels)
        self.target_channel = target_channel
        self.terminal = terminal
        self.config = config or PickConfig()
        self.intrinsics = intrinsics
        self.steps = np.zeros(num_envs, np.int64)
        self.memory = ForwardMemory(num_envs, self.actions.get("move_forward", -2))
        self.blocked = np.zeros(num_envs, bool)

    def reset(self, env_ids) -> None:
        ids = env_id_array(env_ids)
        self.steps[ids] = 0
        self.memory.reset(ids)
        self.blocked[ids] = False

    def act(self, obs, active=None) -> torch.Tensor:
        """(N,) actions, decided for every env (``active`` is accepted and not needed: this is cheap)."""
        ob = Observation.from_obs(obs, self.channels, self.intrinsics)
        self.blocked |= self.memory.stalled(ob.xy, self.config.blocked_move_m)
        out = np.array([self._decide(e, ob) for e in range(ob.num_envs)], np.int64)
        self.steps += 1
        self.memory.record(out, ob.xy)
        return torch.as_tensor(out, dtype=torch.long)

    def taken(self, actions) -> None:
        """The actions (N,) the env executed after the last ``act`` (see ``Controller``)."""
        self.memory.last_action[:] = action_array(actions)

    def _decide(self, e: int, ob: Observation) -> int:
        A, cfg = self.actions, self.config
        w = ob.depth.shape[2]
        sel = ob.masks[self.target_channel][e] & ob.valid[e]
        if not sel.any():
            if ob.tilt[e] > cfg.search_tilt_rad and "tilt_down" in A:
                return A["tilt_down"]
            return A["turn_left"]
        uu = np.nonzero(sel)[1]
        du = (uu.mean() + 0.5 - 0.5 * w) / w
        pts = ob.points[e][sel]
        pts = pts[np.isfinite(pts[:, 0])]
        horiz = np.linalg.norm(pts[:, :2] - ob.xy[e], axis=1).min() if len(pts) else np.inf
        centre = np.linalg.norm(pts[:, :2].mean(axis=0) - ob.xy[e]) if len(pts) else np.inf
        half_step = 0.5 * np.rad2deg(TURN_STEP_RAD) / self.intrinsics.hfov_deg
        turn = A["turn_left" if du < 0 else "turn_right"]
        far = horiz > cfg.reach_m or centre > cfg.centre_reach_m
        if far and "move_forward" in A and not self.blocked[e]:
            return turn if abs(du) > half_step else A["move_forward"]
        return turn if abs(du) > half_step else A[self.terminal]
