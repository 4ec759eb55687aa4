"""2-D helpers on the floor plane: axis-aligned rectangles (xmin, ymin, xmax, ymax) in metres,
and yaws (rad) of furniture whose front is its local -y side.

Furniture yaws are multiples of 90 degrees, so a rotated footprint is still axis-aligned.
"""

from __future__ import annotations

import numpy as np


def overlap(a, b, gap: float = 0.0) -> bool:
    """Do rectangles ``a`` and ``b`` come closer than ``gap``?"""
    return a[0] < b[2] + gap and b[0] < a[2] + gap and a[1] < b[3] + gap and b[1] < a[3] + gap


def inside(a, b, tol: float = 1e-9) -> bool:
    """Is rectangle ``a`` within rectangle ``b``?"""
    return a[0] >= b[0] - tol and a[1] >= b[1] - tol and a[2] <= b[2] + tol and a[3] <= b[3] + tol


def point_in(x, y, rect) -> bool:
    return rect[0] <= x <= rect[2] and rect[1] <= y <= rect[3]


def rotate_xy(x, y, yaw):
    c, s = np.cos(yaw), np.sin(yaw)
    return c * x - s * y, s * x + c * y


def local_rect_to_world(lo, hi, x, y, yaw) -> tuple[float, float, float, float]:
    """World AABB of a local rectangle under a yaw that is a multiple of 90 degrees."""
    cx = np.array([lo[0], hi[0], hi[0], lo[0]])
    cy = np.array([lo[1], lo[1], hi[1], hi[1]])
    wx, wy = rotate_xy(cx, cy, yaw)
    return (float(np.round(wx.min() + x, 6)), float(np.round(wy.min() + y, 6)),
            float(np.round(wx.max() + x, 6)), float(np.round(wy.max() + y, 6)))


def rect_distance(px, py, rect):
    """Euclidean distance from points to an axis-aligned rectangle (0 inside)."""
    dx = np.maximum(np.maximum(rect[0] - px, 0.0), px - rect[2])
    dy = np.maximum(np.maximum(rect[1] - py, 0.0), py - rect[3])
    return np.hypot(dx, dy)


def yaw_facing(direction_xy) -> float:
    """Furniture yaw whose front (local -y) faces ``direction_xy``."""
    return float(np.arctan2(direction_xy[0], -direction_xy[1]))


def snap_yaw(yaw: float) -> float:
    """Round a yaw to the nearest multiple of 90 degrees in (-pi, pi]."""
    q = int(np.round(yaw / (np.pi / 2))) % 4
    return (0.0, np.pi / 2, np.pi, -np.pi / 2)[q]


def wrap_angle(a: float) -> float:
    """``a`` in [-pi, pi), rounded to 1e-6 rad."""
    return float(np.round((a + np.pi) % (2 * np.pi) - np.pi, 6))
