"""How the segmenter's ``min_confidence`` was chosen: false detections and recall against it.

    vilabot perception confidence [--checkpoint DIR] [--json]     (eval/perception_cli.py)

On the views the segmenter's training held out (training homes; the test homes play no part),
for each threshold of ``THRESHOLDS`` (a pixel below it is "unlabeled"): the person's pixel
recall, the share of person-free views that still show a person blob of at least
``PERSON_BLOB_PX`` pixels (FindPer would walk to it and stop), the pickable objects' pixel
recall, and the object classes absent from a view that it shows with at least
``OBJECT_BLOB_PX`` pixels, per view (FindObj's wrong goals); with ``receptacle_classes``, the
receptacles' pixel recall, precision and F1 too (FindObj looks for its goal on one). The skills keep every labelled
pixel in their maps for the whole episode, so the false detections per view, not the IoU, set
how often a skill stops at the wrong thing.
"""

from __future__ import annotations

import numpy as np

THRESHOLDS = (0.0, 0.3, 0.5, 0.6, 0.7, 0.75, 0.8, 0.85, 0.9)
PERSON_BLOB_PX = 20
OBJECT_BLOB_PX = 10
#: The rule that picked the shipped ``min_confidence``: the lowest threshold at which fewer than
#: this share of person-free held-out views show a person blob.
FALSE_PERSON_VIEWS_MAX = 0.02


def _group_scores(pred: np.ndarray, label: np.ndarray, ids: np.ndarray, prefix: str) -> dict:
    """Pixel recall, precision and F1 of the classes ``ids`` (a pixel counts when its class is right)."""
    truth, said = np.isin(label, ids), np.isin(pred, ids)
    right = ((pred == label) & truth).sum()
    return {f"{prefix}_recall": round(float(right / max(truth.sum(), 1)), 3),
            f"{prefix}_precision": round(float(right / max(said.sum(), 1)), 3),
            f"{prefix}_f1": round(float(2 * right / max(truth.sum() + said.sum(), 1)), 3)}


def sweep(segmenter, data, class_names: tuple[str, ...], object_classes: tuple[str, ...],
          thresholds=THRESHOLDS, batch: int = 32, vocabulary: np.ndarray | None = None,
          receptacle_classes: tuple[str, ...] = ()) -> list[dict]:
    """One row per threshold (see the module docstring) for ``segmenter`` (a ``NetSegmenter``;
    its own threshold is not used) on ``data`` (a ``SegmentationSet``); ``vocabulary`` (homes,
    C) bool, where given, leaves each view only its home's classes (``perception.vocabulary``)."""
    import torch

    from vilabot_warp.perception.unet import to_input
    from vilabot_warp.perception.vocabulary import restrict_logits

    probs_max, arg = [], []
    with torch.inference_mode():
        for a in range(0, len(data), batch):
            x = to_input(torch.from_numpy(data.rgb[a:a + batch]),
                         torch.from_numpy(data.depth[a:a + batch].astype(np.float32)),
                         torch.from_numpy(np.asarray(data.pitch[a:a + batch], np.float32)),
                         segmenter.use_depth, segmenter.hfov_deg)
            logits = segmenter.net(x)
            if vocabulary is not None:
                allowed = torch.from_numpy(vocabulary[np.asarray(data.scene[a:a + batch], np.int64)])
                logits = restrict_logits(logits, allowed)
            conf, best = logits.softmax(1).max(1)
            probs_max.append(conf.numpy())
            arg.append(best.numpy())
    conf, arg = np.concatenate(probs_max), np.concatenate(arg)
    label = np.asarray(data.label)
    arg = np.where(np.asarray(data.depth) > 0, arg, 0)
    person = class_names.index("person")
    unlabeled = class_names.index("unlabeled")
    objects = np.array([class_names.index(o) for o in object_classes])
    receptacles = np.array([class_names.index(r) for r in receptacle_classes], np.int64)
    no_person = ~(label == person).reshape(len(label), -1).any(1)
    rows = []
    for tau in thresholds:
        pred = np.where(conf >= tau, arg, unlabeled)
        person_px = (pred == person).reshape(len(pred), -1).sum(1)
        false_objects = 0
        for k in range(len(pred)):
            present = set(np.unique(label[k]).tolist())
            values, counts = np.unique(pred[k], return_counts=True)
            false_objects += sum(1 for v, c in zip(values, counts)
                                 if v in objects and v not in present and c >= OBJECT_BLOB_PX)
        rows.append({
            "min_confidence": tau,
            "person_recall": round(float(((pred == person) & (label == person)).sum() / max((label == person).sum(), 1)), 3),
            "false_person_views": round(float((person_px[no_person] >= PERSON_BLOB_PX).mean()) if no_person.any() else 0.0, 3),
            **_group_scores(pred, label, objects, "object"),
            "false_object_classes_per_view": round(false_objects / max(len(pred), 1), 3),
            **(_group_scores(pred, label, receptacles, "receptacle") if len(receptacles) else {}),
        })
    return rows


def choose(rows: list[dict]) -> float:
    """The lowest threshold meeting ``FALSE_PERSON_VIEWS_MAX`` (the highest swept if none does)."""
    ok = [r["min_confidence"] for r in rows if r["false_person_views"] < FALSE_PERSON_VIEWS_MAX]
    return min(ok) if ok else max(r["min_confidence"] for r in rows)
