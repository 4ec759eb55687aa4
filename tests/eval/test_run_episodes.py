"""``eval.skill_eval.run_episodes``, the episode loop of ``vilabot skill-eval`` and of the stop-frame
count: each env runs exactly its share of the episodes, and the hooks see what they should."""

import numpy as np
import torch

from vilabot_warp.eval.skill_eval import run_episodes


class CountdownEnv:
    """K envs; env i's episodes last i + 1 steps, and a done env starts its next one at once (as
    ``HomeEnv.step`` does). Observations are each env's step in its episode."""

    def __init__(self, num_envs: int):
        self.num_envs = num_envs
        self.t = torch.zeros(num_envs, dtype=torch.long)

    def get_observations(self):
        return self.t.clone()

    def step(self, actions):
        self.t += 1
        dones = self.t >= torch.arange(1, self.num_envs + 1)
        steps = self.t.clone()
        self.t[dones] = 0
        return self.t.clone(), None, dones, {"steps": steps}


def test_each_env_runs_its_share_and_the_hooks_see_the_step():
    env = CountdownEnv(3)
    resets, done, past, actives = [], [], [], []

    def act(obs, active):
        actives.append(active.copy())
        return torch.zeros(env.num_envs)

    def reset(ids):  # the policy's reset: its memory of the envs that start a new episode
        resets.append(sorted(ids.tolist()))

    def before_step(obs):
        return obs.clone()  # what the actions were chosen from

    def episode_done(i, seen, extras):
        done.append(i)
        assert int(extras["steps"][i]) == i + 1 and int(seen[i]) == i  # the frame before the last step

    run_episodes(env, act, reset, 7, "test", progress=False, before_step=before_step,
                 episode_done=episode_done, past_share=past.append)
    # 7 episodes over 3 envs: env 0 runs episodes 0, 3, 6, env 1 runs 1, 4, env 2 runs 2, 5
    assert sorted(done) == [0, 0, 0, 1, 1, 2, 2]
    assert resets[0] == [0, 1, 2]  # all envs start fresh
    assert all(not a[0] for a in actives[3:]) and actives[0].all()  # env 0 is idle once its share is done
    # the envs keep stepping past their share; what they end then is not counted, but told
    assert sorted(past) == [0, 0, 0, 1]
    assert len(actives) == 6  # env 2's second 3-step episode ends at step 6, the last
    np.testing.assert_array_equal(actives[-1], [False, False, True])
