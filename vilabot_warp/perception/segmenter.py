"""The segmenter protocol: rgb (N, H, W, 3) uint8 and depth (N, H, W) m -> class ids (N, H, W) int.

The ids index the ray caster's ``class_names`` (the catalogue's ``CLASS_NAMES`` for generated
homes). The env calls it once per step on the whole batch, so a model batches over the envs.
"""

from __future__ import annotations

from typing import Protocol

import numpy as np


class Segmenter(Protocol):
    def __call__(self, rgb: np.ndarray, depth: np.ndarray) -> np.ndarray:
        """(N, H, W) int class ids of the N images."""
        ...
