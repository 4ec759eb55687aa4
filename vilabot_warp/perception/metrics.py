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
    over all their pixels) and ``pixel_accuracy``."""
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
    }
