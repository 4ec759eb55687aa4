"""Frontier exploration: where the seen free space meets the unseen, and which frontier to visit.

Grids follow the semantic map's convention ((rows, cols), row follows +y, col +x).
"""

from __future__ import annotations

import numpy as np
from scipy import ndimage

from vilabot_warp.skills.classical.path_planning import dilate

_CROSS = ndimage.generate_binary_structure(2, 1)


def frontier_mask(explored: np.ndarray, obstacle: np.ndarray, min_size_cells: int = 3) -> np.ndarray:
    """(h, w) bool: explored, obstacle-free cells with an unexplored 4-neighbour.

    Frontier pieces (8-connected) smaller than ``min_size_cells`` are dropped: single holes between
    rays are not worth a trip.
    """
    explored = np.asarray(explored, dtype=bool)
    obstacle = np.asarray(obstacle, dtype=bool)
    free_seen = explored & ~obstacle
    frontier = free_seen & dilate(~explored, _CROSS)
    if min_size_cells > 1 and frontier.any():
        labels, n = ndimage.label(frontier, structure=np.ones((3, 3), bool))
        sizes = np.bincount(labels.reshape(-1), minlength=n + 1)
        keep = sizes >= min_size_cells
        keep[0] = False
        frontier = keep[labels]
    return frontier


def crop_box(masks: list[np.ndarray], points_rc: list[tuple[int, int]], margin: int, shape) -> tuple[slice, slice]:
    """The smallest box (plus ``margin``) holding every True cell of ``masks`` and every point."""
    rmin, cmin, rmax, cmax = shape[0], shape[1], -1, -1
    for m in masks:
        rows = np.flatnonzero(m.any(axis=1))
        cols = np.flatnonzero(m.any(axis=0))
        if rows.size:
            rmin, rmax = min(rmin, rows[0]), max(rmax, rows[-1])
            cmin, cmax = min(cmin, cols[0]), max(cmax, cols[-1])
    for r, c in points_rc:
        rmin, rmax = min(rmin, r), max(rmax, r)
        cmin, cmax = min(cmin, c), max(cmax, c)
    rmin, cmin = max(0, rmin - margin), max(0, cmin - margin)
    rmax, cmax = min(shape[0] - 1, rmax + margin), min(shape[1] - 1, cmax + margin)
    return slice(int(rmin), int(rmax) + 1), slice(int(cmin), int(cmax) + 1)
