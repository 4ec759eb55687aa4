"""``vilabot perception train|eval``: the learned segmenter's training and its score on unseen homes.

    vilabot perception train [--out checkpoints/perception]
    vilabot perception eval --split test --json
    vilabot perception confidence [--checkpoint DIR] [--json]

Both render their views once (``perception.dataset``, cached under ``--cache``, default
``out/perception``) from the split's generated homes. ``eval`` prints ``miou`` (over the classes
with a true pixel), ``per_class_iou``, ``goal_object_recall`` (the pixels of the pickable objects,
every one of which is some episode's goal, labelled as their own class) and
``color_baseline_miou`` (the per-pixel colour classifier fitted on the training renders, shipped
beside the model), and where the goal objects' pixels go (``goal_pixels_to``, ``goal_confusions``);
``home_vocabulary`` holds the same scores where each home's pixels may only be answered with the
classes its object and receptacle lists allow (``perception.vocabulary``; what ``--seg pred``
does when the checkpoint's config says ``"vocabulary": "home"``), and
``home_vocabulary_segment_vote`` the same with every object segment voted on again where the
checkpoint has its segment classifier (``perception.segments``).

    vilabot perception segments [--checkpoint DIR] [--steps N] [--weight W] [--json]

trains that classifier on the true object segments of the checkpoint's training views, prints the
objects' scores on the views its training held out, per pixel and with the vote, and writes
``segments.pt``, ``segments`` and ``min_confidence_segment`` (its rule: no more false object
classes per view than the per-pixel rule at ``min_confidence``) into the folder.
"""

from __future__ import annotations

import json
import sys
import time

from vilabot_warp.errors import UserError

TRAIN_VIEWS_PER_HOME = 120
EVAL_VIEWS_PER_HOME = 60
#: The view seeds of the two sets (different draws even where a home were in both).
TRAIN_SEED, EVAL_SEED = 0, 1


def register(subparsers) -> None:
    p = subparsers.add_parser("perception", help="train or score the learned segmenter (--seg pred)",
                              description="The segmenter behind --seg pred: RGB + depth -> class ids.")
    sub = p.add_subparsers(dest="perception_command", required=True, metavar="{train,eval,confidence,segments}")
    t = sub.add_parser("train", help="render the training homes and train the segmenter",
                       description="Render views of the 38 training homes (cached) and train the compact U-Net.")
    t.add_argument("--out", default=None, metavar="DIR",
                   help="checkpoint folder (default: checkpoints/perception, what --seg pred loads)")
    t.add_argument("--split", default="train", help="homes to train on (default train)")
    t.add_argument("--views-per-home", type=int, default=TRAIN_VIEWS_PER_HOME,
                   help=f"rendered views per home (default {TRAIN_VIEWS_PER_HOME})")
    t.add_argument("--steps", type=int, default=None, help="optimiser steps (default 4000)")
    t.add_argument("--batch", type=int, default=None, help="images a step (default 16)")
    t.add_argument("--width", type=int, default=None, help="the U-Net's first-level channels (default 16)")
    t.add_argument("--lr", type=float, default=None, help="AdamW's peak learning rate, one-cycle (default 1e-2)")
    t.add_argument("--focus", type=float, default=None,
                   help="share of crops centred on a class drawn uniformly from the image's (default 0.5)")
    t.add_argument("--weight-c", type=float, default=None,
                   help="class weights 1 / ln(c + frequency): c > 1, nearer 1 weighs rare classes more (default 1.02)")
    t.add_argument("--eval-every", type=int, default=None, help="steps between held-out scores (default 1000)")
    t.add_argument("--init", default=None, metavar="DIR",
                   help="start from this segmenter checkpoint's weights (a second stage; default: from scratch)")
    t.add_argument("--vocabulary", choices=("all", "home"), default=None,
                   help="home: train (and run) the softmax over each home's object and receptacle "
                        "lists only (perception/vocabulary.py; default all)")
    t.add_argument("--max-wall-s", type=float, default=None,
                   help="stop once training has run this many seconds (default: no limit)")
    t.add_argument("--no-depth", action="store_true", help="RGB only (default: RGB + depth)")
    t.add_argument("--threads", type=int, default=1, help="torch threads (default 1)")
    t.add_argument("--cache", default="out/perception", metavar="DIR", help="where the renders are cached")
    t.set_defaults(func=run_train)
    e = sub.add_parser("eval", help="score the segmenter and the colour baseline on a split's homes",
                       description="mIoU, per-class IoU and goal-object recall on the split's homes.")
    e.add_argument("--split", default="test", help="homes to score on (default: test, the 11 unseen homes)")
    e.add_argument("--checkpoint", default=None, metavar="DIR", help="segmenter folder (default checkpoints/perception)")
    e.add_argument("--views-per-home", type=int, default=EVAL_VIEWS_PER_HOME,
                   help=f"rendered views per home (default {EVAL_VIEWS_PER_HOME})")
    e.add_argument("--cache", default="out/perception", metavar="DIR", help="where the renders are cached")
    e.add_argument("--json", action="store_true", help="print the result as one JSON object")
    e.set_defaults(func=run_eval)
    c = sub.add_parser("confidence", help="false detections and recall against min_confidence (held-out views)",
                       description="Sweep the per-pixel confidence threshold --seg pred applies, on the training "
                                   "views the segmenter's training held out (perception/confidence.py).")
    c.add_argument("--checkpoint", default=None, metavar="DIR", help="segmenter folder (default checkpoints/perception)")
    c.add_argument("--cache", default="out/perception", metavar="DIR", help="where the renders are cached")
    c.add_argument("--vocabulary", choices=("all", "home"), default=None,
                   help="the classes a view may be answered with: all, or its home's (default: the checkpoint's)")
    c.add_argument("--json", action="store_true", help="print the rows as one JSON object")
    c.set_defaults(func=run_confidence)
    g = sub.add_parser("segments", help="train the segment classifier that relabels each object segment (held-out table)",
                       description="Train the classifier that looks at each object segment of the segmenter's argmax "
                                   "again (perception/segments.py) on the true object segments of the segmenter's "
                                   "training views, choose its threshold on the views its training held out, and "
                                   "write it into the checkpoint folder.")
    g.add_argument("--checkpoint", default=None, metavar="DIR", help="segmenter folder (default checkpoints/perception)")
    g.add_argument("--cache", default="out/perception", metavar="DIR", help="where the renders are cached")
    g.add_argument("--steps", type=int, default=2000, help="optimiser steps (default 2000)")
    g.add_argument("--weight", type=float, default=0.5,
                   help="the classifier's log-probability weight beside the U-Net's (default 0.5)")
    g.add_argument("--max-wall-s", type=float, default=None, help="stop once training has run this many seconds")
    g.add_argument("--threads", type=int, default=1, help="torch threads (default 1)")
    g.add_argument("--json", action="store_true", help="print the held-out table as one JSON object")
    g.set_defaults(func=run_segments)


def _homes(split: str, progress: bool = True):
    from vilabot_warp.eval.homes import generated_homes, split_scenes

    names, seed = split_scenes(split)
    return generated_homes(names, seed, progress=progress)


def _check_count(name: str, value, lo: int = 1, hi: int = 100_000) -> None:
    if value is not None and not lo <= value <= hi:
        raise UserError(f"--{name} must be in {lo}..{hi}, got {value}")


def run_train(args) -> int:
    from vilabot_warp.paths import check_output_dir
    from vilabot_warp.perception.segmenter import DEFAULT_CHECKPOINT

    for name in ("views_per_home", "steps", "batch", "width", "threads", "eval_every"):
        _check_count(name.replace("_", "-"), getattr(args, name), hi=64 if name == "threads" else 100_000)
    if args.lr is not None and not 0.0 < args.lr <= 1.0:
        raise UserError(f"--lr must be in (0, 1], got {args.lr}")
    if args.max_wall_s is not None and not args.max_wall_s > 0.0:
        raise UserError(f"--max-wall-s must be > 0, got {args.max_wall_s}")
    if args.focus is not None and not 0.0 <= args.focus <= 1.0:
        raise UserError(f"--focus must be in [0, 1], got {args.focus}")
    if args.weight_c is not None and not 1.0 < args.weight_c <= 100.0:
        raise UserError(f"--weight-c must be in (1, 100], got {args.weight_c}")
    if args.init is not None:
        from vilabot_warp.perception.segmenter import check_checkpoint

        check_checkpoint(args.init)
    out = check_output_dir(args.out or str(DEFAULT_CHECKPOINT))
    from vilabot_warp.perception.dataset import cached_set
    from vilabot_warp.perception.train import TrainSettings, train_segmenter
    from vilabot_warp.perception.vocabulary import scene_vocabulary_masks
    from vilabot_warp.scene.catalog import CLASS_NAMES, OBJECT_BY_NAME

    t0 = time.time()
    homes = _homes(args.split)
    data = cached_set(homes, args.views_per_home, TRAIN_SEED, args.cache)
    render_s = time.time() - t0
    kw = {k: getattr(args, k) for k in ("steps", "batch", "width", "lr", "focus", "weight_c", "eval_every",
                                        "vocabulary", "max_wall_s")
          if getattr(args, k) is not None}
    settings = TrainSettings(use_depth=not args.no_depth, threads=args.threads, **kw)
    command = "vilabot " + " ".join(sys.argv[1:]) if sys.argv[1:2] == ["perception"] else None
    config = train_segmenter(data, CLASS_NAMES, out, settings, goal_classes=tuple(OBJECT_BY_NAME),
                             extra_config={"views_per_home": args.views_per_home, "view_seed": TRAIN_SEED,
                                           "split": args.split, "command": command},
                             init_from=args.init, vocabulary_masks=scene_vocabulary_masks(homes, CLASS_NAMES))
    print(f"perception train: {len(data)} views of {len(data.homes)} homes (render or cache {render_s:.0f} s), "
          f"{config['steps_done']} of {settings.steps} steps in {config['train_wall_s']:.0f} s -> {out}")
    return 0


def perception_eval(split: str, checkpoint=None, views_per_home: int = EVAL_VIEWS_PER_HOME,
                    cache: str = "out/perception", progress: bool = True) -> dict:
    """The segmenter's and the colour baseline's scores on ``split``'s homes (the dict ``--json`` prints)."""
    import numpy as np

    from vilabot_warp.perception.color_baseline import ColorBaseline
    from vilabot_warp.perception.dataset import cached_set
    from vilabot_warp.perception.segmenter import NetSegmenter, check_checkpoint, load_segmenter
    from vilabot_warp.perception.train import evaluate
    from vilabot_warp.perception.vocabulary import scene_vocabulary_masks
    from vilabot_warp.scene.catalog import CLASS_NAMES, OBJECT_BY_NAME

    folder = check_checkpoint(checkpoint)
    segmenter = load_segmenter(folder, CLASS_NAMES, min_confidence=0.0, segments=False)  # the network's own argmax
    base_path = folder / "color_baseline.npy"
    if not base_path.is_file():
        raise UserError(f"{folder} has no color_baseline.npy; train the segmenter again")
    baseline = ColorBaseline(table=np.load(base_path).astype(np.int64))
    homes = _homes(split, progress)
    data = cached_set(homes, views_per_home, EVAL_SEED, cache, progress=progress)
    goal = tuple(OBJECT_BY_NAME)
    t0 = time.time()
    ours = evaluate(segmenter, data, CLASS_NAMES, goal)
    seg_s = time.time() - t0
    base = evaluate(baseline, data, CLASS_NAMES, goal)
    # The same network, told each home's vocabulary (loaded once).
    told = NetSegmenter(segmenter.net, segmenter.config, segmenter.device, min_confidence=0.0, vocabulary="home")
    in_home = evaluate(told, data, CLASS_NAMES, goal, vocabulary=scene_vocabulary_masks(homes, CLASS_NAMES))
    # And with the segment vote (perception/segments.py) where the checkpoint has its classifier:
    # the home's vocabulary, every object segment relabelled by the vote, no threshold.
    from vilabot_warp.perception.segments import load_segment_model

    model = load_segment_model(folder, segmenter.config)
    voted = None
    if model is not None:
        voter = NetSegmenter(segmenter.net, segmenter.config, segmenter.device, min_confidence=0.0,
                             vocabulary="home", segments=model, min_confidence_segment=0.0)
        voted = evaluate(voter, data, CLASS_NAMES, goal, vocabulary=scene_vocabulary_masks(homes, CLASS_NAMES))
    return {"split": split, "homes": len(data.homes), "views": len(data), "checkpoint": str(folder),
            "miou": ours["miou"], "goal_object_recall": ours["goal_object_recall"],
            "pixel_accuracy": ours["pixel_accuracy"], "color_baseline_miou": base["miou"],
            "color_baseline_goal_object_recall": base["goal_object_recall"],
            "color_baseline_pixel_accuracy": base["pixel_accuracy"],
            "segmenter_ms_per_image": round(1000 * seg_s / max(len(data), 1), 2),
            "goal_pixels_to": ours["goal_pixels_to"],
            "per_class_iou": ours["per_class_iou"], "goal_confusions": ours["goal_confusions"],
            "home_vocabulary": {k: in_home[k] for k in ("miou", "goal_object_recall", "pixel_accuracy",
                                                        "goal_pixels_to", "per_class_iou")},
            "home_vocabulary_segment_vote": None if voted is None else {
                k: voted[k] for k in ("miou", "goal_object_recall", "pixel_accuracy", "goal_pixels_to",
                                      "per_class_iou")}}


def run_eval(args) -> int:
    from vilabot_warp.perception.segmenter import check_checkpoint

    _check_count("views-per-home", args.views_per_home)
    check_checkpoint(args.checkpoint)  # before any home is built
    result = perception_eval(args.split, args.checkpoint, args.views_per_home, args.cache)
    if args.json:
        print(json.dumps(result))
    else:
        for k, v in result.items():
            if k not in ("per_class_iou", "goal_confusions", "home_vocabulary"):
                print(f"{k:>34}: {v}")
        worst = sorted(result["per_class_iou"].items(), key=lambda kv: kv[1])[:10]
        print(f"{'lowest per-class IoU':>34}: " + ", ".join(f"{k} {v:.2f}" for k, v in worst))
        home = result["home_vocabulary"]
        print(f"{'with the home vocabulary':>34}: miou {home['miou']}, goal_object_recall "
              f"{home['goal_object_recall']}, pixel_accuracy {home['pixel_accuracy']}")
    return 0


def run_confidence(args) -> int:
    from vilabot_warp.perception.confidence import choose, sweep
    from vilabot_warp.perception.dataset import cached_set
    from vilabot_warp.perception.segmenter import check_checkpoint, load_segmenter
    from vilabot_warp.perception.train import TrainSettings, held_out_views
    from vilabot_warp.perception.vocabulary import scene_vocabulary_masks
    from vilabot_warp.scene.catalog import CLASS_NAMES, OBJECT_BY_NAME, RECEPTACLES

    folder = check_checkpoint(args.checkpoint)
    seg = load_segmenter(folder, CLASS_NAMES, min_confidence=0.0, vocabulary=args.vocabulary)
    config = seg.config
    if "settings" not in config:
        raise UserError(f"{folder}: its config does not say which views its training held out")
    homes = _homes("train")
    data = cached_set(homes, int(config.get("views_per_home", TRAIN_VIEWS_PER_HOME)),
                      int(config.get("view_seed", TRAIN_SEED)), args.cache)
    settings = config["settings"]
    held_out = held_out_views(data, TrainSettings(val_fraction=settings["val_fraction"], seed=settings["seed"]))
    vocabulary = scene_vocabulary_masks(homes, CLASS_NAMES) if seg.uses_vocabulary else None
    rows = sweep(seg, held_out, CLASS_NAMES, tuple(OBJECT_BY_NAME), vocabulary=vocabulary,
                 receptacle_classes=tuple(r.name for r in RECEPTACLES))
    if args.json:
        print(json.dumps({"held_out_views": len(held_out), "vocabulary": seg.vocabulary, "rows": rows,
                          "chosen": choose(rows)}))
        return 0
    print(f"{len(held_out)} held-out training views, vocabulary {seg.vocabulary}; "
          f"the rule chooses min_confidence {choose(rows)}")
    for r in rows:
        print("  ".join(f"{k} {v}" for k, v in r.items()))
    return 0


def run_segments(args) -> int:
    _check_count("steps", args.steps)
    if args.weight < 0:
        raise UserError(f"--weight must be >= 0, got {args.weight}")
    from vilabot_warp.perception.segmenter import check_checkpoint

    folder = check_checkpoint(args.checkpoint)  # before torch or any home
    import numpy as np
    import torch

    from vilabot_warp.perception.dataset import cached_set
    from vilabot_warp.perception.segmenter import CONFIG, load_segmenter
    from vilabot_warp.perception.segments import (
        SEGMENT_WEIGHTS,
        SegmentModel,
        choose_segment_threshold,
        fit_segment_classifier,
        held_out_table,
    )
    from vilabot_warp.perception.train import TrainSettings, held_out_split, held_out_views
    from vilabot_warp.perception.vocabulary import scene_vocabulary_masks
    from vilabot_warp.scene.catalog import CLASS_NAMES, OBJECT_BY_NAME

    seg = load_segmenter(folder, CLASS_NAMES, min_confidence=0.0, segments=False)
    config = seg.config
    if "settings" not in config:
        raise UserError(f"{folder}: its config does not say which views its training held out")
    torch.set_num_threads(args.threads)
    homes = _homes("train")
    data = cached_set(homes, int(config.get("views_per_home", TRAIN_VIEWS_PER_HOME)),
                      int(config.get("view_seed", TRAIN_SEED)), args.cache)
    settings = TrainSettings(val_fraction=config["settings"]["val_fraction"], seed=config["settings"]["seed"])
    _, train_idx = held_out_split(len(data), settings)
    vocabulary = scene_vocabulary_masks(homes, CLASS_NAMES)
    objects = tuple(OBJECT_BY_NAME)
    net, mean, std, steps, wall, n_segments = fit_segment_classifier(
        data, train_idx, CLASS_NAMES, objects, vocabulary, steps=args.steps, max_wall_s=args.max_wall_s,
        hfov_deg=seg.hfov_deg)
    model = SegmentModel(net=net, object_ids=np.array([CLASS_NAMES.index(o) for o in objects]),
                         feature_mean=mean, feature_std=std, weight=args.weight)
    # The rule compares with the per-pixel threshold the config runs, so the table holds its row.
    pixel_threshold = float(config.get("min_confidence", 0.8))
    rows = held_out_table(seg, model, held_out_views(data, settings),
                          vocabulary if seg.uses_vocabulary else None,
                          pixel_thresholds=tuple(sorted({0.7, 0.8, 0.9, pixel_threshold})))
    chosen = choose_segment_threshold(rows, pixel_threshold)
    torch.save({k: v.detach().clone() for k, v in net.state_dict().items()}, folder / SEGMENT_WEIGHTS)
    config["segments"] = {"objects": list(objects), "weight": args.weight,
                          "feature_mean": [round(float(v), 6) for v in mean],
                          "feature_std": [round(float(v), 6) for v in std],
                          "steps_done": steps, "train_wall_s": wall, "train_segments": n_segments,
                          "command": "vilabot perception " + " ".join(sys.argv[2:]),
                          "held_out": rows}
    config["min_confidence_segment"] = chosen
    (folder / CONFIG).write_text(json.dumps(config, indent=1) + "\n")
    if args.json:
        print(json.dumps({"train_segments": n_segments, "steps_done": steps, "train_wall_s": wall,
                          "rows": rows, "chosen": chosen}))
        return 0
    print(f"segment classifier: {n_segments} true object segments, {steps} steps, {wall} s; "
          f"written to {folder / SEGMENT_WEIGHTS}")
    print(f"held-out views ({len(held_out_views(data, settings))}); min_confidence_segment {chosen} "
          f"(false object classes per view no more than the pixel rule's at {pixel_threshold})")
    for r in rows:
        print("  ".join(f"{k} {v}" for k, v in r.items()))
    return 0
