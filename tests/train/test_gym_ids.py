"""The six skills under Gymnasium ids: registration is cheap, and a torch policy trains through
``gymnasium.make("vilabot/FindPer-v0", ...)`` (a few REINFORCE updates)."""

import subprocess
import sys

import gymnasium
import numpy as np
import torch

import vilabot_warp.gym as vgym
from vilabot_warp.skills.registry import SKILLS


def test_every_skill_has_an_id_and_importing_the_ids_builds_nothing():
    assert sorted(vgym.GYM_IDS.values()) == sorted(SKILLS)
    for env_id, skill in vgym.GYM_IDS.items():
        spec = gymnasium.spec(env_id)
        assert spec.entry_point == vgym.ENTRY_POINT and spec.kwargs == {"skill": skill}
    code = "import sys, vilabot_warp.gym; print(sorted(m for m in ('torch', 'taichi', 'warp') if m in sys.modules))"
    ran = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert ran.stdout.strip() == "[]"


def test_a_torch_policy_trains_through_the_gymnasium_id():
    env = gymnasium.make("vilabot/FindPer-v0", scenes=("box_home",), image_width=48, image_height=36,
                         max_episode_steps=8)
    assert env.unwrapped.env.task.name == "find_per"
    obs, info = env.reset(seed=3)
    assert env.observation_space.contains(obs) and info["action_names"][0] == "stop"
    c = obs["image"].shape[0]
    torch.manual_seed(0)
    policy = torch.nn.Sequential(torch.nn.Linear(c * 4 + 10, 16), torch.nn.Tanh(),
                                 torch.nn.Linear(16, env.action_space.n))
    opt = torch.optim.Adam(policy.parameters(), lr=1e-2)
    start = [p.detach().clone() for p in policy.parameters()]

    def features(o):
        img = torch.nn.functional.adaptive_avg_pool2d(torch.as_tensor(o["image"])[None], 2).flatten()
        return torch.cat([img, torch.as_tensor(o["proprio"])])

    returns = []
    for episode in range(2):  # REINFORCE: sample, then push up log-probs weighted by the return
        obs, _ = env.reset(seed=episode)
        logps, rewards, done = [], [], False
        while not done:
            dist = torch.distributions.Categorical(logits=policy(features(obs)))
            a = dist.sample()
            obs, r, terminated, truncated, info = env.step(int(a))
            assert isinstance(info["success"], bool)
            logps.append(dist.log_prob(a))
            rewards.append(r)
            done = terminated or truncated
        assert len(rewards) <= 8  # the id's TimeLimit
        ret = float(np.sum(rewards))
        returns.append(ret)
        loss = -(torch.stack(logps).sum() * (ret - 0.0 if abs(ret) > 1e-6 else 1.0))
        opt.zero_grad()
        loss.backward()
        opt.step()
    assert all(np.isfinite(returns))
    assert any(not torch.equal(p0, p) for p0, p in zip(start, policy.parameters()))
    env.close()
