"""A skill's episodes must test the skill: the do-nothing policy (its terminal action at step 0)
succeeds in at most 5% of them, for every skill (issue 12).

Three small homes (the committed demo_home and test_000, the analytic box_home), 12 envs, 10
one-step episodes each: 120 episodes a skill. Before the starts were redrawn this failed for
PickObj (a grasp at once succeeded in about 90% of the episodes), PlaceObj (a release at once
was a hand-over in about a third) and FindTar (a few starts at a viewpoint).
"""

import pytest
import torch

from vilabot_warp.env.config import EnvConfig
from vilabot_warp.env.world import build_world
from vilabot_warp.eval.skill_eval import make_policy
from vilabot_warp.skills import make_env
from vilabot_warp.skills.registry import SKILLS

HOMES = ("demo_home", "test_000", "box_home")
NUM_ENVS = 12
ROUNDS = 10
MAX_SUCCESS = 0.05


@pytest.fixture(scope="module")
def world():
    return build_world(EnvConfig(num_envs=NUM_ENVS, scenes=HOMES, caster_backend="warp"))


@pytest.mark.parametrize("skill", sorted(SKILLS))
def test_the_terminal_action_at_step_0_fails(world, skill):
    env = make_env(EnvConfig(num_envs=NUM_ENVS, scenes=HOMES, skill=skill, caster_backend="warp"), world=world)
    act, reset = make_policy("do-nothing", env)
    reset(torch.arange(NUM_ENVS))
    obs = env.get_observations()
    successes = []
    for _ in range(ROUNDS):
        actions = act(obs)
        assert (actions == env.action_index(env.task.terminal_action)).all()
        obs, _, dones, extras = env.step(actions)
        assert dones.all() and (extras["episode_steps"] == 1).all()  # every episode ended at once
        successes += extras["success"].tolist()
    assert len(successes) == NUM_ENVS * ROUNDS
    rate = sum(successes) / len(successes)
    assert rate <= MAX_SUCCESS, f"{skill}: the do-nothing policy succeeds in {rate:.1%} of its episodes"
