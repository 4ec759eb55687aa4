"""``vilabot render SCENE ... [--seg pred [--segmenter DIR]]``: the sensors' one-camera render
(``sensors.cli``), and with ``--seg pred`` the learned segmenter's classes of its RGB beside the
true ones, as the env's ``--seg pred`` gets them. It lives here because the sensors layer does
not import the perception layer above it."""

from __future__ import annotations

import json

import numpy as np

from vilabot_warp.errors import UserError


def register(subparsers) -> None:
    from vilabot_warp.sensors.cli import add_render_parser

    parser = add_render_parser(subparsers)
    parser.add_argument("--seg", default="gt", choices=("gt", "pred"),
                        help="pred: also segment the RGB with the learned segmenter (what `--seg pred` "
                             "runs), written as pred_class_id and drawn beside the true classes")
    parser.add_argument("--segmenter", default=None, metavar="DIR",
                        help="with --seg pred: the checkpoint folder (default: checkpoints/perception)")
    parser.set_defaults(func=_render)


def _render(args) -> int:
    from vilabot_warp.sensors.cli import render

    if args.segmenter is not None and args.seg != "pred":
        raise UserError("--segmenter is read only with --seg pred")
    return render(args, segment=PredictedClasses() if args.seg == "pred" else None)


class PredictedClasses:
    """The ``segment`` hook of ``sensors.cli.render``: the learned segmenter of ``args.segmenter``."""

    @staticmethod
    def check(args) -> None:
        """The learned segmenter sees the image it was trained on (its size and field of view set
        the scale of everything in it, and its height channel reads the hfov): anything else is
        UserError, before the stage loads."""
        from vilabot_warp.perception.segmenter import CONFIG, check_checkpoint

        config = json.loads((check_checkpoint(args.segmenter) / CONFIG).read_text())
        want = (int(config.get("image_width", 160)), int(config.get("image_height", 120)),
                float(config.get("hfov_deg", 42.0)))
        if (args.width, args.height) != want[:2] or abs(args.hfov - want[2]) > 1e-6:
            raise UserError(f"--seg pred: the segmenter was trained on {want[0]}x{want[1]} images with a "
                            f"{want[2]:g} deg field of view; render with --width {want[0]} --height {want[1]} "
                            f"--hfov {want[2]:g}")

    @staticmethod
    def classes(args, scene, class_names, rgb, depth, pitch) -> np.ndarray:
        """(N, H, W) int32: the segmenter's classes of the N images of ``scene`` (the checkpoint's
        thresholds and the home's vocabulary where its config says so; no episode, so nothing is
        sought)."""
        from vilabot_warp.perception.segmenter import load_segmenter, segment
        from vilabot_warp.perception.vocabulary import scene_vocabulary_masks

        segmenter = load_segmenter(args.segmenter, tuple(class_names))
        vocabulary = np.repeat(scene_vocabulary_masks([scene], segmenter.class_names), len(rgb), axis=0)
        return np.asarray(segment(segmenter, rgb, depth, pitch, vocabulary), np.int32)
