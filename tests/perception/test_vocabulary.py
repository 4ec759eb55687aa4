"""The home vocabulary: a segmenter told a home's object and receptacle lists answers nothing else."""

import json

import numpy as np
import pytest

from vilabot_warp.errors import UserError
from vilabot_warp.perception.vocabulary import closed_classes, home_vocabulary_mask, scene_vocabulary_masks
from vilabot_warp.scene.catalog import CLASS_NAMES, OBJECT_BY_NAME, RECEPTACLES, STRUCTURE_CLASSES


def test_the_mask_closes_only_objects_and_receptacles_the_home_lacks():
    home = {"apple", RECEPTACLES[0].name}
    mask = home_vocabulary_mask(CLASS_NAMES, home)
    allowed = {n for n, ok in zip(CLASS_NAMES, mask) if ok}
    assert {"apple", RECEPTACLES[0].name, "person", "unlabeled", "none", *STRUCTURE_CLASSES} <= allowed
    assert "orange" not in allowed and RECEPTACLES[1].name not in allowed
    # every class the lists do not decide stays open; every closed one is open only if listed
    for name, ok in zip(CLASS_NAMES, mask):
        assert ok == (name not in closed_classes() or name in home), name
    assert set(OBJECT_BY_NAME) <= closed_classes()
    with pytest.raises(ValueError, match="does not know"):
        home_vocabulary_mask(CLASS_NAMES, {"flux_capacitor"})


def test_scene_masks_come_from_each_homes_labelled_instances():
    from vilabot_warp.env.box_home import box_home

    homes = [box_home("box_home_1"), box_home("box_home_2")]
    masks = scene_vocabulary_masks(homes, CLASS_NAMES)
    assert masks.shape == (2, len(CLASS_NAMES))
    for home, row in zip(homes, masks):
        labelled = {i.class_name for i in home.instances}
        for name, ok in zip(CLASS_NAMES, row):
            if name in closed_classes():
                assert ok == (name in labelled), (home.name, name)


@pytest.fixture(scope="module")
def tiny_checkpoint(tmp_path_factory):
    from vilabot_warp.env.box_home import box_home
    from vilabot_warp.perception.dataset import render_set
    from vilabot_warp.perception.train import TrainSettings, train_segmenter

    data = render_set([box_home("box_home_1")], 8, seed=0, width=40, height=30, progress=False)
    out = tmp_path_factory.mktemp("ckpt")
    train_segmenter(data, CLASS_NAMES, out, TrainSettings(steps=2, batch=2, width=4, val_fraction=0.0),
                    progress=False)
    return out, data


def test_a_segmenter_told_the_vocabulary_answers_only_its_classes(tiny_checkpoint):
    """Where an image's vocabulary allows a class, the pixel keeps the argmax over the allowed
    classes (a brute-force argmax over masked logits); a vocabulary that allows everything is
    the plain argmax; a segmenter whose config says "all" ignores the vocabulary."""
    import torch

    from vilabot_warp.perception.segmenter import load_segmenter, segment
    from vilabot_warp.perception.unet import to_input

    out, data = tiny_checkpoint
    rgb, depth, pitch = data.rgb[:4], data.depth[:4].astype(np.float32), data.pitch[:4]
    seg_all = load_segmenter(out, CLASS_NAMES)
    seg_home = load_segmenter(out, CLASS_NAMES, vocabulary="home")
    assert not seg_all.uses_vocabulary and seg_home.uses_vocabulary
    plain = segment(seg_all, rgb, depth, pitch)
    rng = np.random.default_rng(0)
    vocabulary = rng.random((4, len(CLASS_NAMES))) < 0.3
    vocabulary[:, CLASS_NAMES.index("unlabeled")] = True
    np.testing.assert_array_equal(segment(seg_all, rgb, depth, pitch, vocabulary), plain)
    np.testing.assert_array_equal(segment(seg_home, rgb, depth, pitch, np.ones_like(vocabulary)), plain)
    told = segment(seg_home, rgb, depth, pitch, vocabulary)
    with torch.inference_mode():
        logits = seg_home.net(to_input(torch.from_numpy(rgb), torch.from_numpy(depth),
                                       torch.from_numpy(pitch))).numpy()
    expected = np.where(vocabulary[:, :, None, None], logits, -np.inf).argmax(1)
    expected = np.where(depth > 0, expected, 0)
    np.testing.assert_array_equal(told, expected)
    hit = depth > 0
    assert all(vocabulary[k, told[k][hit[k]]].all() for k in range(4))
    with pytest.raises(UserError, match="vocabulary has shape"):
        seg_home(rgb, depth, pitch=pitch, vocabulary=vocabulary[:, :5])


def test_a_bad_vocabulary_setting_is_a_user_error(tiny_checkpoint, tmp_path):
    import shutil

    from vilabot_warp.perception.segmenter import check_checkpoint, load_segmenter

    out, _ = tiny_checkpoint
    with pytest.raises(UserError, match="'all' or 'home'"):
        load_segmenter(out, CLASS_NAMES, vocabulary="kitchen")
    bad = tmp_path / "bad"
    shutil.copytree(out, bad)
    config = json.loads((bad / "config.json").read_text())
    (bad / "config.json").write_text(json.dumps({**config, "vocabulary": "kitchen"}))
    with pytest.raises(UserError, match="vocabulary"):
        check_checkpoint(bad)


def test_a_home_vocabulary_training_writes_a_model_that_runs_with_it(tmp_path):
    """``vocabulary="home"`` trains the softmax over each view's home classes and says so in the
    config, so ``--seg pred`` runs the model as it was trained; without the masks it is a
    UserError. ``max_wall_s`` stops a run early and the config records the steps it did."""
    from vilabot_warp.env.box_home import box_home
    from vilabot_warp.perception.dataset import render_set
    from vilabot_warp.perception.segmenter import load_segmenter
    from vilabot_warp.perception.train import TrainSettings, train_segmenter

    homes = [box_home("box_home_1"), box_home("box_home_2")]
    data = render_set(homes, 4, seed=0, width=40, height=30, progress=False)
    masks = scene_vocabulary_masks(homes, CLASS_NAMES)
    settings = TrainSettings(steps=2, batch=2, width=4, val_fraction=0.0, vocabulary="home")
    with pytest.raises(UserError, match="mask"):
        train_segmenter(data, CLASS_NAMES, tmp_path / "none", settings, progress=False)
    config = train_segmenter(data, CLASS_NAMES, tmp_path / "home", settings, progress=False, vocabulary_masks=masks)
    assert config["vocabulary"] == "home" and config["steps_done"] == 2
    seg = load_segmenter(tmp_path / "home", CLASS_NAMES)
    assert seg.uses_vocabulary
    from vilabot_warp.perception.segmenter import segment

    pred = segment(seg, data.rgb, data.depth.astype(np.float32), data.pitch, masks[data.scene.astype(np.int64)])
    hit = data.depth > 0
    for k in range(len(data)):
        assert masks[int(data.scene[k]), pred[k][hit[k]]].all()
    quick = train_segmenter(data, CLASS_NAMES, tmp_path / "quick",
                            TrainSettings(steps=1000, batch=2, width=4, val_fraction=0.0, max_wall_s=1e-6),
                            progress=False)
    assert quick["steps_done"] < 1000


def test_masking_before_the_upsampling_gives_the_same_softmax_bit_for_bit():
    """``restricted_logits`` lays the vocabulary's mask on the U-Net's logits before their
    upsampling: the softmax and the argmax equal the full-size mask's exactly (random weights,
    random vocabularies, an odd image size whose edges weigh 0 in the upsampling)."""
    import torch

    from vilabot_warp.perception.unet import CompactUNet
    from vilabot_warp.perception.vocabulary import restrict_logits, restricted_logits

    torch.manual_seed(0)
    net = CompactUNet(len(CLASS_NAMES), width=4).eval()
    x = torch.randn(3, 5, 31, 42) * 3.0
    allowed = torch.rand(3, len(CLASS_NAMES)) < 0.5
    allowed[:, 0] = True
    with torch.inference_mode():
        full = restrict_logits(net(x), allowed)
        early = restricted_logits(net, x, allowed)
    assert torch.isfinite(early).all() and not torch.isfinite(full).all()
    assert torch.equal(full.softmax(1), early.softmax(1))
    assert torch.equal(full.argmax(1), early.argmax(1))
    assert torch.equal(early[allowed[:, :, None, None].expand_as(early)], full[allowed[:, :, None, None].expand_as(full)])
