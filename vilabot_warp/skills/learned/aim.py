"""GazeAtObj's part of the learned memory: where the goal object is in view and what aiming would hit.

The success test wants the centre pixel on the object with the base within 0.8 m of it, and
the robot turns and tilts only in 10-degree steps: a small object falls between the lattice
of directions the centre ray can take more often than not, and from a 80 x 60 pooled image a
student cannot tell whether the centre pixel (a 160 x 120 image's) is on it. So the memory
hands over, per env and step (``AimMemory.observe``; ``MemoryConfig.aim_summary``):

- whether the goal object is in view, whether the centre pixel is on it;
- where it is: the centre of its nearest blob's points (the middle of their extent, as the
  classical GazeAtObj estimates it), remembered for ``aim_memory_steps`` after it left the view,
  as distance, bearing from the camera heading (turns) and elevation from the tilt (tilt steps);
- the cheapest lattice direction (k turns, j tilts, |k| + |j| least, within ``aim_turns`` and
  ``aim_tilts``) whose centre ray meets the object in this image with that blob's centre within
  ``aim_stop_m``: for a turn or a tilt the camera only rotates about its own centre, so the
  pixel the new centre ray passes through now is what the centre pixel will show (``lattice_hit``);
- the nearest goal pixel's offset from the centre (turns, tilt steps);
- with ``aim_sidestep_m`` > 0, a side step under way: a forward step that stalled with the
  object's remembered centre within ``aim_sidestep_m`` (the furniture under it in the way, the
  lattice missing it from here) starts one, on the side the object is on; the robot turns until
  the object is abeam (``SIDESTEP_TURNS``) and steps forward, which moves the eye sideways to
  where the lattice of directions falls differently on the object (the classical GazeAtObj plans
  such legs, ``plan_view``); its forward step, once it moves, ends it. Back in the aim
  teacher's nudge state (the nearest pixel within half a step, still missed, no lattice
  direction hitting), another side step the same way round, so the robot circles the object,
  up to ``aim_sidestep_max``; a side step that stalls at every angle, or that many, are given up
  until another forward step moves;
- and, decided, the tests the aim teacher (``aim_teacher.py``) makes of those figures (stop,
  near, the bearing's and the offsets' sides, the scan tilt's side, room to step closer, give up):
  a student given only the figures draws its own boundaries near the thresholds
  (``MemoryConfig.decision_flags``).

The scan (nothing in view or remembered): a full turn at each of ``aim_scan_tilts_rad`` in turn,
the classical GazeAtObj's; the memory counts the scan states it saw (not remembered, at the scan
tilt), so the wanted tilt is a function of the observations alone.
"""

from __future__ import annotations

import numpy as np
from scipy import ndimage

from vilabot_warp.conventions import CAMERA_HEIGHT_M, TURN_STEP_RAD, band_side, wrap_angle
from vilabot_warp.robot.arm import HEAD_TILT_MAX, HEAD_TILT_MIN
from vilabot_warp.sensors.camera import camera_axes_w, focal_px, project_points
from vilabot_warp.sensors.types import CameraIntrinsics
from vilabot_warp.skills.classical.gaze import centre_estimate as centre_of  # the classical GazeAtObj's estimate

#: ``AimMemory.features`` columns; SIDESTEP and SIDESTEP_TURN only with ``aim_sidestep_m`` > 0.
(SEEN, ON_CENTRE, REMEMBERED, DISTANCE, BEARING, ELEVATION, HIT, HIT_K, HIT_J, OFFSET_U, OFFSET_V,
 STOP, NEAR, BEARING_SIDE, OFFSET_U_SIDE, OFFSET_V_SIDE, SCAN_TILT_SIDE, ROOM, GIVE_UP,
 SIDESTEP, SIDESTEP_TURN) = range(21)
AIM_WIDTH = 19
SIDESTEP_WIDTH = 21
#: A side step turns until the object is this many turns off the camera heading (90 degrees),
#: then this much farther after each further stalled step, and is given up past the last.
SIDESTEP_TURNS = (9, 12, 15)


def lattice_hit(mask: np.ndarray, points: np.ndarray, xy, cam_yaw: float, tilt: float,
                intrinsics: CameraIntrinsics, turns: int, tilts: int, stop_m: float, labels=None):
    """The cheapest (k, j) (|k| + |j| least, turns first among ties) of the 10-degree lattice
    within ``turns`` and ``tilts`` whose centre-pixel ray passes, in this image, through a pixel of
    ``mask`` (H, W) bool whose blob's centre lies within ``stop_m`` of ``xy`` (2,); None if none.

    ``points`` (H, W, 3) are the pixels' points (NaN: no return). A turn or a tilt rotates the
    camera about its own centre, so the ray is the same one, seen from the same eye, and the
    pixel it crosses now shows what the centre pixel will. Tilts past the head's range do not count.
    ``labels``: ``ndimage.label(mask)[0]`` where the caller has it (computed here otherwise).
    """
    h, w = mask.shape
    f = focal_px(intrinsics)
    eye = np.array([xy[0], xy[1], CAMERA_HEIGHT_M])
    ks, js = np.meshgrid(np.arange(-turns, turns + 1), np.arange(-tilts, tilts + 1), indexing="ij")
    ks, js = ks.ravel(), js.ravel()
    pitch = tilt + js * TURN_STEP_RAD
    reachable = (pitch <= HEAD_TILT_MAX + 1e-6) & (pitch >= HEAD_TILT_MIN - 1e-6)
    fw, left, up = camera_axes_w(cam_yaw + ks * TURN_STEP_RAD, pitch)
    # The centre pixel's own ray: pixel (h // 2, w // 2) spans [w // 2, w // 2 + 1), so its centre
    # lies half a pixel right of and below the optical axis (at w / 2, h / 2) for even sizes.
    ray = fw - ((w // 2 + 0.5 - 0.5 * w) / f) * left - ((h // 2 + 0.5 - 0.5 * h) / f) * up
    uv = project_points(eye + ray, eye, cam_yaw, tilt, intrinsics)
    for i in np.argsort(np.abs(ks) + np.abs(js), kind="stable"):
        if not reachable[i] or not np.isfinite(uv[i, 0]):
            continue
        u, v = int(np.floor(uv[i, 0])), int(np.floor(uv[i, 1]))
        if not (0 <= u < w and 0 <= v < h and mask[v, u]):
            continue
        if labels is None:
            labels, _ = ndimage.label(mask)
        pts = points[labels == labels[v, u]]
        pts = pts[np.isfinite(pts[:, 0])]
        if len(pts) and np.linalg.norm(centre_of(pts)[:2] - np.asarray(xy)) <= stop_m:
            return int(ks[i]), int(js[i])
    return None


class AimMemory:
    """Per env: the goal object's remembered centre and the scan count; ``observe`` fills
    ``features`` (N, AIM_WIDTH) float32 (see the module docstring and the column names)."""

    def __init__(self, num_envs: int, intrinsics: CameraIntrinsics, config):
        self.num_envs, self.intrinsics, self.config = num_envs, intrinsics, config
        self.f = focal_px(intrinsics)
        self.width = SIDESTEP_WIDTH if config.aim_sidestep_m > 0 else AIM_WIDTH
        self.centre = np.zeros((num_envs, 3))
        self.seen_at = np.full(num_envs, -10 ** 6, np.int64)
        self.scan_steps = np.zeros(num_envs, np.int64)
        #: Per env: the side step under way (+1: the object on the left, -1: right, 0: none), how
        #: many of its forward steps stalled, and whether side steps are off until a step moves.
        self.side = np.zeros(num_envs, np.int64)
        self.side_stalls = np.zeros(num_envs, np.int64)
        self.side_off = np.zeros(num_envs, bool)
        #: Per env: the side of the last side step done (0: none since a forward step moved) and
        #: how many were done since.
        self.aside = np.zeros(num_envs, np.int64)
        self.side_count = np.zeros(num_envs, np.int64)
        self.features = np.zeros((num_envs, self.width), np.float32)

    def reset(self, ids: np.ndarray) -> None:
        self.seen_at[ids] = -10 ** 6
        self.scan_steps[ids] = 0
        self.side[ids] = 0
        self.side_stalls[ids] = 0
        self.side_off[ids] = False
        self.aside[ids] = 0
        self.side_count[ids] = 0
        self.features[ids] = 0.0

    def observe(self, mask: np.ndarray, points: np.ndarray, xy, cam_yaw, tilt, steps,
                stalled=None, moved=None) -> np.ndarray:
        """``mask`` (N, H, W) bool the goal channel's pixels with a depth return, ``points``
        (N, H, W, 3) their points, ``xy`` (N, 2), ``cam_yaw`` and ``tilt`` (N,) rad, ``steps`` (N,)
        steps so far; ``stalled`` and ``moved`` (N,) bool: the last action was a forward step that
        stalled, or one that moved (needed with ``aim_sidestep_m`` > 0): the features of this step
        (also kept in ``features``)."""
        cfg = self.config
        step = TURN_STEP_RAD
        h, w = mask.shape[1:]
        out = np.zeros((self.num_envs, self.width), np.float32)
        stalled = np.zeros(self.num_envs, bool) if stalled is None else np.asarray(stalled, bool)
        moved = np.zeros(self.num_envs, bool) if moved is None else np.asarray(moved, bool)
        for e in range(self.num_envs):
            sel = mask[e]
            row = out[e]
            if sel.any():
                rows, cols = np.nonzero(sel)
                du = (cols + 0.5) - (w // 2 + 0.5)
                dv = (rows + 0.5) - (h // 2 + 0.5)
                k = int(np.argmin(du ** 2 + dv ** 2))
                labels, _ = ndimage.label(sel)
                pts = points[e][labels == labels[rows[k], cols[k]]]
                pts = pts[np.isfinite(pts[:, 0])]
                if len(pts):
                    self.centre[e] = centre_of(pts)
                    self.seen_at[e] = steps[e]
                row[SEEN] = 1.0
                row[ON_CENTRE] = float(sel[h // 2, w // 2])
                row[OFFSET_U] = -np.arctan(du[k] / self.f) / step  # + : left of the centre pixel
                row[OFFSET_V] = -np.arctan(dv[k] / self.f) / step  # + : above it
                hit = lattice_hit(sel, points[e], xy[e], cam_yaw[e], tilt[e], self.intrinsics,
                                  cfg.aim_turns, cfg.aim_tilts, cfg.aim_stop_m, labels)
                if hit is not None:
                    row[HIT], row[HIT_K], row[HIT_J] = 1.0, hit[0], hit[1]
            remembered = steps[e] - self.seen_at[e] <= cfg.aim_memory_steps
            row[GIVE_UP] = float(steps[e] >= cfg.aim_give_up_steps)
            if not remembered:
                tilts = cfg.aim_scan_tilts_rad
                want = tilts[min(self.scan_steps[e] // cfg.aim_scan_turns, len(tilts) - 1)]
                row[SCAN_TILT_SIDE] = band_side((want - tilt[e]) / step, 0.5)
                if row[SCAN_TILT_SIDE] == 0.0:
                    self.scan_steps[e] += 1  # a scan state at the scan tilt: the rule turns here
                continue
            c = self.centre[e]
            d = float(np.linalg.norm(c[:2] - xy[e]))
            bearing = float(wrap_angle(np.arctan2(c[1] - xy[e, 1], c[0] - xy[e, 0]) - cam_yaw[e])) / step
            elevation = (float(np.arctan2(c[2] - CAMERA_HEIGHT_M, d)) - tilt[e]) / step
            row[REMEMBERED] = 1.0
            row[DISTANCE] = min(d, 3.0)
            row[BEARING] = np.clip(bearing, -3.0, 3.0)
            row[ELEVATION] = np.clip(elevation, -3.0, 3.0)
            row[STOP] = float(row[ON_CENTRE] > 0 and d <= cfg.aim_stop_m)
            row[NEAR] = float(d <= cfg.aim_stop_m)
            row[BEARING_SIDE] = band_side(bearing, cfg.walk_band_rad / step)
            row[ROOM] = float(d > cfg.aim_nudge_min_m)
            if row[SEEN]:
                row[OFFSET_U_SIDE] = band_side(row[OFFSET_U], 0.5)
                up = row[OFFSET_V] > 0
                room_to_tilt = (tilt[e] + step <= HEAD_TILT_MAX + 1e-6) if up else (tilt[e] - step >= HEAD_TILT_MIN - 1e-6)
                row[OFFSET_V_SIDE] = band_side(row[OFFSET_V], 0.5) if room_to_tilt else 0.0
            if self.width == SIDESTEP_WIDTH:
                # Moved on only while the object is remembered: a side step under way when it is
                # forgotten (the scan takes over) resumes if it is seen again.
                raw = float(wrap_angle(np.arctan2(c[1] - xy[e, 1], c[0] - xy[e, 0]) - cam_yaw[e])) / step
                self._side_step(e, row, raw, d, bool(stalled[e]), bool(moved[e]))
        self.features = out
        return out

    def _side_step(self, e: int, row: np.ndarray, bearing: float, d: float, stalled: bool, moved: bool) -> None:
        """Move env ``e``'s side step on (see the module docstring; ``bearing``: the object's
        centre off the camera heading, turns, unclipped) and fill its two columns."""
        cfg = self.config
        if moved and self.side[e] != 0:  # a side step done: the next one, if needed, the same way round
            self.aside[e], self.side[e] = self.side[e], 0
            self.side_count[e] += 1
            if self.side_count[e] >= cfg.aim_sidestep_max:
                self.side_off[e], self.aside[e] = True, 0
        elif moved:  # any other forward step that moved
            self.aside[e], self.side_off[e], self.side_count[e] = 0, False, 0
        elif stalled and self.side[e] != 0:
            self.side_stalls[e] += 1
            if self.side_stalls[e] >= len(SIDESTEP_TURNS):
                self.side[e], self.aside[e], self.side_off[e] = 0, 0, True
        if self.side[e] == 0 and not self.side_off[e] and d <= cfg.aim_sidestep_m:
            # In the teacher's nudge state (the nearest pixel within half a lattice step, the
            # centre pixel off it, no lattice direction hits): after a side step, another.
            nudge = (row[SEEN] and not row[ON_CENTRE] and not row[HIT] and row[OFFSET_U_SIDE] == 0
                     and row[OFFSET_V_SIDE] == 0)
            if stalled or (nudge and self.aside[e] != 0):
                self.side[e] = self.aside[e] if self.aside[e] != 0 else (1 if bearing >= 0 else -1)
                self.side_stalls[e] = 0
        if self.side[e] == 0:
            return
        want = self.side[e] * SIDESTEP_TURNS[self.side_stalls[e]]
        row[SIDESTEP] = float(self.side[e])
        # A left turn moves the object's bearing right (smaller): turn left while it is beyond the wanted one.
        row[SIDESTEP_TURN] = band_side(bearing - want, 0.5)
