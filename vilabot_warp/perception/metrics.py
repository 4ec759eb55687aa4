"""Segmentation scores: confusion matrix, per-class IoU, mIoU over the classes present, goal recall."""

from __future__ import annotations

import numpy as np


def confusion(label: np.ndarray, pred: np.ndarray, num_classes: int) -> np.ndarray:
    """(C, C) int64 counts, row = true class, column = predicted; class 0 (no return) left out."""
    t = np.asarray(label, np.int64).ravel()
    p = np.asarray(pred, np.int64).ravel()
    keep = t > 0
    return np.bincount(t[keep] * num_classes + np.clip(p[keep], 0, num_classes - 1),
                       minlength=num_classes * num_classes).reshape(num_classes, num_classes)


def scores(conf: np.ndarray, class_names: tuple[str, ...], goal_classes: tuple[str, ...]) -> dict:
    """``miou`` (mean IoU over the classes with a true pixel), ``per_class_iou`` (name -> IoU, those
    classes only), ``goal_object_recall`` (pixels of the goal classes predicted as their own class,
    over all their pixels), ``pixel_accuracy``, and where the goal classes' pixels go:
    ``goal_pixels_to`` (shares labelled as their own class, as another goal class, as any other
    class) and ``goal_confusions`` (per goal class present, its three commonest wrong labels and
    their shares of its pixels: which classes a FindObj with pred mistakes it for)."""
    tp = np.diag(conf).astype(np.float64)
    true = conf.sum(1).astype(np.float64)
    predicted = conf.sum(0).astype(np.float64)
    present = np.nonzero(true > 0)[0]
    iou = tp[present] / (true[present] + predicted[present] - tp[present])
    goal = [class_names.index(c) for c in goal_classes if c in class_names]
    goal_true = true[goal].sum()
    return {
        "miou": round(float(iou.mean()), 4) if len(iou) else 0.0,
        "per_class_iou": {class_names[c]: round(float(v), 4) for c, v in zip(present, iou)},
        "goal_object_recall": round(float(tp[goal].sum() / goal_true), 4) if goal_true else 0.0,
        "pixel_accuracy": round(float(tp.sum() / max(true.sum(), 1.0)), 4),
        **_goal_confusions(conf, class_names, goal),
    }


def _goal_confusions(conf: np.ndarray, class_names: tuple[str, ...], goal: list[int]) -> dict:
    rows = conf[goal].astype(np.float64)
    total = float(rows.sum())
    own = float(np.trace(conf[np.ix_(goal, goal)]))
    other_goal = float(rows[:, goal].sum()) - own
    confusions = {}
    for c, row in zip(goal, rows):
        if row.sum() == 0:
            continue
        wrong = [(int(k), row[k]) for k in np.argsort(-row, kind="stable") if k != c and row[k] > 0][:3]
        confusions[class_names[c]] = [[class_names[k], round(float(v / row.sum()), 3)] for k, v in wrong]
    return {
        "goal_pixels_to": {"own_class": round(own / total, 4) if total else 0.0,
                           "another_goal_class": round(other_goal / total, 4) if total else 0.0,
                           "other_classes": round(1.0 - (own + other_goal) / total, 4) if total else 0.0},
        "goal_confusions": confusions,
    }
