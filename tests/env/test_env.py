"""The batched env on the built-in box_home: every skill steps, determinism, bad actions,
partial resets, walls, the predicted-segmentation seam, and the rsl-rl adapter."""

import json

import numpy as np
import pytest
import torch

from vilabot_warp.env.box_home import BOXES
from vilabot_warp.env.config import EnvConfig
from vilabot_warp.env.world import build_world
from vilabot_warp.errors import UserError
from vilabot_warp.skills import make_env
from vilabot_warp.skills.registry import SKILLS

BLOCKING = {"counter", "dining_table", "couch", "person", "wall"}


@pytest.fixture(scope="module")
def world():
    return build_world(EnvConfig(num_envs=1, scenes=("box_home",)))


def make(world, skill="find_per", n=4, **kw):
    return make_env(EnvConfig(num_envs=n, scenes=("box_home",), skill=skill, **kw), world=world)


@pytest.mark.parametrize("skill", sorted(SKILLS))
def test_every_skill_builds_resets_and_steps_without_nan(world, skill):
    env = make(world, skill, n=3)
    obs = env.reset()
    g = torch.Generator().manual_seed(1)
    for _ in range(12):
        obs, rew, _dones, extras = env.step(torch.randint(0, env.num_actions, (3,), generator=g))
        for key in obs.keys():  # noqa: SIM118 (iterating a TensorDict walks its batch)
            assert torch.isfinite(obs[key]).all(), key
        assert torch.isfinite(rew).all()
        assert extras["time_outs"].dtype == torch.bool
    assert obs["image"].shape == (3, 1 + len(env.channel_names), 120, 160)
    assert obs["proprio"].shape == (3, 10)
    assert ("goal" in obs.keys()) == bool(env.skill.embeddings)  # noqa: SIM118


def test_same_seed_same_trajectory_bit_for_bit(world):
    actions = torch.randint(1, 4, (20, 4), generator=torch.Generator().manual_seed(3))
    runs = []
    for _ in range(2):
        env = make(world)
        frames = [env.get_observations()["image"].clone()]
        for a in actions:
            obs, *_ = env.step(a)
            frames.append(obs["image"].clone())
        runs.append((torch.stack(frames), env.state.base_xy.clone()))
    assert torch.equal(runs[0][0], runs[1][0])
    assert torch.equal(runs[0][1], runs[1][1])
    other = make(world, seed=7)
    assert not torch.equal(other.state.start_xy, make(world).state.start_xy)


@pytest.mark.parametrize("bad", [
    torch.tensor([0.0, float("nan"), 1.0, 1.0]),
    torch.tensor([0, 1, 4, 1]),
    torch.tensor([0, -1, 1, 1]),
    torch.tensor([0.5, 1.0, 1.0, 1.0]),
    torch.tensor([0, 1, 1]),
])
def test_bad_actions_raise_a_clear_user_error(world, bad):
    env = make(world)
    with pytest.raises(UserError):
        env.step(bad)


def test_partial_resets_touch_only_the_given_envs(world):
    env = make(world)
    for _ in range(3):
        env.step(torch.ones(4, dtype=torch.long))
    before = env.state.clone()
    env._reset_idx(torch.tensor([1, 3]))
    for name in ("base_xy", "base_yaw", "step", "episode", "collisions", "head_tilt"):
        a, b = getattr(before, name), getattr(env.state, name)
        assert torch.equal(a[[0, 2]], b[[0, 2]]), name
    assert (env.state.step[[1, 3]] == 0).all()
    assert (env.state.episode[[1, 3]] > before.episode[[1, 3]]).all()


def test_driving_into_walls_never_puts_the_base_inside_an_obstacle(world):
    env = make(world, n=8, max_episode_steps=2000)
    fwd, left = env.action_index("move_forward"), env.action_index("turn_left")
    boxes = np.array([(b.lo[:2], b.hi[:2]) for b in BOXES if b.class_name in BLOCKING])
    for k in range(80):
        a = torch.full((8,), fwd if k % 13 else left)
        env.step(a)
        xy = env.state.base_xy.numpy()[:, None, :]
        # distance from each base centre to each box footprint
        d = np.linalg.norm(np.maximum(0, np.maximum(boxes[None, :, 0] - xy, xy - boxes[None, :, 1])), axis=-1)
        assert (d > 0).all(), "base centre inside an obstacle"
        assert (d >= 0.17 - 0.05).all(), "base disc overlaps an obstacle by more than a grid cell"
    assert env.state.collisions.sum() > 0


def test_predicted_segmentation_without_a_model_is_a_user_error(world, tmp_path):
    with pytest.raises(UserError, match="no segmenter checkpoint"):
        make(world, segmentation="pred", segmenter_path=str(tmp_path / "none"))


def test_predicted_segmentation_seam_uses_the_segmenter(world):
    def all_person(rgb, depth):
        assert rgb.shape[-1] == 3
        return np.full(depth.shape, world.caster.class_names.index("person"), np.int64)

    env = make_env(EnvConfig(num_envs=2, scenes=("box_home",), segmentation="pred"), world=world,
                  segmenter=all_person)
    turn = torch.full((2,), env.action_names.index("turn_left"), dtype=torch.long)
    for _ in range(36):  # turn until the home's person is in view
        if (env.images.class_id == world.caster.class_names.index("person")).any():
            break
        env.step(turn)
    person = env.get_observations()["image"][:, 1].numpy()
    # Every pixel the segmenter calls a person counts, but those on another person than the
    # episode's: which person asked is not the segmenter's to say (as with gt).
    truth = env.images.class_id == world.caster.class_names.index("person")
    other = truth & (env.instance_image.numpy() != env.state.human_id.numpy()[:, None, None])
    np.testing.assert_array_equal(person, (~other).astype(person.dtype))
    assert person.mean() > 0.9
    # Make the home's one person someone else's: their pixels, and only theirs, drop out.
    env.state.human_id[:] = -7
    dropped = env.get_observations()["image"][:, 1].numpy() == 0
    assert truth.any()
    np.testing.assert_array_equal(dropped, truth)


def test_a_prompted_segmenter_is_told_each_episodes_classes(world):
    """A segmenter that reads ``sought`` gets, with every frame, the classes each env's episode
    looks for (its channels' class ids), as DETIC is prompted with the goal's names."""
    seen = []

    class Prompted:
        uses_sought = True

        def __call__(self, rgb, depth, sought=None):
            seen.append(np.array(sought))
            return np.zeros(depth.shape, np.int64)

    env = make_env(EnvConfig(num_envs=2, scenes=("box_home",), segmentation="pred", skill="find_obj"),
                   world=world, segmenter=Prompted())
    env.step(torch.full((2,), env.action_names.index("turn_left"), dtype=torch.long))
    assert seen and seen[-1].shape == (2, 2)
    np.testing.assert_array_equal(seen[-1], env.episode.channel_class.numpy())
    assert (seen[-1] >= 0).all()  # FindObj's goal object and start receptacle


def test_rsl_train_smoke_run_and_its_checkpoint_acts(world, tmp_path):
    from train.rsl_train import main
    from vilabot_warp.env.vec_env import HomeVecEnv
    from vilabot_warp.eval.checkpoints import load_policy

    out = tmp_path / "run"
    assert main(["--skill", "find_per", "--scenes", "box_home", "--num-envs", "2", "--iterations", "1",
                 "--steps-per-env", "4", "--out", str(out)]) == 0
    conf = json.loads((out / "config.json").read_text())
    assert conf["env"]["skill"] == "find_per" and conf["action_names"][0] == "stop"
    env = make(world, n=2)
    act = load_policy(str(out / "model_0.pt"), env)
    a = act(env.get_observations())
    assert a.shape == (2,) and ((a >= 0) & (a < env.num_actions)).all()
    env.step(a)
    vec = HomeVecEnv(env)
    _obs, _rew, dones, extras = vec.step(a[:, None].float())
    assert set(extras) == {"time_outs", "log"} and dones.shape == (2,)
    with pytest.raises(UserError):
        load_policy(str(out / "model_0.pt"), make(world, "find_tar", n=1))


def test_categorical_distribution_log_prob_and_entropy():
    from vilabot_warp.env.categorical import CategoricalDistribution

    d = CategoricalDistribution(1, num_categories=4)
    logits = torch.log(torch.tensor([[0.1, 0.2, 0.3, 0.4]]))
    d.update(logits)
    lp = d.log_prob(torch.tensor([[3.0]]))
    assert torch.allclose(lp, torch.log(torch.tensor([0.4])), atol=1e-6)
    p = torch.tensor([0.1, 0.2, 0.3, 0.4])
    assert torch.allclose(d.entropy, -(p * p.log()).sum()[None], atol=1e-6)
    assert d.sample().shape == (1, 1)
    assert d.kl_divergence(d.params, d.params).abs().max() < 1e-6


def test_an_extended_arm_cannot_be_driven_into_furniture(world):
    env = make(world, "place_obj", n=1)
    spec = env.draw_episode(0, 0)
    env.set_episode(0, spec)
    s = env.state
    # facing the dining table's south edge (y = 2.0) from 0.45 m, arm out 0.1 m at table height
    s.base_xy[0] = torch.tensor([1.55, 1.55])
    s.base_yaw[0] = np.pi / 2
    s.lift[0] = 0.5
    s.extension[0] = 0.1
    env.refresh()
    env.step(torch.tensor([env.action_index("move_forward")]))  # gripper would end at y = 2.18
    assert torch.allclose(s.base_xy[0], torch.tensor([1.55, 1.55]))
    assert s.collisions[0] == 1
    s.extension[0] = 0.0  # retracted: the base itself may drive on
    env.step(torch.tensor([env.action_index("move_forward")]))
    assert s.base_xy[0, 1] > 1.6 and s.collisions[0] == 1


def test_casting_only_the_live_envs_gives_them_the_same_observations(world):
    """``set_live``: a step casts only the live envs' cameras (gt), keeping the others' last
    images; ``refresh(ids)`` re-casts only ``ids``. The live envs' observations must equal those
    of an env that casts every camera, step for step."""
    full, part = make(world, n=4, auto_reset=False), make(world, n=4, auto_reset=False)
    full.reset(), part.reset()
    part.set_live([True, False, True, True])
    g = torch.Generator().manual_seed(5)
    for k in range(15):
        actions = torch.randint(1, full.num_actions, (4,), generator=g)
        obs_full, *_ = full.step(actions)
        obs_part, *_ = part.step(actions)
        for i in (0, 2, 3):
            torch.testing.assert_close(obs_part["image"][i], obs_full["image"][i], rtol=0, atol=0)
        if k == 7:  # the state edited by hand for env 2 only, then re-cast for it alone
            for env in (full, part):
                env.state.head_tilt[2] = -0.5
            obs_full = full.refresh()
            obs_part = part.refresh([2])
            torch.testing.assert_close(obs_part["image"][2], obs_full["image"][2], rtol=0, atol=0)
    # The idle env was not cast: its image is the first frame's, while the full env's moved on.
    assert not torch.equal(obs_part["image"][1], obs_full["image"][1])
    part.set_live(None)  # all cameras again
    obs_full, *_ = full.step(torch.zeros(4, dtype=torch.long))
    obs_part, *_ = part.step(torch.zeros(4, dtype=torch.long))
    torch.testing.assert_close(obs_part["image"], obs_full["image"], rtol=0, atol=0)
