"""GazeAtObj's controller: find the goal object, walk within reach, put the centre pixel on it."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import torch

from vilabot_warp.conventions import CAMERA_HEIGHT_M, FORWARD_STEP_M, TURN_STEP_RAD
from vilabot_warp.sensors.camera import project_points
from vilabot_warp.sensors.types import CameraIntrinsics
from vilabot_warp.skills.classical import path_planning as pp
from vilabot_warp.skills.classical.nav import NAV_NAMES
from vilabot_warp.skills.classical.observation import ForwardMemory, Observation, nearest_blob
from vilabot_warp.skills.classical.protocol import env_id_array, require_actions, require_channels

#: The moves the view search tries, in this order (a forward step only while not blocked).
_VIEW_MOVES = ("turn_left", "turn_right", "tilt_up", "tilt_down")


@dataclass(frozen=True)
class GazeConfig:
    """Attributes:
    scan_tilts_rad: while the object is not in view, a full turn at each of these head tilts
        in turn (the last one kept), rad.
    scan_turns: turns at one scan tilt before the next (36 x 10 deg: a full turn).
    scan_tilt_tol_rad: a scan tilt this close to the wanted one counts as reached, rad.
    reach_m: walk until the object's centroid is this close horizontally, m.
    stop_m: the terminal action once the centre pixel is on the object within this, m (the
        success test allows 0.8 m to the object's centre); also the farthest a predicted pose
        of the view search may be from the centroid.
    face_tol_rad: walk (or look) once the centroid's bearing is this close to the camera
        heading, rad.
    look_tol_rad: once faced, tilt until the centroid's elevation is this close to the tilt, rad.
    blocked_move_m: a forward step that moved the base less than this was blocked by furniture:
        no more forward steps this episode, m.
    search_depth: the view search tries action sequences up to this long.
    cover_px: a re-projected point within this of the centre pixel's centre (in u and in v)
        covers it: the points sample the surface about a pixel apart, pixels.
    """

    scan_tilts_rad: tuple[float, ...] = (float(np.deg2rad(-30.0)), float(np.deg2rad(-45.0)),
                                         float(np.deg2rad(-15.0)))
    scan_turns: int = 36
    scan_tilt_tol_rad: float = 0.5 * TURN_STEP_RAD
    reach_m: float = 0.65
    stop_m: float = 0.72
    face_tol_rad: float = 0.6 * TURN_STEP_RAD
    look_tol_rad: float = 0.6 * TURN_STEP_RAD
    blocked_move_m: float = 0.05
    search_depth: int = 3
    cover_px: float = 1.0


class GazeController:
    """GazeAtObj: find the goal object, walk to within reach, then put the centre pixel on it.

    Search: at the stow tilt, turn in place; after a full turn with nothing seen, look lower,
    then higher. Once the object's pixels show, the unprojected points of its nearest blob stand
    for it: walk until their centroid is within ``reach_m`` (horizontally), then search the
    action sequences of up to three turns, tilts and forward steps whose predicted view (the
    points re-projected from the predicted pose) covers the centre pixel with the base still
    within ``stop_m``, and take the first action of the shortest. Take the terminal action once
    the centre pixel shows the object within ``stop_m``.
    """

    def __init__(self, num_envs: int, channels: tuple[str, ...], action_names: tuple[str, ...],
                 intrinsics: CameraIntrinsics, config: GazeConfig | None = None,
                 target_channel: str = "goal_object", terminal: str = "stop"):
        require_channels(type(self).__name__, (target_channel,), channels)
        need = (terminal, "move_forward", "turn_left", "turn_right", "tilt_up", "tilt_down")
        self.actions = require_actions(type(self).__name__, need, action_names)
        self.num_envs = num_envs
        self.channels = tuple(channels)
        self.target_channel = target_channel
        self.terminal = terminal
        self.intrinsics = intrinsics
        self.config = config or GazeConfig()
        self.unseen_turns = np.zeros(num_envs, np.int64)
        self.memory = ForwardMemory(num_envs, self.actions["move_forward"])
        self.blocked = np.zeros(num_envs, bool)

    def reset(self, env_ids) -> None:
        ids = env_id_array(env_ids)
        self.unseen_turns[ids] = 0
        self.memory.reset(ids)
        self.blocked[ids] = False

    def act(self, obs, active=None) -> torch.Tensor:
        """(N,) actions, decided for every env (``active`` is accepted and not needed: this is cheap)."""
        ob = Observation.from_obs(obs, self.channels, self.intrinsics)
        # A forward step that did not move: furniture in the way; no more forward steps.
        self.blocked |= self.memory.stalled(ob.xy, self.config.blocked_move_m)
        out = np.array([self._decide(e, ob) for e in range(ob.num_envs)], np.int64)
        self.memory.record(out, ob.xy)
        return torch.as_tensor(out, dtype=torch.long)

    def _decide(self, e: int, ob: Observation) -> int:
        A, cfg = self.actions, self.config
        h, w = ob.depth.shape[1:]
        tilt = float(ob.tilt[e])
        sel = ob.masks[self.target_channel][e] & ob.valid[e]
        if not sel.any():
            return self._scan(e, tilt)
        xy = ob.xy[e]
        # Several instances of the category may show: keep the one nearest the base (the
        # success test measures to the instance under the centre pixel).
        blob, pts = nearest_blob(sel, ob.points[e], xy)
        if len(pts) == 0:
            return A["turn_left"]
        cam_yaw = float(ob.yaw[e] + ob.pan[e])
        centre = pts.mean(axis=0)
        dist = float(np.linalg.norm(centre[:2] - xy))
        if blob[h // 2, w // 2] and dist <= cfg.stop_m:
            return A[self.terminal]
        bearing = float(np.arctan2(centre[1] - xy[1], centre[0] - xy[0]))
        if dist > cfg.reach_m and not self.blocked[e]:
            act = pp.turn_toward(cam_yaw, bearing, cfg.face_tol_rad)
            return A["move_forward"] if act == pp.STOP else A[NAV_NAMES[act]]
        first = self._search_view(pts, xy, cam_yaw, float(ob.yaw[e]), tilt, centre, not self.blocked[e])
        if first is not None:
            return A[first]
        # Nothing short puts the centre pixel on it: face it, and look at its height.
        act = pp.turn_toward(cam_yaw, bearing, cfg.face_tol_rad)
        if act != pp.STOP:
            return A[NAV_NAMES[act]]
        elevation = float(np.arctan2(centre[2] - CAMERA_HEIGHT_M, dist))
        if abs(elevation - tilt) > cfg.look_tol_rad:
            return A["tilt_up" if elevation > tilt else "tilt_down"]
        return A[self.terminal]

    def _scan(self, e: int, tilt: float) -> int:
        """Nothing in view: reach the current scan tilt, then turn (a full turn at each)."""
        tilts = self.config.scan_tilts_rad
        want = tilts[min(self.unseen_turns[e] // self.config.scan_turns, len(tilts) - 1)]
        if abs(tilt - want) > self.config.scan_tilt_tol_rad:
            return self.actions["tilt_up" if want > tilt else "tilt_down"]
        self.unseen_turns[e] += 1
        return self.actions["turn_left"]

    def _search_view(self, pts, xy, cam_yaw, base_yaw, tilt, centre, may_move) -> str | None:
        """The first action of the shortest sequence (<= ``search_depth``) predicted to cover the
        centre pixel with ``pts`` (P, 3), or None."""
        cfg = self.config
        moves = _VIEW_MOVES + (("move_forward",) if may_move else ())
        centre_uv = (self.intrinsics.width // 2 + 0.5, self.intrinsics.height // 2 + 0.5)
        frontier = [((), np.asarray(xy, np.float64), cam_yaw, base_yaw, tilt)]
        for _depth in range(cfg.search_depth):
            grown = []
            for seq, *pose in frontier:
                for m in moves:
                    q, c2, b2, t2 = _predict(m, *pose)
                    if np.linalg.norm(centre[:2] - q) > cfg.stop_m:
                        continue
                    uv = project_points(pts, np.array([q[0], q[1], CAMERA_HEIGHT_M]), c2, t2, self.intrinsics)
                    ok = np.isfinite(uv[:, 0])
                    du = np.abs(uv[ok, 0] - centre_uv[0])
                    dv = np.abs(uv[ok, 1] - centre_uv[1])
                    if np.any((du <= cfg.cover_px) & (dv <= cfg.cover_px)):
                        return (seq + (m,))[0]
                    grown.append((seq + (m,), q, c2, b2, t2))
            frontier = grown
        return None


def _predict(move: str, xy, cam_yaw, base_yaw, tilt):
    """The head camera's (xy, cam_yaw, base_yaw, tilt) after ``move``, by the paper's step sizes."""
    if move == "turn_left":
        return xy, cam_yaw + TURN_STEP_RAD, base_yaw + TURN_STEP_RAD, tilt
    if move == "turn_right":
        return xy, cam_yaw - TURN_STEP_RAD, base_yaw - TURN_STEP_RAD, tilt
    if move == "tilt_up":
        return xy, cam_yaw, base_yaw, tilt + TURN_STEP_RAD
    if move == "tilt_down":
        return xy, cam_yaw, base_yaw, tilt - TURN_STEP_RAD
    return xy + FORWARD_STEP_M * np.array([np.cos(base_yaw), np.sin(base_yaw)]), cam_yaw, base_yaw, tilt
