"""Frames, units, ids and seeding: fixed once, asserted at the USD boundary.

- World: Z-up, metres, right-handed. A Y-up stage converts as (x, y, z) -> (x, -z, y), then
  scales by its metersPerUnit.
- Yaw is about +Z, counter-clockwise from +X, radians in code (degrees only at the CLI).
  Pitch is positive looking up.
- Quaternions are xyzw (Warp's order); ``Gf.Quat*`` is real-first and is converted explicitly.
- Camera image: row 0 is the top, column 0 the left. Depth is z-depth along the optical axis,
  metres, float32. No return (miss, or beyond max range) reads depth 0 and class 0 (``none``).
- Class id 0 is ``none`` (no return), 1 is ``unlabeled`` (geometry with no label). Instance id 0
  means "no instance" (no return, or unlabeled geometry).
- Every random choice comes from a ``numpy.random.Generator`` seeded from (scene, episode).
"""

from __future__ import annotations

import hashlib
import math

import numpy as np

NONE_CLASS_ID = 0
UNLABELED_CLASS_ID = 1
NONE_CLASS = "none"
UNLABELED_CLASS = "unlabeled"
NO_INSTANCE_ID = 0

#: Free-space grid cell size, metres.
GRID_CELL_M = 0.05

#: Paper-fixed navigation step sizes.
FORWARD_STEP_M = 0.25
TURN_STEP_RAD = float(np.deg2rad(10.0))
MAX_EPISODE_STEPS = 2050

#: HomeRobot's Stretch head camera, at the policy resolution the paper uses.
CAMERA_HEIGHT_M = 1.31
CAMERA_HFOV_DEG = 42.0
POLICY_IMAGE_WIDTH = 160
POLICY_IMAGE_HEIGHT = 120


def y_up_to_z_up(points: np.ndarray) -> np.ndarray:
    """Convert (N, 3) points from a Y-up frame to Z-up: (x, y, z) -> (x, -z, y)."""
    points = np.asarray(points)
    return np.stack([points[..., 0], -points[..., 2], points[..., 1]], axis=-1)


def quat_wxyz_to_xyzw(q_wxyz) -> np.ndarray:
    """Real-first quaternion (Gf.Quat order) to Warp's xyzw order."""
    w, x, y, z = (float(v) for v in q_wxyz)
    return np.array([x, y, z, w], dtype=np.float64)


def seed_for(*keys: object) -> int:
    """A stable 64-bit seed from any keys (scene name, episode index, ...).

    Python's ``hash`` is salted per process; this is not, so the same keys give the same seed
    on any worker and any run.
    """
    text = "\x1f".join(str(k) for k in keys).encode()
    return int.from_bytes(hashlib.blake2b(text, digest_size=8).digest(), "little")


def rng_for(*keys: object) -> np.random.Generator:
    """The ``numpy.random.Generator`` for (scene, episode, ...)."""
    return np.random.default_rng(seed_for(*keys))


def wrap_angle(a):
    """Angle(s) wrapped into [-pi, pi), rad: a torch tensor stays a tensor, anything else becomes numpy.

    The one definition for the whole kit (torch for the batched env, numpy for the controllers);
    duck-typed so this leaf module does not import torch.
    """
    if hasattr(a, "remainder"):  # a torch tensor
        return (a + math.pi).remainder(2.0 * math.pi) - math.pi
    return (np.asarray(a) + np.pi) % (2.0 * np.pi) - np.pi


def band_side(value: float, band: float) -> float:
    """0.0 where ``value`` lies within ``band`` of 0, else its sign (+1.0 or -1.0): the
    walk-or-turn (face-or-turn, tilt-or-not) test the learned skills' memory and teachers make
    of an angle, in whatever unit both are given."""
    return 0.0 if abs(value) <= band else float(np.sign(value))

