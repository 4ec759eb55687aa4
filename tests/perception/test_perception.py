"""The learned segmenter: metrics, the colour-only baseline, training, checkpoints, the shipped model."""

import json

import numpy as np
import pytest

from vilabot_warp.errors import UserError
from vilabot_warp.perception.color_baseline import fit_color_baseline
from vilabot_warp.perception.metrics import confusion, scores
from vilabot_warp.scene.catalog import CLASS_NAMES, OBJECT_BY_NAME, RECEPTACLES, class_color

GOAL = tuple(OBJECT_BY_NAME)


@pytest.fixture(scope="module")
def box_sets():
    """Small renders (40x30) of two differently named box homes: a 'train' and a 'test' set."""
    from vilabot_warp.env.box_home import box_home
    from vilabot_warp.perception.dataset import render_set

    train = render_set([box_home("box_home_1"), box_home("box_home_2")], 24, seed=0, width=40, height=30,
                       progress=False)
    test = render_set([box_home("box_home_3")], 24, seed=1, width=40, height=30, progress=False)
    return train, test


def test_scores_on_a_hand_made_confusion():
    label = np.array([[1, 1, 2, 2], [3, 3, 0, 0]])
    pred = np.array([[1, 2, 2, 2], [3, 1, 5, 5]])  # class 0 (no return) is never counted
    s = scores(confusion(label, pred, 6), ("none", "a", "b", "c", "d", "e"), goal_classes=("c",))
    # a: tp 1, true 2, predicted 2 -> 1/3; b: tp 2, true 2, predicted 3 -> 2/3; c: tp 1, true 2, pred 1 -> 1/2
    assert s["per_class_iou"] == {"a": round(1 / 3, 4), "b": round(2 / 3, 4), "c": 0.5}
    assert s["miou"] == round((1 / 3 + 2 / 3 + 1 / 2) / 3, 4)
    assert s["goal_object_recall"] == 0.5 and s["pixel_accuracy"] == round(4 / 6, 4)
    # c's two pixels: one c, one a (not a goal class).
    assert s["goal_pixels_to"] == {"own_class": 0.5, "another_goal_class": 0.0, "other_classes": 0.5}
    assert s["goal_confusions"] == {"c": [["a", 0.5]]}
    two = scores(confusion(label, pred, 6), ("none", "a", "b", "c", "d", "e"), goal_classes=("a", "b"))
    # a: 1 a, 1 b; b: 2 b -> own 3 of 4, another goal class 1 of 4.
    assert two["goal_pixels_to"] == {"own_class": 0.75, "another_goal_class": 0.25, "other_classes": 0.0}
    assert two["goal_confusions"] == {"a": [["b", 0.5]], "b": []}


def test_scores_match_a_brute_force_reference():
    """Dataset-level IoU per class, accumulated over batches, equals the pixel-set definition
    |pred = c and true = c| / |pred = c or true = c| over the pixels with a return; the mean runs
    over the classes with a true pixel only (a class absent from the truth, predicted or not,
    is not averaged in as 0 or 1)."""
    rng = np.random.default_rng(7)
    c = 7
    label = rng.integers(0, 5, (3, 6, 5))  # classes 5 and 6 never true
    label[0, 0, 0] = 4
    pred = np.where(rng.random(label.shape) < 0.6, label, rng.integers(0, c, label.shape))
    pred[1, 2, 3] = 6  # a false positive of a class absent from the truth
    names = tuple(f"c{k}" for k in range(c))
    conf = sum(confusion(label[i:i + 1], pred[i:i + 1], c) for i in range(len(label)))
    s = scores(conf, names, goal_classes=("c3", "c4"))
    valid = label > 0
    ref = {}
    for k in range(1, c):
        t, p = (label == k) & valid, (pred == k) & valid
        if t.any():
            ref[names[k]] = (t & p).sum() / (t | p).sum()
    assert set(s["per_class_iou"]) == set(ref) == {"c1", "c2", "c3", "c4"}
    for k, v in ref.items():
        assert s["per_class_iou"][k] == round(float(v), 4)
    assert s["miou"] == round(float(np.mean(list(ref.values()))), 4)
    goal = np.isin(label, (3, 4))
    assert s["goal_object_recall"] == round(float((goal & (pred == label)).sum() / goal.sum()), 4)


def test_colour_no_longer_gives_the_class_away(box_sets):
    """The same per-pixel colour classifier that segments the old class-albedo images almost
    perfectly scores far lower on the new RGB of an unseen home."""
    train, test = box_sets
    c = len(CLASS_NAMES)

    def class_albedo_images(data):  # what the kit rendered before issue 13 (unlit, no jitter)
        table = np.round(255 * np.clip(np.array([class_color(n) for n in CLASS_NAMES]), 0, 1) ** (1 / 2.2))
        return table.astype(np.uint8)[data.label]

    old = fit_color_baseline(class_albedo_images(train), train.label, c)
    old_miou = scores(confusion(test.label, old(class_albedo_images(test), test.depth), c), CLASS_NAMES, GOAL)["miou"]
    new = fit_color_baseline(train.rgb, train.label, c)
    new_miou = scores(confusion(test.label, new(test.rgb, test.depth), c), CLASS_NAMES, GOAL)["miou"]
    assert old_miou > 0.9
    assert new_miou < 0.5 * old_miou, (new_miou, old_miou)


def test_renders_are_deterministic_and_labelled_like_the_cast(box_sets):
    from vilabot_warp.env.box_home import box_home
    from vilabot_warp.perception.dataset import render_set

    train, _ = box_sets
    again = render_set([box_home("box_home_1"), box_home("box_home_2")], 24, seed=0, width=40, height=30,
                       progress=False)
    np.testing.assert_array_equal(again.rgb, train.rgb)
    np.testing.assert_array_equal(again.label, train.label)
    assert ((train.label == 0) == (train.depth == 0)).all()
    assert len(np.unique(train.label)) >= 5  # views see structure, furniture and objects


def test_height_above_floor_from_depth_and_pitch(box_sets):
    """The height channel puts the floor at 0 and the counter's top at its 0.9 m (box_home's boxes)."""
    import torch

    from vilabot_warp.perception.unet import height_above_floor

    train, _ = box_sets
    h = height_above_floor(torch.from_numpy(train.depth.astype(np.float32)), torch.from_numpy(train.pitch), 42.0).numpy()
    floor = train.label == CLASS_NAMES.index("floor")
    assert floor.sum() > 1000
    np.testing.assert_allclose(h[floor], 0.0, atol=0.05)
    ceiling = train.label == CLASS_NAMES.index("ceiling")
    if ceiling.any():
        np.testing.assert_allclose(h[ceiling], 2.6, atol=0.05)
    assert (h[train.depth == 0] == 0).all()


def test_tiny_training_round_trip_and_bad_checkpoints(box_sets, tmp_path):
    from vilabot_warp.perception.segmenter import check_checkpoint, load_segmenter
    from vilabot_warp.perception.train import TrainSettings, evaluate, train_segmenter

    train, test = box_sets
    out = tmp_path / "ckpt"
    settings = TrainSettings(steps=3, batch=4, width=4, eval_every=2, save_every=2, val_fraction=0.1)
    config = train_segmenter(train, CLASS_NAMES, out, settings, goal_classes=GOAL, progress=False)
    assert {p.name for p in out.iterdir()} >= {"segmenter.pt", "config.json", "color_baseline.npy", "curve.png",
                                               "train_log.json"}
    assert not (out / "resume.pt").exists()
    seg = load_segmenter(out, CLASS_NAMES)
    pred = seg(test.rgb[:3], test.depth[:3].astype(np.float32), pitch=test.pitch[:3])
    assert pred.shape == test.label[:3].shape and pred.min() >= 0 and pred.max() < len(CLASS_NAMES)
    assert (pred[test.depth[:3] == 0] == 0).all()
    np.testing.assert_array_equal(pred, load_segmenter(out, CLASS_NAMES)(test.rgb[:3], test.depth[:3], test.pitch[:3]))
    assert 0.0 <= evaluate(seg, test, CLASS_NAMES, GOAL)["miou"] <= 1.0
    assert config["class_names"] == list(CLASS_NAMES)

    with pytest.raises(UserError, match="no segmenter checkpoint"):
        check_checkpoint(tmp_path / "nothing")
    with pytest.raises(UserError, match="trained on"):
        load_segmenter(out, CLASS_NAMES[:-1])
    with pytest.raises(UserError, match="trained on"):
        load_segmenter(out, ("horizontal shelving",) + CLASS_NAMES)
    # A home from outside adds its own labels after the catalogue's: the same model, the same answers.
    extended = load_segmenter(out, CLASS_NAMES + ("horizontal shelving", "woman"))
    np.testing.assert_array_equal(pred, extended(test.rgb[:3], test.depth[:3], test.pitch[:3]))
    bad = tmp_path / "bad"
    bad.mkdir()
    (bad / "config.json").write_text(json.dumps({**config, "width": 8}))
    (bad / "segmenter.pt").write_bytes((out / "segmenter.pt").read_bytes())
    with pytest.raises(UserError, match="does not fit"):
        load_segmenter(bad, CLASS_NAMES)


def test_a_second_stage_starts_from_the_first_stages_weights(box_sets, tmp_path):
    """``init_from`` with zero learning rate leaves the first stage's weights as they were (batch
    norm's running statistics aside); a network that does not fit is a UserError."""
    import torch

    from vilabot_warp.perception.train import TrainSettings, train_segmenter

    train, _ = box_sets
    first = tmp_path / "first"
    train_segmenter(train, CLASS_NAMES, first, TrainSettings(steps=2, batch=2, width=4, val_fraction=0.0),
                    progress=False)
    second = tmp_path / "second"
    config = train_segmenter(train, CLASS_NAMES, second, TrainSettings(steps=1, batch=2, width=4, lr=1e-12,
                                                                        val_fraction=0.0),
                             progress=False, init_from=first)
    assert config["init_from"] == str(first)
    a = torch.load(first / "segmenter.pt", weights_only=True)
    b = torch.load(second / "segmenter.pt", weights_only=True)
    for k in a:
        if "running" not in k and "num_batches" not in k:
            torch.testing.assert_close(a[k], b[k], atol=1e-6, rtol=0)
    with pytest.raises(UserError, match="does not fit"):
        train_segmenter(train, CLASS_NAMES, tmp_path / "third", TrainSettings(steps=1, batch=2, width=8),
                        progress=False, init_from=first)


def test_training_resumes_where_it_stopped(box_sets, tmp_path):
    """A run stopped after its resume file and started again ends with the uninterrupted run's weights."""
    import torch

    from vilabot_warp.perception import train as train_mod
    from vilabot_warp.perception.train import TrainSettings, train_segmenter

    train, _ = box_sets
    settings = TrainSettings(steps=4, batch=2, width=4, eval_every=100, save_every=2, val_fraction=0.0)
    straight = tmp_path / "straight"
    train_segmenter(train, CLASS_NAMES, straight, settings, progress=False)

    resumed = tmp_path / "resumed"
    calls = {"n": 0}
    real_save = torch.save

    def stop_after_resume_file(obj, path, *a, **k):
        real_save(obj, path, *a, **k)
        if str(path).endswith(".tmp"):
            calls["n"] += 1
            raise KeyboardInterrupt  # killed right after the step-2 resume file was written

    train_mod_torch_save = torch.save
    torch.save = stop_after_resume_file
    try:
        with pytest.raises(KeyboardInterrupt):
            train_segmenter(train, CLASS_NAMES, resumed, settings, progress=False)
    finally:
        torch.save = train_mod_torch_save
    (resumed / "resume.tmp").replace(resumed / "resume.pt")
    train_segmenter(train, CLASS_NAMES, resumed, settings, progress=False)
    a = torch.load(straight / "segmenter.pt", weights_only=True)
    b = torch.load(resumed / "segmenter.pt", weights_only=True)
    assert calls["n"] == 1 and train_mod is not None
    for k in a:
        torch.testing.assert_close(a[k], b[k])


def test_the_shipped_segmenter_beats_the_colour_baseline_on_an_unseen_home():
    """The committed model on a committed test home it never saw: the recorded gap, in small."""
    from pathlib import Path

    from vilabot_warp.perception.color_baseline import ColorBaseline
    from vilabot_warp.perception.dataset import render_set
    from vilabot_warp.perception.segmenter import DEFAULT_CHECKPOINT, load_segmenter
    from vilabot_warp.perception.train import evaluate
    from vilabot_warp.scene.usd_loader import load_stage

    home = load_stage(str(Path(__file__).resolve().parents[2] / "scenes_usd" / "homes" / "test_000.usda"))
    data = render_set([home], 12, seed=1, progress=False)
    seg = load_segmenter(DEFAULT_CHECKPOINT, CLASS_NAMES, min_confidence=0.0)
    base = ColorBaseline(table=np.load(DEFAULT_CHECKPOINT / "color_baseline.npy").astype(np.int64))
    ours = evaluate(seg, data, CLASS_NAMES, GOAL)
    colour = evaluate(base, data, CLASS_NAMES, GOAL)
    assert ours["pixel_accuracy"] > colour["pixel_accuracy"] + 0.1
    assert ours["miou"] > 2 * colour["miou"], (ours["miou"], colour["miou"])


def test_min_confidence_relabels_only_the_unsure_pixels_and_the_sweep_is_monotone(box_sets, tmp_path):
    """Above the threshold a pixel keeps the argmax; below it, it is "unlabeled"; 0 is the plain
    argmax. The sweep's recall and false detections can only fall as the threshold rises, and
    its recall at 0 is the brute-force one of the plain argmax. A threshold of 1 or more in a
    config is a UserError."""
    import torch

    from vilabot_warp.perception.confidence import choose, sweep
    from vilabot_warp.perception.segmenter import check_checkpoint, load_segmenter
    from vilabot_warp.perception.train import TrainSettings, train_segmenter
    from vilabot_warp.perception.unet import to_input

    train, test = box_sets
    out = tmp_path / "ckpt"
    train_segmenter(train, CLASS_NAMES, out, TrainSettings(steps=3, batch=4, width=4, val_fraction=0.0),
                    progress=False)
    rgb, depth, pitch = test.rgb[:4], test.depth[:4].astype(np.float32), test.pitch[:4]
    plain = load_segmenter(out, CLASS_NAMES)(rgb, depth, pitch=pitch)
    seg = load_segmenter(out, CLASS_NAMES, min_confidence=0.0)
    with torch.inference_mode():
        probs = seg.net(to_input(torch.from_numpy(rgb), torch.from_numpy(depth), torch.from_numpy(pitch))).softmax(1)
    conf = probs.max(1).values.numpy()
    tau = float(np.median(conf[depth > 0]))
    sure = load_segmenter(out, CLASS_NAMES, min_confidence=tau)(rgb, depth, pitch=pitch)
    keep = (conf >= tau) & (depth > 0)
    np.testing.assert_array_equal(sure[keep], plain[keep])
    assert (sure[(conf < tau) & (depth > 0)] == CLASS_NAMES.index("unlabeled")).all()
    assert 0 < keep.sum() < (depth > 0).sum()

    receptacles = tuple(r.name for r in RECEPTACLES)
    rows = sweep(seg, test, CLASS_NAMES, GOAL, thresholds=(0.0, 0.2, 0.5, 0.9), receptacle_classes=receptacles)
    for key in ("person_recall", "false_person_views", "object_recall", "false_object_classes_per_view",
                "receptacle_recall"):
        values = [r[key] for r in rows]
        assert values == sorted(values, reverse=True), (key, values)
    pred = seg(test.rgb, test.depth.astype(np.float32), pitch=test.pitch)
    person = test.label == CLASS_NAMES.index("person")
    if person.any():
        assert rows[0]["person_recall"] == round(float((pred[person] == test.label[person]).mean()), 3)
    # the receptacles' figures by brute force at the plain argmax: right pixels over true ones, over said ones
    ids = [CLASS_NAMES.index(r) for r in receptacles]
    truth, said = np.isin(test.label, ids), np.isin(pred, ids)
    right = ((pred == test.label) & truth).sum()
    assert truth.any()
    assert rows[0]["receptacle_recall"] == round(float(right / truth.sum()), 3)
    assert rows[0]["receptacle_precision"] == round(float(right / max(said.sum(), 1)), 3)
    assert choose(rows) in (0.0, 0.2, 0.5, 0.9)

    config = json.loads((out / "config.json").read_text())
    (out / "config.json").write_text(json.dumps({**config, "min_confidence": 1.0}))
    with pytest.raises(UserError, match="min_confidence"):
        check_checkpoint(out)


def _logit_table(winners, seed: int, shape):
    """A network that is a fixed table of logits of ``shape`` (n, h, w) images: each pixel's
    class is drawn from ``winners`` and leads by a random margin, so its class and confidence
    are known. Returns (the network's class, the (n, h, w) confidences, the argmax)."""
    import torch

    n, h, w = shape
    rng = np.random.default_rng(seed)
    logits = torch.from_numpy(rng.normal(size=(n, len(CLASS_NAMES), h, w)).astype(np.float32))
    winner = rng.choice(winners, size=(n, h, w))
    strength = torch.from_numpy(rng.uniform(0.0, 8.0, (n, h, w)).astype(np.float32))
    for k in range(n):
        for v in range(h):
            for u in range(w):
                logits[k, winner[k, v, u], v, u] += strength[k, v, u]

    class Table(torch.nn.Module):
        def forward(self, x):
            return logits[: x.shape[0]]

    conf, arg = (t.numpy() for t in logits.softmax(1).max(1))
    return Table, conf, arg


def test_the_person_and_the_receptacles_have_thresholds_of_their_own(box_sets, tmp_path):
    """``min_confidence_person`` and ``min_confidence_receptacle`` in a config bar the person's
    and every receptacle class's pixels at their own thresholds and every other class at
    ``min_confidence``; a threshold passed to the loader is every class's. The network is a
    fixed table of logits, so each pixel's class and confidence are known."""

    from vilabot_warp.perception.segmenter import NetSegmenter, check_checkpoint
    from vilabot_warp.perception.train import TrainSettings, train_segmenter

    n, h, w = 2, 6, 8
    person, cup, counter, unlabeled = (CLASS_NAMES.index(k) for k in ("person", "cup", "counter", "unlabeled"))
    Table, conf, arg = _logit_table([person, cup, counter], 0, (n, h, w))
    rgb = np.zeros((n, h, w, 3), np.uint8)
    depth = np.ones((n, h, w), np.float32)
    config = {"class_names": list(CLASS_NAMES), "use_depth": False}
    three = NetSegmenter(Table(), config, min_confidence=0.3, min_confidence_person=0.8,
                         min_confidence_receptacle=0.5)(rgb, depth)
    bar = np.select([arg == person, arg == counter], [0.8, 0.5], 0.3)
    np.testing.assert_array_equal(three, np.where(conf >= bar, arg, unlabeled))
    for k, hi in ((person, 0.8), (counter, 0.5)):  # the cases that tell them apart
        assert ((arg == k) & (conf >= 0.3) & (conf < hi)).any()
    one = NetSegmenter(Table(), config, min_confidence=0.3)(rgb, depth)
    np.testing.assert_array_equal(one, np.where(conf >= 0.3, arg, unlabeled))

    train, _ = box_sets
    out = tmp_path / "ckpt"
    train_segmenter(train, CLASS_NAMES, out, TrainSettings(steps=1, batch=2, width=4, val_fraction=0.0),
                    progress=False)
    saved = json.loads((out / "config.json").read_text())
    from vilabot_warp.perception.segmenter import load_segmenter

    (out / "config.json").write_text(json.dumps({**saved, "min_confidence": 0.3, "min_confidence_person": 0.8,
                                                 "min_confidence_receptacle": 0.5}))
    seg = load_segmenter(out, CLASS_NAMES)
    assert (seg.min_confidence, seg.min_confidence_person, seg.min_confidence_receptacle) == (0.3, 0.8, 0.5)
    argmax = load_segmenter(out, CLASS_NAMES, min_confidence=0.0)  # eval's argmax
    assert (argmax.min_confidence_person, argmax.min_confidence_receptacle) == (0.0, 0.0)
    for key in ("min_confidence_person", "min_confidence_receptacle"):
        (out / "config.json").write_text(json.dumps({**saved, key: 1.5}))
        with pytest.raises(UserError, match=key):
            check_checkpoint(out)


def test_the_sought_object_has_a_bar_of_its_own(tmp_path):
    """``min_confidence_sought``: where an image's episode looks for a pickable object (``sought``),
    that class's pixels are held to the lower bar, still as the argmax's class; the receptacle it
    seeks keeps its own bar, and an image that seeks nothing (or a segmenter without the setting)
    is as before. ``segment`` hands ``sought`` only to a segmenter that reads it."""

    from vilabot_warp.perception.segmenter import NetSegmenter, check_checkpoint, segment

    n, h, w = 2, 6, 8
    cup, mug, counter, unlabeled = (CLASS_NAMES.index(k) for k in ("cup", "mug", "counter", "unlabeled"))
    Table, conf, arg = _logit_table([cup, mug, counter], 1, (n, h, w))
    rgb = np.zeros((n, h, w, 3), np.uint8)
    depth = np.ones((n, h, w), np.float32)
    config = {"class_names": list(CLASS_NAMES), "use_depth": False}
    sought = np.array([[cup, counter], [-1, -1]])
    seg = NetSegmenter(Table(), config, min_confidence=0.8, min_confidence_receptacle=0.6,
                       min_confidence_sought=0.3)
    got = segment(seg, rgb, depth, None, None, sought)
    bar = np.select([arg == counter, (arg == cup) & (np.arange(n)[:, None, None] == 0)], [0.6, 0.3], 0.8)
    np.testing.assert_array_equal(got, np.where(conf >= bar, arg, unlabeled))
    assert ((arg == cup) & (conf >= 0.3) & (conf < 0.8))[0].any()  # a case that tells them apart
    plain = NetSegmenter(Table(), config, min_confidence=0.8, min_confidence_receptacle=0.6)
    assert not plain.uses_sought
    expected = np.where(conf >= np.where(arg == counter, 0.6, 0.8), arg, unlabeled)
    np.testing.assert_array_equal(segment(plain, rgb, depth, None, None, sought), expected)
    np.testing.assert_array_equal(seg(rgb, depth), expected)  # nothing sought

    out = tmp_path / "ckpt"
    out.mkdir()
    (out / "segmenter.pt").write_bytes(b"")
    (out / "config.json").write_text(json.dumps({**config, "width": 4, "min_confidence_sought": 1.5}))
    with pytest.raises(UserError, match="min_confidence_sought"):
        check_checkpoint(out)


def test_the_views_cache_is_keyed_by_the_homes_content_not_their_names(tmp_path):
    """``cached_set`` serves a home's cached views only while the home is the same: a home of the
    same name whose geometry changed (the catalogue's meshes, the generator's seed) is rendered
    again, not served the old home's views."""
    import dataclasses

    from vilabot_warp.env.box_home import box_home
    from vilabot_warp.perception.dataset import cache_key, cached_set

    home = box_home("box_home_1")
    moved = dataclasses.replace(home, vertices_w=home.vertices_w + np.float32(0.01))
    key = cache_key([home], 4, 0, 40, 30)
    assert cache_key([box_home("box_home_1")], 4, 0, 40, 30) == key  # built again: the same home
    assert cache_key([moved], 4, 0, 40, 30) != key
    assert cache_key([home], 4, 1, 40, 30) != key  # another view seed
    first = cached_set([home], 4, 0, tmp_path, 40, 30, progress=False)
    assert len(list(tmp_path.glob("views-*.npz"))) == 1
    again = cached_set([home], 4, 0, tmp_path, 40, 30, progress=False)
    assert np.array_equal(first.depth, again.depth) and len(list(tmp_path.glob("views-*.npz"))) == 1
    other = cached_set([moved], 4, 0, tmp_path, 40, 30, progress=False)
    assert len(list(tmp_path.glob("views-*.npz"))) == 2 and not np.array_equal(first.depth, other.depth)
