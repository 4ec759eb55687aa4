"""The segment vote (perception/segments.py): segments, their features and crops, the vote, the
segmenter with it, the held-out scores, and the classifier's file."""

import json
import math

import numpy as np
import pytest

from vilabot_warp.errors import UserError
from vilabot_warp.perception.segments import (
    CROP_PX,
    FEATURES,
    MIN_SEGMENT_PX,
    SegmentModel,
    find_segments,
    object_scores,
    segment_crops,
    segment_features,
    vote,
)
from vilabot_warp.scene.catalog import CLASS_NAMES

APPLE, ORANGE, CUP = (CLASS_NAMES.index(k) for k in ("apple", "orange", "cup"))
COUNTER, UNLABELED = CLASS_NAMES.index("counter"), CLASS_NAMES.index("unlabeled")


def test_segments_part_at_depth_jumps_and_between_classes_and_images():
    depth = np.full((2, 12, 12), 2.0, np.float32)
    mask = np.zeros(depth.shape, bool)
    mask[0, 2:6, 2:10] = True  # one blob of 4 x 8 ...
    depth[0, 2:6, 6:10] = 1.0  # ... whose right half stands 1 m nearer: two segments
    mask[0, 9:11, 9:11] = True  # 4 px: under MIN_SEGMENT_PX, dropped
    mask[1, :, :] = False
    mask[1, 0:3, 0:3] = True  # the same place in the next image: its own segment
    seg = find_segments(mask, depth)
    assert MIN_SEGMENT_PX > 4 and seg.count == 3
    # The far half keeps its 16; the near half loses its first row and column (their upper or
    # left neighbour lies 1 m away), 3 x 3 = 9; the next image's square 9.
    assert sorted(seg.pixels.tolist()) == [9, 9, 16]
    assert seg.view.tolist().count(0) == 2 and seg.view.tolist().count(1) == 1
    assert seg.label[0, 10, 10] == 0
    left, right = seg.label[0, 3, 3], seg.label[0, 3, 8]
    assert left > 0 and right > 0 and left != right
    # With classes, one flat blob of two classes is two segments.
    flat = np.full((1, 6, 6), 2.0, np.float32)
    classes = np.zeros((1, 6, 6), np.int64)
    classes[0, :, :3], classes[0, :, 3:] = APPLE, ORANGE
    two = find_segments(np.ones((1, 6, 6), bool), flat, classes=classes)
    assert two.count == 2 and sorted(two.pixels.tolist()) == [18, 18]


def test_features_of_a_square_facing_the_camera():
    """An s x s square at depth d in the middle of a 160-px-wide, 42-degree view is s d / f wide
    and covers (s d / f)^2 m^2; its colour statistics are its pixels'."""
    n, h, w, s, d = 1, 40, 160, 10, 2.0
    depth = np.full((n, h, w), d, np.float32)  # a card on a wall: no depth jump to cut at
    mask = np.zeros(depth.shape, bool)
    mask[0, 15:25, 75:85] = True
    rgb = np.zeros((n, h, w, 3), np.uint8)
    rgb[0, 15:25, 75:80] = (255, 0, 0)
    rgb[0, 15:25, 80:85] = (0, 0, 255)
    height = np.broadcast_to(np.linspace(1.5, 0.5, h, dtype=np.float32)[None, :, None], depth.shape)
    seg = find_segments(mask, depth)
    assert seg.count == 1 and seg.pixels[0] == s * s
    f = segment_features(seg, rgb, depth, height, 42.0)[0]
    row = dict(zip(FEATURES, f))
    focal = 0.5 * w / math.tan(math.radians(21.0))
    assert row["log_px"] == pytest.approx(math.log(s * s))
    assert row["log_area_m2"] == pytest.approx(math.log(s * s * d * d / focal ** 2 + 1e-6), abs=1e-5)
    assert row["width_m"] == pytest.approx((s - 1) * d / focal, rel=1e-5)  # pixel centres, first to last
    assert row["depth_m"] == pytest.approx(d) and row["depth_span_m"] == pytest.approx(0.0)
    assert row["top_m"] == pytest.approx(height[0, 15, 0]) and row["bottom_m"] == pytest.approx(height[0, 24, 0])
    assert row["r"] == pytest.approx(0.5) and row["r_std"] == pytest.approx(0.5)
    assert row["g"] == pytest.approx(0.0) and row["b"] == pytest.approx(0.5)


def test_crops_centre_the_segment_and_zero_what_lies_outside_the_image():
    depth = np.full((1, 30, 40), 2.0, np.float32)
    mask = np.zeros(depth.shape, bool)
    mask[0, 10:20, 15:25] = True  # a 10 x 10 square
    mask[0, 0:6, 0:6] = True  # one in the corner
    depth[0, 0:6, 0:6] = 1.0
    rgb = np.full((1, 30, 40, 3), 255, np.uint8)
    seg = find_segments(mask, depth)
    crops = segment_crops(seg, rgb, depth, np.ones(depth.shape, np.float32))
    assert crops.shape == (2, 6, CROP_PX, CROP_PX)
    centre = crops[seg.label[0, 15, 20] - 1]
    m = centre[3]
    np.testing.assert_allclose(m, m[::-1, ::-1], atol=1e-6)  # centred: symmetric both ways
    assert m[CROP_PX // 2, CROP_PX // 2] == pytest.approx(1.0) and m[0, 0] == 0.0
    np.testing.assert_allclose(centre[5][m > 0.99], 0.0, atol=1e-6)  # depth relative to its median
    corner = crops[seg.label[0, 2, 2] - 1]
    assert corner[0, 0, 0] == 0.0 and corner[0, -1, -1] == pytest.approx(1.0)  # off the image is zero


class FixedClassifier:
    """A ``SegmentModel`` stand-in whose log-probabilities are a given table."""

    def __init__(self, ids, table, weight):
        self.object_ids, self.table, self.weight = np.asarray(ids), np.asarray(table, np.float64), weight

    def log_probs(self, crops, features, allowed):
        lp = np.where(allowed, np.log(self.table[: len(crops)]), -np.inf)
        return lp - np.log(np.exp(lp).sum(1, keepdims=True))


def test_the_vote_weighs_the_unet_and_the_classifier_over_the_home_classes():
    n, h, w, c = 1, 6, 6, len(CLASS_NAMES)
    probs = np.zeros((n, c, h, w), np.float32)
    probs[0, APPLE], probs[0, ORANGE] = 0.6, 0.4  # the U-Net leans to apple everywhere
    depth = np.full((n, h, w), 2.0, np.float32)
    seg = find_segments(np.ones((n, h, w), bool), depth)
    rgb = np.zeros((n, h, w, 3), np.uint8)
    height = np.ones(depth.shape, np.float32)
    ids = [APPLE, ORANGE, CUP]
    table = [[0.1, 0.8, 0.1]]  # the classifier says orange
    allowed = np.ones((n, c), bool)
    for weight, want in ((0.0, APPLE), (1.0, ORANGE)):
        cls, score = vote(seg, probs, FixedClassifier(ids, table, weight), rgb, depth, height, 42.0, allowed)
        assert cls.tolist() == [want]
        # The normalised product over the allowed objects (cup has no U-Net share: 1e-6).
        raw = np.array([0.6 + 1e-6, 0.4 + 1e-6, 1e-6]) * np.array(table[0]) ** weight
        assert score[0] == pytest.approx(raw.max() / raw.sum(), rel=1e-5)
    allowed[0, ORANGE] = False  # a home without oranges
    cls, _ = vote(seg, probs, FixedClassifier(ids, table, 1.0), rgb, depth, height, 42.0, allowed)
    assert cls.tolist() == [APPLE]


def test_the_segmenter_labels_every_pixel_of_a_segment_with_its_vote(monkeypatch):
    """A fixed table of logits: a blob whose pixels the U-Net splits between apple and orange
    comes out one class, held to ``min_confidence_segment``; the counter around it keeps the
    per-pixel rule; no return is class 0."""
    import torch

    from vilabot_warp.perception.segmenter import NetSegmenter

    n, h, w, c = 1, 10, 10, len(CLASS_NAMES)
    logits = torch.full((n, c, h, w), -10.0)
    logits[0, COUNTER] = 5.0
    logits[0, COUNTER, 3:7, 3:7] = -10.0
    logits[0, APPLE, 3:7, 3:7] = 4.0
    logits[0, ORANGE, 3:7, 3:5] = 4.5  # the left half leans orange
    depth = np.full((n, h, w), 2.0, np.float32)
    depth[0, 0, 0] = 0.0

    class Table(torch.nn.Module):
        def forward(self, x):
            return logits[: x.shape[0]]

    config = {"class_names": list(CLASS_NAMES), "use_depth": False}
    ids = [APPLE, ORANGE]
    model = FixedClassifier(ids, [[0.9, 0.1]], 1.0)
    seg = NetSegmenter(Table(), config, min_confidence=0.3, segments=model, min_confidence_segment=0.5)
    out = seg(np.zeros((n, h, w, 3), np.uint8), depth, pitch=np.zeros(n, np.float32))
    assert (out[0, 3:7, 3:7] == APPLE).all()
    assert (out[0, 1:, :][~np.pad(np.ones((4, 4), bool), ((2, 3), (3, 3)))] == COUNTER).all()
    assert out[0, 0, 0] == 0
    strict = NetSegmenter(Table(), config, min_confidence=0.3, segments=model, min_confidence_segment=0.999)
    assert (strict(np.zeros((n, h, w, 3), np.uint8), depth, pitch=np.zeros(n, np.float32))[0, 3:7, 3:7]
            == UNLABELED).all()
    # The episode looks for the apple: its segment is held to ``min_confidence_sought`` instead.
    prompted = NetSegmenter(Table(), config, min_confidence=0.3, segments=model, min_confidence_segment=0.999,
                            min_confidence_sought=0.5)
    args = (np.zeros((n, h, w, 3), np.uint8), depth, np.zeros(n, np.float32))
    assert (prompted(*args, sought=np.array([[APPLE, COUNTER]]))[0, 3:7, 3:7] == APPLE).all()
    assert (prompted(*args, sought=np.array([[ORANGE, -1]]))[0, 3:7, 3:7] == UNLABELED).all()


def test_object_scores_on_a_hand_made_case():
    label = np.zeros((2, 10, 10), np.int64)
    label[0, :5, :5] = APPLE  # 25 px: present
    label[1, :2, :5] = CUP  # 10 px: under PRESENT_PX, not counted as present
    pred = np.zeros_like(label)
    pred[0, :2, :5] = APPLE  # 10 right: found
    pred[1, 5:, :] = ORANGE  # 50 px of a class the view lacks: one false class
    s = object_scores(pred, label, np.array([APPLE, ORANGE, CUP]))
    assert s == {"object_recall": round(10 / 35, 3), "object_precision": round(10 / 60, 3),
                 "object_f1": round(20 / 95, 3), "object_classes_found": 1.0,
                 "false_object_classes_per_view": 0.5}


def test_the_classifier_file_round_trips_and_a_bad_one_is_a_user_error(tmp_path):
    import torch

    from vilabot_warp.perception.segments import SEGMENT_WEIGHTS, _classifier_module, load_segment_model

    names = ["apple", "orange"]
    net = _classifier_module(len(FEATURES), len(names)).eval()
    torch.save(net.state_dict(), tmp_path / SEGMENT_WEIGHTS)
    spec = {"objects": names, "weight": 0.5, "feature_mean": [0.0] * len(FEATURES), "feature_std": [1.0] * len(FEATURES)}
    config = {"class_names": list(CLASS_NAMES), "segments": spec}
    model = load_segment_model(tmp_path, config)
    assert isinstance(model, SegmentModel) and model.object_ids.tolist() == [APPLE, ORANGE] and model.weight == 0.5
    rng = np.random.default_rng(0)
    crops = rng.random((3, 6, CROP_PX, CROP_PX)).astype(np.float32)
    feats = rng.normal(size=(3, len(FEATURES))).astype(np.float32)
    ok = np.array([[True, True], [True, False], [True, True]])
    lp = model.log_probs(crops, feats, ok)
    with torch.inference_mode():
        ref = torch.log_softmax(net(torch.from_numpy(crops), torch.from_numpy(feats)).masked_fill(
            ~torch.from_numpy(ok), float("-inf")), 1).numpy()
    np.testing.assert_allclose(lp, ref, atol=1e-6)
    assert lp[1, 1] == -np.inf
    assert load_segment_model(tmp_path, {"class_names": list(CLASS_NAMES)}) is None
    with pytest.raises(UserError, match="segment classifier"):
        load_segment_model(tmp_path, {**config, "segments": {**spec, "objects": ["apple"]}})  # wrong shape
    (tmp_path / SEGMENT_WEIGHTS).unlink()
    with pytest.raises(UserError, match="segment classifier"):
        load_segment_model(tmp_path, config)
    json.dumps(spec)  # the spec is what a config holds


def test_the_threshold_rule_matches_the_pixel_rules_false_classes():
    from vilabot_warp.perception.segments import choose_segment_threshold

    rows = [{"vote": "pixel", "threshold": 0.8, "false_object_classes_per_view": 0.08},
            {"vote": "segment", "threshold": 0.5, "false_object_classes_per_view": 0.5},
            {"vote": "segment", "threshold": 0.9, "false_object_classes_per_view": 0.08},
            {"vote": "segment", "threshold": 0.95, "false_object_classes_per_view": 0.05}]
    assert choose_segment_threshold(rows, 0.8) == 0.9
    rows[2]["false_object_classes_per_view"] = 0.09
    assert choose_segment_threshold(rows, 0.8) == 0.95
    rows[3]["false_object_classes_per_view"] = 0.2
    assert choose_segment_threshold(rows, 0.8) == 0.95  # none meets it: the highest swept


def test_fitting_on_small_renders_gives_a_model_the_table_and_the_segmenter_run():
    """A few steps on 40 x 30 renders of box homes: the true segments are found, the model runs
    behind ``held_out_table`` and ``NetSegmenter`` (shapes and classes, not accuracy)."""
    from vilabot_warp.env.box_home import box_home
    from vilabot_warp.perception.dataset import render_set
    from vilabot_warp.perception.segmenter import NetSegmenter
    from vilabot_warp.perception.segments import fit_segment_classifier, held_out_table
    from vilabot_warp.perception.unet import CompactUNet
    from vilabot_warp.scene.catalog import OBJECT_BY_NAME

    data = render_set([box_home("box_home_1")], 16, seed=0, width=40, height=30, progress=False)
    objects = tuple(OBJECT_BY_NAME)
    vocabulary = np.ones((1, len(CLASS_NAMES)), bool)
    net, mean, std, steps, _, count = fit_segment_classifier(
        data, np.arange(12), CLASS_NAMES, objects, vocabulary, steps=3, batch=8, progress=False)
    assert steps == 3 and count > 0 and mean.shape == std.shape == (len(FEATURES),) and (std > 0).all()
    ids = np.array([CLASS_NAMES.index(o) for o in objects])
    model = SegmentModel(net=net, object_ids=ids, feature_mean=mean, feature_std=std, weight=0.5)
    config = {"class_names": list(CLASS_NAMES), "use_depth": True}
    seg = NetSegmenter(CompactUNet(len(CLASS_NAMES), 4, 5), config, segments=model, min_confidence_segment=0.0)
    from vilabot_warp.perception.train import _views

    held = _views(data, np.arange(12, 16))
    rows = held_out_table(seg, model, held, None, pixel_thresholds=(0.8,), thresholds=(0.5, 0.9))
    assert [(r["vote"], r["threshold"]) for r in rows] == [("pixel", 0.8), ("segment", 0.5), ("segment", 0.9)]
    out = seg(held.rgb, held.depth.astype(np.float32), pitch=held.pitch)
    assert out.shape == held.depth.shape and out.dtype == np.int32
    assert (out[held.depth == 0] == 0).all() and out.max() < len(CLASS_NAMES)


def test_the_shipped_vote_finds_more_object_pixels_on_an_unseen_home():
    """The committed segmenter and its segment classifier on a committed test home they never
    saw: with the vote, more of the objects' pixels get their own class (0.664 -> 0.739 on the
    660 test views, README "Perception"), in small."""
    from pathlib import Path

    from vilabot_warp.perception.dataset import render_set
    from vilabot_warp.perception.segmenter import DEFAULT_CHECKPOINT, load_segmenter
    from vilabot_warp.perception.train import evaluate
    from vilabot_warp.perception.vocabulary import scene_vocabulary_masks
    from vilabot_warp.scene.catalog import OBJECT_BY_NAME
    from vilabot_warp.scene.usd_loader import load_stage

    home = load_stage(str(Path(__file__).resolve().parents[2] / "scenes_usd" / "homes" / "test_000.usda"))
    data = render_set([home], 12, seed=1, progress=False)
    vocabulary = scene_vocabulary_masks([home], CLASS_NAMES)
    plain = load_segmenter(DEFAULT_CHECKPOINT, CLASS_NAMES, min_confidence=0.0, segments=False)
    voted = load_segmenter(DEFAULT_CHECKPOINT, CLASS_NAMES, min_confidence=0.0)
    assert plain.segments is None and voted.segments is not None
    goal = tuple(OBJECT_BY_NAME)
    a = evaluate(plain, data, CLASS_NAMES, goal, vocabulary=vocabulary)
    b = evaluate(voted, data, CLASS_NAMES, goal, vocabulary=vocabulary)
    assert b["goal_object_recall"] > a["goal_object_recall"], (a["goal_object_recall"], b["goal_object_recall"])
    shipped = load_segmenter(DEFAULT_CHECKPOINT, CLASS_NAMES)  # what --seg pred runs
    assert shipped.min_confidence_segment == 0.8 and shipped.segments.weight == 0.5
