"""PPO fine-tune of a DAgger actor (``train/rsl_train.py --warm-start``) on the analytic box_home:
the actor starts from the DAgger weights and keeps them through the critic warm-up, the critic also
reads ``privileged``, the run resumes, and ``load_policy`` loads what it saves."""

from __future__ import annotations

import json

import pytest
import torch

from train import dagger_train, rsl_train


@pytest.fixture(scope="module")
def dagger_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("warm") / "pick_obj"
    argv = ["--skill", "pick_obj", "--num-envs", "2", "--scenes", "box_home", "--iterations", "2",
            "--steps-per-iter", "8", "--updates", "5", "--batch-size", "16", "--out", str(out)]
    args = dagger_train.build_parser().parse_args(argv)
    dagger_train.check_args(args)
    torch.manual_seed(0)
    dagger_train.train(args)
    return out


@pytest.fixture(scope="module")
def fine_tune(dagger_run, tmp_path_factory):
    out = tmp_path_factory.mktemp("ft") / "run"
    argv = ["--skill", "pick_obj", "--num-envs", "2", "--scenes", "box_home", "--iterations", "3",
            "--steps-per-env", "8", "--save-interval", "1", "--warm-start", str(dagger_run),
            "--critic-warmup", "2", "--learning-rate", "1e-4", "--out", str(out)]
    assert rsl_train.main(argv) == 0
    return out, argv


def _actor(path):
    return torch.load(path, weights_only=False)["actor_state_dict"]


def test_the_actor_keeps_the_dagger_weights_through_the_critic_warmup(dagger_run, fine_tune):
    out, _ = fine_tune
    dagger = _actor(dagger_run / "policy.pt")
    for it in (0, 1):  # saved after the first and second updates: the critic's alone
        saved = _actor(out / f"model_{it}.pt")
        assert all(torch.equal(saved[k], dagger[k]) for k in dagger), it
    critics = [torch.load(out / f"model_{it}.pt", weights_only=False)["critic_state_dict"] for it in (0, 1)]
    assert any(not torch.equal(critics[0][k], critics[1][k]) for k in critics[0])  # the critic learned
    last = _actor(out / "model_2.pt")  # the third update trains the actor too
    assert any(not torch.equal(last[k], dagger[k]) for k in dagger)


def test_the_config_keeps_the_memory_and_gives_the_critic_privileged(dagger_run, fine_tune):
    out, _ = fine_tune
    conf = json.loads((out / "config.json").read_text())
    warm = json.loads((dagger_run / "config.json").read_text())
    assert conf["memory"] == warm["memory"]
    assert conf["train"]["obs_groups"]["actor"] == warm["train"]["obs_groups"]["actor"]
    assert conf["train"]["obs_groups"]["critic"] == [*warm["train"]["obs_groups"]["actor"], "privileged"]
    assert conf["run"]["warm_start"] == str(dagger_run)
    assert conf["train"]["algorithm"]["learning_rate"] == 1e-4 and conf["train"]["algorithm"]["schedule"] == "fixed"


def test_the_fine_tune_resumes_and_loads_as_a_policy(fine_tune):
    out, argv = fine_tune
    argv = list(argv)
    i = argv.index("--warm-start")
    del argv[i:i + 6]  # --warm-start DIR --critic-warmup 2 --learning-rate 1e-4
    argv[argv.index("--iterations") + 1] = "4"
    assert rsl_train.main([*argv, "--resume", str(out)]) == 0
    assert torch.load(out / "model_3.pt", weights_only=False)["iter"] == 3

    from vilabot_warp.env.config import EnvConfig
    from vilabot_warp.eval.checkpoints import load_policy
    from vilabot_warp.skills.registry import make_env

    env = make_env(EnvConfig(num_envs=2, scenes=("box_home",), skill="pick_obj"))
    act = load_policy(str(out), env)
    act.reset(torch.arange(2))
    a = act(env.get_observations())
    assert a.shape == (2,) and ((a >= 0) & (a < len(env.task.action_names))).all()


@pytest.mark.parametrize("extra, says", [
    (["--warm-start", "nowhere"], "not a folder with policy.pt"),
    (["--critic-warmup", "3"], "--critic-warmup needs --warm-start"),
    (["--learning-rate", "0"], "--learning-rate must be in (0, 1)"),
])
def test_bad_warm_start_is_one_line_exit_2(tmp_path, capsys, extra, says):
    out = tmp_path / "run"
    assert rsl_train.main(["--skill", "pick_obj", "--scenes", "box_home", *extra, "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and says in err[0], err
    assert not out.exists()


def test_a_warm_start_of_another_skill_is_refused(dagger_run, tmp_path, capsys):
    out = tmp_path / "run"
    assert rsl_train.main(["--skill", "find_per", "--scenes", "box_home", "--warm-start", str(dagger_run),
                           "--out", str(out)]) == 2
    assert "is a policy of skill 'pick_obj'" in capsys.readouterr().err


def test_critic_first_freezes_the_actor_and_holds_the_step_size():
    """The first N updates leave the actor without gradients and put back the step size the
    adaptive schedule would raise (a frozen actor's KL is 0); later updates are untouched."""
    from types import SimpleNamespace

    from train.runner import HomeRunner

    actor = torch.nn.Linear(2, 2)
    optimizer = torch.optim.Adam(actor.parameters(), lr=1e-3)
    seen = []

    def update():  # what the adaptive schedule does while the KL is small
        seen.append(all(p.requires_grad for p in actor.parameters()))
        alg.learning_rate *= 1.5
        for group in optimizer.param_groups:
            group["lr"] = alg.learning_rate
        return {}

    alg = SimpleNamespace(actor=actor, optimizer=optimizer, learning_rate=1e-3, update=update)
    HomeRunner.critic_first(SimpleNamespace(alg=alg), 2)
    for _ in range(3):
        alg.update()
    assert seen == [False, False, True]
    assert alg.learning_rate == pytest.approx(1.5e-3)  # held twice, raised by the third only
    assert optimizer.param_groups[0]["lr"] == pytest.approx(1.5e-3)


def test_the_fine_tune_critic_keeps_what_the_actor_left_to_it():
    """A DAgger student without the egomap or the goal (--no-actor-egomap, --no-actor-goal): its
    PPO critic still reads them (the warm run's critic groups) and ``privileged``."""
    from vilabot_warp.skills.learned.policy import memory_config, train_dict

    warm = {"train": train_dict("find_obj", 4, True, memory_config("find_obj"), {}, actor_goal=False,
                                actor_egomap=False)}
    conf = rsl_train.fine_tune_config(warm, 16, 5)
    assert conf["obs_groups"]["actor"] == ["proprio", "memory"]
    assert conf["obs_groups"]["critic"] == ["egomap", "proprio", "memory", "goal", "privileged"]
    assert conf["num_steps_per_env"] == 16 and conf["actor"]["class_name"] == "rsl_rl.models:MLPModel"
