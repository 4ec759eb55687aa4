"""The colour-only baseline: a per-pixel classifier that sees nothing but the pixel's RGB.

It quantises RGB to ``BINS`` levels per channel and predicts, per bin, the class most often seen
there in the training renders (the Bayes-optimal rule for that quantised colour, fitted by
counting); a bin never seen takes the most common class. If the colour gave the class away this
would segment well; the README records how far below the learned segmenter it lands.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

BINS = 32


def _bin(rgb: np.ndarray) -> np.ndarray:
    q = (np.asarray(rgb, np.int64) * BINS) // 256
    return (q[..., 0] * BINS + q[..., 1]) * BINS + q[..., 2]


@dataclass(frozen=True)
class ColorBaseline:
    """Attributes:
        table: (BINS ** 3,) int64 class id per colour bin."""

    table: np.ndarray

    def __call__(self, rgb: np.ndarray, depth: np.ndarray | None = None) -> np.ndarray:
        """(N, H, W) class ids of (N, H, W, 3) uint8 images; 0 where nothing was hit (no return)."""
        pred = self.table[_bin(rgb)]
        if depth is not None:
            pred = np.where(np.asarray(depth) > 0, pred, 0)
        return pred


def fit_color_baseline(rgb: np.ndarray, label: np.ndarray, num_classes: int) -> ColorBaseline:
    """Count (colour bin, class) over the labelled pixels (class > 0) of ``rgb`` (N, H, W, 3) uint8."""
    keep = np.asarray(label) > 0
    bins = _bin(rgb)[keep]
    cls = np.asarray(label, np.int64)[keep]
    counts = np.bincount(bins * num_classes + cls, minlength=BINS ** 3 * num_classes).reshape(BINS ** 3, num_classes)
    table = counts.argmax(1)
    table[counts.sum(1) == 0] = np.bincount(cls, minlength=num_classes).argmax()
    return ColorBaseline(table=table.astype(np.int64))
