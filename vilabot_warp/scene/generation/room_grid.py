"""A room-local footprint grid that checks each placement as it is made (furniture, people).

Footprint rectangles are rasterised on 5 cm cells; a placement is kept when every doorway of the
room stays in one free component for the robot, every receptacle keeps standing room
(``HomeConfig.viewpoint_distance_m`` from it) in that component, and every person has a free
cell within reach. This is the cheap, per-room version of the whole-home check that
``reachability`` makes on the finished triangles.
"""

from __future__ import annotations

import numpy as np
from scipy import ndimage

from vilabot_warp.conventions import GRID_CELL_M
from vilabot_warp.scene.generation.layout import Door, HomeConfig, Room
from vilabot_warp.scene.generation.rects import rect_distance

#: The grid reaches this far (m) past the room's walls, so doorway keypoints fall inside it.
_PAD_M = 0.5
#: A doorway's keypoint lies this far (m) inside the room from the door's centre.
_DOOR_KEYPOINT_M = 0.45


class RoomGrid:
    """The room's walls (doorways open) on ``GRID_CELL_M`` cells; ``ok`` adds footprints."""

    def __init__(self, room: Room, doors: list[Door], config: HomeConfig):
        self.config = config
        c = GRID_CELL_M
        pad = _PAD_M
        self.c = c
        self.origin = np.array(room.lo) - pad
        size = np.array(room.hi) - np.array(room.lo) + 2 * pad
        self.w, self.h = int(np.ceil(size[0] / c)), int(np.ceil(size[1] / c))
        xs = self.origin[0] + (np.arange(self.w) + 0.5) * c
        ys = self.origin[1] + (np.arange(self.h) + 0.5) * c
        self.px, self.py = np.meshgrid(xs, ys)  # (h, w) cell centres
        ilo, ihi = room.interior()
        base = np.ones((self.h, self.w), bool)
        self._fill(base, (ilo[0], ilo[1], ihi[0], ihi[1]), False, inner=True)
        self.keypoints = []
        for d in doors:
            hw = d.width / 2
            cx, cy = d.center
            if d.horizontal:
                self._fill(base, (cx - hw, cy - pad, cx + hw, cy + pad), False, inner=True)
                inward = 1.0 if cy < (room.lo[1] + room.hi[1]) / 2 else -1.0
                self.keypoints.append((cx, cy + inward * _DOOR_KEYPOINT_M))
            else:
                self._fill(base, (cx - pad, cy - hw, cx + pad, cy + hw), False, inner=True)
                inward = 1.0 if cx < (room.lo[0] + room.hi[0]) / 2 else -1.0
                self.keypoints.append((cx + inward * _DOOR_KEYPOINT_M, cy))
        self.base = base

    def _cells(self, rect, inner: bool):
        """Row/col slices of cells overlapping ``rect`` (or, with ``inner``, lying inside it)."""
        c, o = self.c, self.origin
        if inner:
            c0 = int(np.ceil((rect[0] - o[0]) / c - 1e-9))
            c1 = int(np.floor((rect[2] - o[0]) / c + 1e-9))
            r0 = int(np.ceil((rect[1] - o[1]) / c - 1e-9))
            r1 = int(np.floor((rect[3] - o[1]) / c + 1e-9))
        else:
            c0 = int(np.floor((rect[0] - o[0]) / c))
            c1 = int(np.ceil((rect[2] - o[0]) / c))
            r0 = int(np.floor((rect[1] - o[1]) / c))
            r1 = int(np.ceil((rect[3] - o[1]) / c))
        return slice(max(r0, 0), max(min(r1, self.h), 0)), slice(max(c0, 0), max(min(c1, self.w), 0))

    def _fill(self, grid, rect, value, inner=False):
        rs, cs = self._cells(rect, inner)
        grid[rs, cs] = value

    def ok(self, obstacles, receptacles, people) -> bool:
        """Are doorways, receptacles (rects) and people (points) all served by one component?"""
        blocked = self.base.copy()
        for rect in obstacles:
            self._fill(blocked, rect, True)
        cfg = self.config
        clearance = ndimage.distance_transform_edt(~blocked) * self.c
        free = clearance >= cfg.robot_radius_m + 0.5 * self.c
        labels, _ = ndimage.label(free, structure=np.ones((3, 3), bool))
        ids = set()
        for kx, ky in self.keypoints:
            col = int((kx - self.origin[0]) / self.c)
            row = int((ky - self.origin[1]) / self.c)
            if not (0 <= row < self.h and 0 <= col < self.w) or labels[row, col] == 0:
                return False
            ids.add(int(labels[row, col]))
        if len(ids) != 1:
            return False
        main = labels == ids.pop()
        lo, hi = cfg.viewpoint_distance_m
        for rect in receptacles:
            d = rect_distance(self.px, self.py, rect)
            if not np.any(main & (d >= lo) & (d <= hi)):
                return False
        for x, y in people:
            d = np.hypot(self.px - x, self.py - y)
            if not np.any(main & (d <= cfg.person_reach_m)):
                return False
        return True

