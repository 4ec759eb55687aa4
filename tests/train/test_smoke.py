"""Every skill trains for 2 iterations on box_home through train/rsl_train.py, and its checkpoint
loads back through ``eval.checkpoints.load_policy`` and acts, at the evaluation's 160x120."""

import json

import pytest
import torch

from train.rsl_train import SKILL_NAMES, main
from vilabot_warp.env.config import EnvConfig
from vilabot_warp.env.world import build_world
from vilabot_warp.eval.checkpoints import load_policy
from vilabot_warp.skills import make_env


@pytest.fixture(scope="module")
def world():
    return build_world(EnvConfig(num_envs=1, scenes=("box_home",)))


@pytest.mark.parametrize("skill", SKILL_NAMES)
def test_every_skill_trains_two_iterations_and_its_checkpoint_acts(skill, world, tmp_path, capsys):
    out = tmp_path / skill
    assert main(["--skill", skill, "--scenes", "box_home", "--num-envs", "2", "--steps-per-env", "4",
                 "--iterations", "2", "--image", "48x36", "--out", str(out)]) == 0
    lines = [ln for ln in capsys.readouterr().out.splitlines() if ln.startswith("it ")]
    assert len(lines) == 2 and "steps/s" in lines[0]  # one progress line per iteration
    conf = json.loads((out / "config.json").read_text())
    assert set(conf) >= {"env", "train", "action_names", "channels", "run"}
    assert conf["env"]["skill"] == skill and (conf["env"]["image_width"], conf["env"]["image_height"]) == (48, 36)
    assert "privileged" in conf["train"]["obs_groups"]["critic"]
    assert "privileged" not in conf["train"]["obs_groups"]["actor"]  # the actor sees only the robot's senses
    assert (out / "model_1.pt").is_file() and list(out.glob("events.out.tfevents.*"))
    # The evaluation renders 160x120; the actor resamples to the 48x36 it was trained at.
    env = make_env(EnvConfig(num_envs=2, scenes=("box_home",), skill=skill), world=world)
    act = load_policy(str(out), env)
    obs = env.get_observations()
    assert obs["image"].shape[-2:] == (120, 160)
    for _ in range(3):
        a = act(obs)
        assert a.shape == (2,) and a.dtype == torch.long
        assert ((a >= 0) & (a < len(env.task.action_names))).all()
        assert torch.equal(a, act(obs))  # deterministic
        obs, *_ = env.step(a)
