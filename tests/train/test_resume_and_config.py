"""--resume goes on from the last checkpoint (models, optimizer, iteration) through rsl-rl's
OnPolicyRunner.load; the config defaults; the privileged group; the resampling actor."""

import json
import math
import shutil

import numpy as np
import pytest
import torch

from train.config import TRAIN_IMAGE_HEIGHT, TRAIN_IMAGE_WIDTH, TrainConfig
from train.rsl_train import main
from train.runner import HomeRunner, progress_line
from vilabot_warp.env.box_home import PERSON_XY
from vilabot_warp.env.config import EnvConfig
from vilabot_warp.env.vec_env import PRIVILEGED_DIM, HomeVecEnv
from vilabot_warp.env.world import build_world
from vilabot_warp.runtime import stdout_banners_hidden
from vilabot_warp.skills import make_env

TINY = ["--skill", "find_per", "--scenes", "box_home", "--num-envs", "2", "--steps-per-env", "4", "--image", "48x36"]


@pytest.fixture(scope="module")
def world():
    return build_world(EnvConfig(num_envs=1, scenes=("box_home",), image_width=48, image_height=36))


def vec(world, n=2, skill="find_per"):
    return HomeVecEnv(make_env(EnvConfig(num_envs=n, scenes=("box_home",), skill=skill, image_width=48,
                                         image_height=36), world=world))


def test_resume_goes_on_to_the_total_and_loads_models_optimizer_and_iteration(world, tmp_path, capsys):
    out = tmp_path / "run"
    assert main([*TINY, "--iterations", "2", "--save-interval", "1", "--out", str(out)]) == 0
    first = torch.load(out / "model_1.pt", weights_only=False)
    assert first["iter"] == 1
    capsys.readouterr()
    # Nothing to do: 2 of 2 done; no new checkpoint.
    assert main([*TINY, "--iterations", "2", "--resume", str(out)]) == 0
    assert "nothing to do" in capsys.readouterr().out and not (out / "model_2.pt").exists()
    # The same command with more iterations trains exactly the missing ones, into the same folder.
    assert main([*TINY, "--iterations", "4", "--save-interval", "1", "--resume", str(out)]) == 0
    lines = [ln for ln in capsys.readouterr().out.splitlines() if ln.startswith("it ")]
    assert [ln.split("|")[0].split()[1] for ln in lines] == ["3/4", "4/4"]
    assert torch.load(out / "model_3.pt", weights_only=False)["iter"] == 3
    assert json.loads((out / "config.json").read_text())["run"]["resumed_from"].endswith("model_1.pt")

    # A checkpoint of another skill, or one without its config.json: one line, exit 2, nothing written.
    assert main([*TINY[2:], "--skill", "find_tar", "--iterations", "4", "--resume", str(out)]) == 2
    assert "run of skill 'find_per'" in capsys.readouterr().err
    lone = tmp_path / "lone"
    lone.mkdir()
    shutil.copy(out / "model_1.pt", lone / "model_1.pt")
    assert main([*TINY, "--iterations", "4", "--resume", str(lone)]) == 2
    assert "no config.json" in capsys.readouterr().err and sorted(p.name for p in lone.iterdir()) == ["model_1.pt"]

    # HomeRunner.resume puts the saved actor, critic and optimizer state in place.
    env = vec(world)
    conf = json.loads((out / "config.json").read_text())
    with stdout_banners_hidden():
        runner = HomeRunner(env, conf["train"], log_dir=None)
    assert runner.resume(str(out / "model_1.pt")) == 2
    for k, v in first["actor_state_dict"].items():
        assert torch.equal(runner.alg.actor.state_dict()[k], v), k
    for k, v in first["critic_state_dict"].items():
        assert torch.equal(runner.alg.critic.state_dict()[k], v), k
    assert runner.alg.optimizer.state_dict()["state"].keys() == first["optimizer_state_dict"]["state"].keys()

    # A warm-start file with the actor only (behaviour cloning, say) starts PPO at iteration 0.
    warm = tmp_path / "warm"
    warm.mkdir()
    shutil.copy(out / "config.json", warm / "config.json")
    torch.save({"actor_state_dict": first["actor_state_dict"]}, warm / "model_0.pt")
    with stdout_banners_hidden():
        fresh = HomeRunner(vec(world), conf["train"], log_dir=None)
    critic_before = {k: v.clone() for k, v in fresh.alg.critic.state_dict().items()}
    assert fresh.resume(str(warm / "model_0.pt")) == 0
    assert all(torch.equal(fresh.alg.actor.state_dict()[k], v) for k, v in first["actor_state_dict"].items())
    assert all(torch.equal(fresh.alg.critic.state_dict()[k], v) for k, v in critic_before.items())


def test_default_config_is_an_asymmetric_actor_critic_at_the_training_size():
    c = TrainConfig.for_skill(7, has_goal=True).runner_dict()
    assert c["obs_groups"] == {"actor": ["image", "proprio", "goal"], "critic": ["proprio", "privileged"]}
    assert c["actor"]["image_hw"] == [TRAIN_IMAGE_HEIGHT, TRAIN_IMAGE_WIDTH]
    assert c["actor"]["distribution_cfg"]["num_categories"] == 7
    assert c["critic"]["class_name"] == "rsl_rl.models:MLPModel"
    landed = TrainConfig.landed(7, has_goal=True).runner_dict()
    assert landed["critic"]["class_name"] == "rsl_rl.models:CNNModel"
    assert (landed["algorithm"]["num_learning_epochs"], landed["algorithm"]["num_mini_batches"]) == (4, 4)


def test_privileged_state_is_the_goal_in_the_base_frame(world):
    env = vec(world, n=1)
    inner = env.env
    s = inner.state
    s.base_xy[0] = torch.tensor([3.0, float(PERSON_XY[1])])
    s.base_yaw[0] = math.pi / 2  # facing +y: the person (at +x) is on the right, y < 0 in the base frame
    obs = env.get_observations()
    p = obs["privileged"][0]
    assert obs["privileged"].shape == (1, PRIVILEGED_DIM)
    assert p[7] == 1.0  # FindPer's goal is the person
    np.testing.assert_allclose(p[5:7].numpy(), [0.0, -(PERSON_XY[0] - 3.0)], atol=1e-4)
    s.base_yaw[0] = 0.0
    p = env.get_observations()["privileged"][0]
    np.testing.assert_allclose(p[5:7].numpy(), [PERSON_XY[0] - 3.0, 0.0], atol=1e-4)
    assert p[8] == float(s.step[0]) / env.max_episode_length
    # After a step the geodesic distance is the env's own (the shaping term's), from where the base stands.
    obs, *_ = env.step(torch.tensor([[1.0]]))
    geo = float(inner.state.geo_prev[0])
    assert obs["privileged"][0, 1] == float(math.isfinite(geo))
    if math.isfinite(geo):
        assert obs["privileged"][0, 0] == pytest.approx(min(geo, 30.0))


def test_the_actor_resamples_any_render_to_its_training_size():
    from rsl_rl.utils import resolve_class
    from tensordict import TensorDict

    conf = TrainConfig.for_skill(4, has_goal=False, image_hw=(40, 40)).runner_dict()
    small = TensorDict({"image": torch.rand(3, 2, 40, 40), "proprio": torch.rand(3, 10)}, batch_size=[3])
    cls, kw = resolve_class(conf["actor"])
    torch.manual_seed(0)
    actor = cls(small, conf["obs_groups"], "actor", 1, **kw)
    # A 160x120 frame whose nearest-exact samples are the small frame: same latent, same action.
    big = small["image"].repeat_interleave(3, dim=2).repeat_interleave(4, dim=3)
    assert big.shape[-2:] == (120, 160)
    big_obs = TensorDict({"image": big, "proprio": small["proprio"]}, batch_size=[3])
    assert torch.allclose(actor.get_latent(big_obs), actor.get_latent(small))
    rebuilt = cls(big_obs, conf["obs_groups"], "actor", 1, **kw)  # built from an eval-size example
    rebuilt.load_state_dict(actor.state_dict())
    assert torch.equal(rebuilt(big_obs), actor(small))


def test_progress_line_is_one_line_with_the_figures():
    line = progress_line(4, 10, 2048, 1.5, 0.5, [1.0, 2.0], [10.0, 20.0], [1.0, 0.0, 0.0, 1.0], 12.0)
    assert "\n" not in line
    assert "it     5/10" in line and "1024 steps/s" in line and "reward    1.500" in line
    assert "ep len   15.0" in line and "success 0.50 of   4" in line
    assert "success    - of   0" in progress_line(0, 1, 8, 1.0, 1.0, [], [], [], 0.0)
