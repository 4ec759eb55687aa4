"""rsl-rl 5.5 ``VecEnv`` adapter over ``HomeEnv``.

Observation groups (TensorDict): ``image`` (N, 1 + C, H, W) depth m + semantic channels,
``proprio`` (N, 10), ``goal`` (N, 384 k) for skills with category embeddings, and ``privileged``
(N, PRIVILEGED_DIM) for the critic only (``privileged_state``): what the simulator knows and the
robot does not, so that an asymmetric critic (rsl-rl's ``obs_groups``) can value a state the
actor only half sees. The actor's groups are the robot's senses; ``load_policy`` never builds
this group. Self-resetting; ``extras["time_outs"]`` marks time-limit ends, ``extras["log"]``
holds the raw reward terms and ``/success/<skill>`` over the episodes that ended. Actions: (N, 1)
float action indices from ``CategoricalDistribution`` (``num_actions`` is 1; ``num_categories``
is the skill's action count).
"""

from __future__ import annotations

import dataclasses

import torch
from rsl_rl.env import VecEnv
from tensordict import TensorDict

from vilabot_warp.env.batched_env import HomeEnv

#: Width of the ``privileged`` group (see ``privileged_state``).
PRIVILEGED_DIM = 9
#: Geodesic distances are clipped here, m: beyond it "far" is all the critic needs.
MAX_GEODESIC_M = 30.0


def privileged_state(env: HomeEnv) -> torch.Tensor:
    """(N, PRIVILEGED_DIM) float32 per env, the robot's base frame (x ahead, y left), m:

    0. geodesic distance from the base to the skill's goal now (0 when the skill has no goal map
       or the base is off the grid), clipped to MAX_GEODESIC_M; 1. 1 where that distance is known;
    2, 3. the nearest success viewpoint (dx, dy); 4. 1 where the skill has viewpoints;
    5, 6. the goal itself (dx, dy): the goal instance's centre, or the person when the skill is
       about the person (FindPer, a hand-over); 7. 1 where there is such a goal;
    8. the fraction of the episode's time limit used (a time-limited return depends on it).
    """
    s, ep = env.state, env.episode
    n = env.num_envs
    out = torch.zeros(n, PRIVILEGED_DIM, device=env.device)
    c, sn = torch.cos(s.base_yaw), torch.sin(s.base_yaw)

    def to_base(xy: torch.Tensor) -> torch.Tensor:  # (N, 2) world -> base frame
        d = xy - s.base_xy
        return torch.stack([c * d[:, 0] + sn * d[:, 1], -sn * d[:, 0] + c * d[:, 1]], dim=-1)

    geo = s.geo_prev  # the env updates it to the distance from where the base stands, every step
    known = torch.isfinite(geo)
    out[:, 0] = torch.where(known, geo.clamp(max=MAX_GEODESIC_M), torch.zeros_like(geo))
    out[:, 1] = known.float()
    valid = ep.vp_valid
    dist = torch.linalg.norm(ep.vp_xy - s.base_xy[:, None, :], dim=-1).masked_fill(~valid, float("inf"))
    nearest = ep.vp_xy[torch.arange(n, device=env.device), dist.argmin(dim=1)]
    has_vp = valid.any(dim=1)
    out[:, 2:4] = to_base(nearest) * has_vp[:, None]
    out[:, 4] = has_vp.float()
    goal = ep.goal_ids[:, 0] if ep.goal_ids.shape[1] else torch.zeros(n, dtype=torch.long, device=env.device)
    person = (ep.to_person | (goal == 0)) & (s.human_id > 0)
    has_goal = person | (goal > 0)
    target = torch.where(person[:, None], s.human_xy, env.inst_center[s.scene, goal][:, :2])
    out[:, 5:7] = to_base(target) * has_goal[:, None]
    out[:, 7] = has_goal.float()
    out[:, 8] = s.step.float() / float(env.max_episode_length)
    return out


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

    def _with_privileged(self, obs: TensorDict) -> TensorDict:
        obs["privileged"] = privileged_state(self.env)
        return obs

    def get_observations(self) -> TensorDict:
        return self._with_privileged(self.env.get_observations())

    def step(self, actions: torch.Tensor):
        obs, reward, dones, extras = self.env.step(actions.reshape(self.num_envs, -1)[:, 0])
        return self._with_privileged(obs), reward, dones.long(), {"time_outs": extras["time_outs"],
                                                                  "log": extras["log"]}
