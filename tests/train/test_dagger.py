"""DAgger warm start (train/dagger_train.py) on the analytic box_home: the student's imitation
accuracy on the classical teacher's labels rises over a few iterations, the checkpoint loads through load_policy and
acts, --resume continues the iteration count; the memory's egocentric crop is turned the right way."""

from __future__ import annotations

import json

import numpy as np
import pytest
import torch

from train import dagger_train


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    out = tmp_path_factory.mktemp("dagger") / "gaze_at_obj"
    argv = ["--skill", "gaze_at_obj", "--num-envs", "2", "--scenes", "box_home", "--iterations", "4",
            "--steps-per-iter", "12", "--updates", "30", "--batch-size", "64", "--save-interval", "2",
            "--beta-decay", "0.5", "--out", str(out)]
    args = dagger_train.build_parser().parse_args(argv)
    dagger_train.check_args(args)
    torch.manual_seed(0)
    history = dagger_train.train(args)
    return out, argv, history


def test_imitation_accuracy_rises(run):
    _, _, history = run
    before = history[0]["dagger/accuracy_before_updates"]  # the untrained actor on the first rollout
    after = history[-1]["dagger/accuracy_before_updates"]  # the trained one, on everything gathered
    assert after > before + 0.15, (before, after)
    assert history[-1]["dagger/train_accuracy"] > 0.6


def _load_and_act(out, skill, steps=3):
    """Load the run in ``out`` through load_policy on box_home (2 envs) and step ``steps`` times,
    checking each action; the policy and the last observation."""
    from vilabot_warp.env.config import EnvConfig
    from vilabot_warp.eval.checkpoints import load_policy
    from vilabot_warp.skills.registry import make_env

    env = make_env(EnvConfig(num_envs=2, scenes=("box_home",), skill=skill))
    act = load_policy(str(out), env)
    act.reset(torch.arange(2))
    obs = env.get_observations()
    for _ in range(steps):
        a = act(obs)
        assert a.shape == (2,) and a.dtype == torch.long
        assert ((a >= 0) & (a < len(env.task.action_names))).all()
        obs, *_ = env.step(a)
    return act, obs


def test_checkpoint_loads_and_acts(run):
    out, _, _ = run
    conf = json.loads((out / "config.json").read_text())
    assert set(conf) >= {"env", "train", "memory", "action_names", "channels", "run"}
    state = torch.load(out / "policy.pt", weights_only=False)
    assert {"actor_state_dict", "critic_state_dict", "iter"} <= set(state)
    act, _ = _load_and_act(out, "gaze_at_obj")
    assert int(act.learned.memory.steps.max()) == 3


def test_resume_continues_the_iteration_count(run):
    out, argv, _ = run
    argv = [a if a != "4" else "1" for a in argv] + ["--resume"]  # one more iteration
    args = dagger_train.build_parser().parse_args(argv)
    dagger_train.check_args(args)
    dagger_train.train(args)
    assert (out / "model_5.pt").is_file()
    assert torch.load(out / "model_5.pt", weights_only=False)["iter"] == 5


def test_buffer_keeps_every_group_value():
    """The memory vector's bearings are cos/sin in [-1, 1]: the buffer must hand them back (a
    uint8 encoding clamped them to 0..1, and the student never saw a bearing to its right)."""
    from tensordict import TensorDict

    gen = torch.Generator().manual_seed(0)
    memory = torch.tensor([[1.0, 0.0, 0.3, -0.98, -0.17, 1.0], [0.0, 1.0, 1.7, 0.5, 0.87, 1.0]])
    egomap = torch.rand(2, 3, 4, 4, generator=gen)
    buf = dagger_train.Buffer(8)
    buf.add(TensorDict({"memory": memory, "egomap": egomap}, batch_size=[2]), torch.tensor([2, 3]))
    batch, labels, rules = buf.sample(64, gen)
    assert (rules == 0).all()  # no field teacher: no rule
    for row, label in zip(batch["memory"], labels, strict=True):
        want = memory[int(label) - 2]
        assert torch.allclose(row, want, atol=2e-3), (row, want)  # float16
    assert (batch["egomap"] - egomap[labels - 2]).abs().max() <= 0.5 / 255 + 1e-6  # uint8 steps


def test_rule_weights_even_out_the_rules():
    """Power 1: every rule present weighs the same in the batch; power 0: every sample; mean 1."""
    rules = torch.tensor([6, 6, 6, 6, 6, 6, 3, 3])
    w = dagger_train.rule_weights(rules, 1.0)
    assert torch.isclose(w.mean(), torch.tensor(1.0))
    assert torch.isclose(w[rules == 6].sum(), w[rules == 3].sum())  # 6 x 2/3 = 2 x 2
    assert torch.equal(dagger_train.rule_weights(rules, 0.0), torch.ones(8))
    half = dagger_train.rule_weights(rules, 0.5)
    assert torch.isclose(half[6] / half[0], torch.tensor(3.0).sqrt())  # (8/2 / (8/6)) ** 0.5


def test_buffer_hands_back_each_samples_rule():
    from tensordict import TensorDict

    gen = torch.Generator().manual_seed(0)
    buf = dagger_train.Buffer(4)
    for k in range(3):  # 6 samples into 4 places: the FIFO keeps the last 4
        memory = torch.full((2, 1), float(2 * k))
        memory[1] += 1
        buf.add(TensorDict({"memory": memory}, batch_size=[2]), torch.tensor([0, 1]), np.array([2 * k, 2 * k + 1], np.int8))
    seen = set()
    for _ in range(20):  # a batch is at most the buffer's size, drawn with replacement
        batch, labels, rules = buf.sample(64, gen)
        assert torch.equal(batch["memory"][:, 0].long(), rules)  # each sample's own rule
        assert torch.equal(labels, rules % 2)
        seen |= set(rules.tolist())
    assert seen == {2, 3, 4, 5}


def test_the_field_teacher_labels_find_per(tmp_path):
    """--teacher fields: a DAgger run of FindPer whose teacher reads the student's memory."""
    out = tmp_path / "find_per"
    args = dagger_train.build_parser().parse_args(
        ["--skill", "find_per", "--teacher", "fields", "--num-envs", "2", "--scenes", "box_home", "--iterations",
         "2", "--steps-per-iter", "8", "--updates", "4", "--batch-size", "16", "--out", str(out)])
    dagger_train.check_args(args)
    history = dagger_train.train(args)
    assert len(history) == 2 and history[-1]["dagger/buffer"] == 32
    conf = json.loads((out / "config.json").read_text())
    assert conf["teacher"].startswith("skills.learned.field_teacher.FieldTeacher")
    from train.ship_checkpoint import ship

    dest = ship(out, None, "python train/dagger_train.py --teacher fields ...", "a test", tmp_path / "checkpoints")
    readme = (dest / "README.md").read_text()
    assert "DAgger warm start from the field teacher" in readme and "--policy field-teacher" in readme
    assert "optimizer_state_dict" not in torch.load(dest / "policy.pt", weights_only=False)
    assert (dest / "curve.png").stat().st_size > 1000


def test_test_homes_are_refused(tmp_path):
    args = dagger_train.build_parser().parse_args(["--scenes", "test_000", "--out", str(tmp_path / "x")])
    with pytest.raises(dagger_train.UserError, match="not a train home"):
        dagger_train.check_args(args)


def test_egomap_is_egocentric():
    """A wall 1 m ahead of a robot facing +y shows in the crop's upper half, centred."""
    from vilabot_warp.sensors.types import CameraIntrinsics
    from vilabot_warp.skills.learned.memory import EgoMapMemory, MemoryConfig

    mem = EgoMapMemory(1, (), 4, CameraIntrinsics(width=8, height=6, hfov_deg=42.0, max_range_m=10.0),
                       MemoryConfig(crop_cells=30, fields=False))
    g = mem.map.config.size_cells
    obstacle = np.zeros((1, g, g), np.float32)
    row = mem.map.world_to_cell(np.array([0.0, 1.0]))[0]  # y = 1 m
    obstacle[0, row, :] = 1
    pooled = torch.nn.functional.max_pool2d(torch.from_numpy(obstacle)[None], mem.pool)
    crop = mem._sample(pooled, np.zeros((1, 2), np.int64), mem.pool, np.zeros((1, 2)), np.array([np.pi / 2]),
                       "nearest")[0, 0].numpy()
    # Row i is (15 - i - 0.5) * 0.1 m ahead: the wall's 0.1 m cell [1.0, 1.1) m is row 4, all across.
    assert np.flatnonzero(crop.any(axis=1)).tolist() == [4]
    assert crop[4].all()


@pytest.mark.parametrize("argv, says", [
    (["--iterations", "0"], "--iterations"),
    (["--beta-decay", "1.5"], "--beta-decay"),
    (["--scenes", "test_003"], "not a train home"),
    (["--skill", "nope"], "invalid choice"),
    (["--resume"], "no model_"),
    (["--skill", "pick_obj", "--teacher", "fields"], "place_obj only, not pick_obj"),
    (["--rule-weight-power", "0.5"], "needs --teacher fields"),
    (["--skill", "pick_obj", "--no-actor-egomap"], "pick_obj's student needs its egomap"),
    (["--teacher", "fields", "--rule-weight-power", "2"], "--rule-weight-power"),
])
def test_bad_input_is_one_line_exit_2_nothing_written(tmp_path, capsys, argv, says):
    out = tmp_path / "run"
    assert dagger_train.main([*argv, "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and says in err[0], err
    assert not out.exists()


def test_composed_eval_finds_the_shipped_checkpoints():
    """``vilabot eval --skills rl`` takes checkpoints/<skill>/ for every skill that ships one."""
    from vilabot_warp.eval.composed_eval import CHECKPOINTS, parse_skills

    chosen = dict(parse_skills("rl"))
    shipped = {p.name for p in CHECKPOINTS.iterdir() if (p / "policy.pt").is_file()} if CHECKPOINTS.is_dir() else set()
    assert shipped, "no checkpoints/<skill>/policy.pt in the repository"
    for skill, policy in chosen.items():
        assert policy == (str(CHECKPOINTS / skill) if skill in shipped else "heuristic")


def test_an_actor_without_the_goal_embedding_ignores_it():
    """``--no-actor-goal``: the actor's groups leave ``goal`` out (the critic keeps it), so two
    goals give the same action logits."""
    from tensordict import TensorDict

    from vilabot_warp.skills.learned.policy import build_model, memory_config, train_dict

    memory = memory_config("find_obj")
    train = train_dict("find_obj", 4, True, memory, {}, actor_goal=False)
    assert "goal" not in train["obs_groups"]["actor"] and "goal" in train["obs_groups"]["critic"]
    assert train_dict("find_obj", 4, True, memory, {})["obs_groups"]["actor"][-1] == "goal"
    gen = torch.Generator().manual_seed(0)
    example = TensorDict({"egomap": torch.rand(2, 9, 48, 48, generator=gen), "proprio": torch.rand(2, 8, generator=gen),
                          "memory": torch.rand(2, 40, generator=gen), "goal": torch.rand(2, 768, generator=gen)},
                         batch_size=[2])
    actor = build_model(train, "actor", example)
    other = example.clone()
    other["goal"] = torch.rand(2, 768, generator=gen)
    with torch.no_grad():
        assert torch.equal(actor.mlp(actor.get_latent(example)), actor.mlp(actor.get_latent(other)))
    critic = build_model(train, "critic", example)
    with torch.no_grad():
        assert not torch.equal(critic(example), critic(other))


def test_an_mlp_student_without_the_egomap_trains_and_loads(tmp_path):
    """``--no-actor-egomap``: the student is rsl-rl's MLPModel on proprio and the memory vector;
    its checkpoint loads through load_policy and acts, and changing the egomap changes nothing."""
    out = tmp_path / "find_per"
    args = dagger_train.build_parser().parse_args(
        ["--skill", "find_per", "--teacher", "fields", "--no-actor-egomap", "--rule-weight-power", "0.5",
         "--num-envs", "2", "--scenes", "box_home", "--iterations", "2", "--steps-per-iter", "8", "--updates", "4",
         "--batch-size", "16", "--out", str(out)])
    dagger_train.check_args(args)
    dagger_train.train(args)
    conf = json.loads((out / "config.json").read_text())
    assert conf["train"]["actor"]["class_name"] == "rsl_rl.models:MLPModel"
    assert conf["train"]["obs_groups"]["actor"] == ["proprio", "memory"]
    assert "egomap" in conf["train"]["obs_groups"]["critic"]
    act, obs = _load_and_act(out, "find_per")
    actor = act.learned.actor
    groups = act.learned.memory.observe(obs)
    batch = {"proprio": obs["proprio"], "memory": groups["memory"], "egomap": groups["egomap"]}
    from tensordict import TensorDict

    one = TensorDict(batch, batch_size=[2])
    other = one.clone()
    other["egomap"] = torch.rand_like(other["egomap"])
    with torch.no_grad():
        assert torch.equal(actor.mlp(actor.get_latent(one)), actor.mlp(actor.get_latent(other)))
