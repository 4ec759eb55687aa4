"""GazeAtObj's controller: find the goal object, walk within reach, put the centre pixel on it.

The success test wants the centre pixel on the object with the base within 0.8 m of its centre,
and the robot has only 10-degree turns and tilts and 0.25 m steps, no head pan: from one spot the
centre ray sweeps a 10-degree lattice of directions, which a small object (4-5 degrees wide at
0.7 m) falls between more often than not. So the controller plans over places too: it predicts,
from the object's seen points, which pose of the lattice reachable with up to two legs (turns,
then one forward step, twice) puts the centre pixel on the object within reach, and walks the
cheapest one. ``plan_view`` is that search, a module-level function of arrays.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import torch

from vilabot_warp.conventions import CAMERA_HEIGHT_M, FORWARD_STEP_M, TURN_STEP_RAD, wrap_angle
from vilabot_warp.robot.arm import HEAD_TILT_MAX, HEAD_TILT_MIN
from vilabot_warp.sensors.camera import camera_axes_w, focal_px
from vilabot_warp.sensors.types import CameraIntrinsics
from vilabot_warp.skills.classical import path_planning as pp
from vilabot_warp.skills.classical.observation import ForwardMemory, Observation, blobs, unique_rows
from vilabot_warp.skills.classical.protocol import (
    action_array,
    env_id_array,
    require_actions,
    require_channels,
)

#: The local map the walk around furniture plans on: cell size, m, and half its width, cells.
_MAP_CELL_M = 0.05
_MAP_HALF = 70


@dataclass(frozen=True)
class GazeConfig:
    """Attributes:
    scan_tilts_rad: while the object is not in view (and not remembered), a full turn at each of
        these head tilts in turn (the last one kept), rad. -60 deg sees a low table next to the
        base, which -30 and -45 miss.
    scan_turns: turns at one scan tilt before the next (36 x 10 deg: a full turn).
    scan_tilt_tol_rad: a scan tilt this close to the wanted one counts as reached, rad.
    approach_m: farther than this (horizontally, from the estimated centre) walk straight at the
        object; nearer, plan the final pose, m.
    stop_m: the terminal action once the centre pixel is on the object and its estimated centre
        is within this (the success test allows 0.8 m to the object's centre); also the farthest
        a planned pose may be from that estimate, m.
    face_tol_rad: walk (or look) once the centroid's bearing is this close to the camera
        heading, rad.
    look_tol_rad: the fallback's tilt tolerance, rad.
    blocked_move_m: a forward step that moved the base less than this was blocked, m; that step
        (from there, on that heading) is not planned again.
    leg1_turns, leg2_turns: the planned legs turn at most this many 10-degree steps before their
        forward step.
    hit_px: a planned pose covers the centre pixel when a seen point of the object projects
        this close to the centre pixel's centre (in u and in v), pixels.
    max_points: the object's points are thinned to at most this many for the search.
    clearance_m: a planned leg passes no seen obstacle point (0.05 to 1.8 m high) closer than
        this to the base centre, m (base radius 0.17 m plus a margin).
    memory_steps: plan from the remembered points for this many steps after the object went out
        of view (a turn or a tilt of the plan can lose it), steps.
    ring_m: with no short plan, walk to a free spot this far from the object's centre, m.
    give_up_steps: take the terminal action after this many steps (a hopeless episode ends
        instead of running to the time-out).
    """

    scan_tilts_rad: tuple[float, ...] = (float(np.deg2rad(-30.0)), float(np.deg2rad(-60.0)),
                                         float(np.deg2rad(-45.0)), float(np.deg2rad(-15.0)))
    scan_turns: int = 36
    scan_tilt_tol_rad: float = 0.5 * TURN_STEP_RAD
    approach_m: float = 1.2
    stop_m: float = 0.72
    face_tol_rad: float = 0.6 * TURN_STEP_RAD
    look_tol_rad: float = 0.6 * TURN_STEP_RAD
    blocked_move_m: float = 0.05
    leg1_turns: int = 12
    leg2_turns: int = 9
    hit_px: float = 0.75
    max_points: int = 400
    clearance_m: float = 0.22
    memory_steps: int = 150
    give_up_steps: int = 200
    ring_m: tuple[float, float] = (0.35, 0.62)


class GazeController:
    """GazeAtObj: find the goal object, walk to within reach, then put the centre pixel on it.

    Search: at the stow tilt, turn in place; after a full turn with nothing seen, look lower,
    then higher. Once the object's pixels show, the unprojected points of its nearest blob stand
    for it (merged with those seen before, in the episode-start frame, and remembered while a
    planned turn or tilt loses it from view); its centre is estimated as the middle of the
    points' extent (the seen surface's mean lies on the near side). Farther than ``approach_m``:
    walk at it. Nearer: ``plan_view`` picks the cheapest pose within ``stop_m`` that puts the
    centre pixel on it; take that plan's first action. Take the terminal action once the centre
    pixel shows the object within ``stop_m``.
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
        self.steps = np.zeros(num_envs, np.int64)
        self.last_yaw = np.zeros(num_envs)
        #: Per env: the object's points (P, 3) start frame, the step they were last seen, the
        #: forward steps that stalled (K, 3: x, y, heading) and the seen obstacle points (O, 2).
        self.points: list[np.ndarray] = [np.zeros((0, 3))] * num_envs
        self.seen_at = np.full(num_envs, -10**6, np.int64)
        self.banned: list[np.ndarray] = [np.zeros((0, 3))] * num_envs
        self.obstacles: list[np.ndarray] = [np.zeros((0, 2))] * num_envs
        #: Per env: the actions still to take of the current plan, whether a view plan is under
        #: way, the view plans' end poses that missed (T, 4: x, y, yaw, tilt), and the
        #: instances given up on (D, 2: their estimated centres) and when.
        self.queue: list[list[str]] = [[] for _ in range(num_envs)]
        self.planned = np.zeros(num_envs, bool)
        self.tried: list[np.ndarray] = [np.zeros((0, 4))] * num_envs
        self.dropped: list[np.ndarray] = [np.zeros((0, 2))] * num_envs
        self.dropped_at = np.full(num_envs, -10, np.int64)
        #: Per env: why the last terminal action was taken (for traces; "" while none was).
        self.stop_reason = [""] * num_envs

    def reset(self, env_ids) -> None:
        ids = env_id_array(env_ids)
        self.unseen_turns[ids] = 0
        self.memory.reset(ids)
        self.steps[ids] = 0
        self.seen_at[ids] = -10**6
        for e in ids.tolist():
            self.points[e] = np.zeros((0, 3))
            self.banned[e] = np.zeros((0, 3))
            self.obstacles[e] = np.zeros((0, 2))
            self.queue[e] = []
            self.tried[e] = np.zeros((0, 4))
            self.dropped[e] = np.zeros((0, 2))
        self.planned[ids] = False
        self.dropped_at[ids] = -10

    def act(self, obs, active=None) -> torch.Tensor:
        """(N,) actions; ``active`` (N,) bool: only those envs are decided (the rest turn left)."""
        ob = Observation.from_obs(obs, self.channels, self.intrinsics)
        stalled = self.memory.stalled(ob.xy, self.config.blocked_move_m)
        out = np.full(ob.num_envs, self.actions["turn_left"], np.int64)
        todo = range(ob.num_envs) if active is None else np.flatnonzero(np.asarray(active))
        for e in todo:
            if stalled[e]:  # that step from there is blocked: never plan it again
                row = np.array([[*self.memory.last_xy[e], self.last_yaw[e]]])
                self.banned[e] = np.concatenate([self.banned[e], row])
                self.queue[e], self.planned[e] = [], False
            out[e] = self._decide(int(e), ob)
        self.steps += 1
        self.memory.record(out, ob.xy)
        self.last_yaw[:] = ob.yaw
        return torch.as_tensor(out, dtype=torch.long)

    def taken(self, actions) -> None:
        """The actions (N,) the env executed after the last ``act`` (see ``Controller``): where they
        differ from this controller's, its plan under way no longer starts from where the robot
        is, so it is dropped (planned afresh at the next step)."""
        a = action_array(actions)
        for e in np.flatnonzero(a != self.memory.last_action):
            self.queue[int(e)], self.planned[e] = [], False
        self.memory.last_action[:] = a

    def _decide(self, e: int, ob: Observation) -> int:
        A, cfg = self.actions, self.config
        h, w = ob.depth.shape[1:]
        tilt = float(ob.tilt[e])
        xy = ob.xy[e]
        if self.steps[e] >= cfg.give_up_steps:
            self.stop_reason[e] = "gave up"
            return A[self.terminal]
        self._note_obstacles(e, ob)
        sel = ob.masks[self.target_channel][e] & ob.valid[e]
        at_centre = False
        if sel.any():
            blob, pts = self._target_blob(e, sel, ob.points[e], xy)
            if len(pts):
                self._remember(e, pts)
            # The success test measures to the instance under the centre pixel: whichever
            # blob covers it, stop if that one's centre is within reach.
            if sel[h // 2, w // 2]:
                at_centre = bool(len(pts)) and bool(blob[h // 2, w // 2])
                if not at_centre:
                    _, other_pts = _blob_at(sel, ob.points[e], h // 2, w // 2)
                    if len(other_pts) and _horizontal(centre_estimate(other_pts), xy) <= cfg.stop_m:
                        self.stop_reason[e] = "other blob"
                        return A[self.terminal]
        if self.steps[e] - self.seen_at[e] > cfg.memory_steps or len(self.points[e]) == 0:
            self.queue[e] = []
            if len(self.dropped[e]) and self.steps[e] - self.dropped_at[e] > cfg.scan_turns:
                # A full turn since the last instance was given up on, and no other one.
                self.stop_reason[e] = "no reachable instance"
                return A[self.terminal]
            return self._scan(e, tilt)
        pts = self.points[e]
        centre = centre_estimate(pts)
        dist = _horizontal(centre, xy)
        if at_centre and dist <= cfg.stop_m:
            self.stop_reason[e] = f"at centre est {dist:.3f}"
            return A[self.terminal]
        if self.queue[e]:  # a plan under way: keep to it (replanning each step flip-flops)
            return A[self.queue[e].pop(0)]
        if self.planned[e]:  # a view plan ended here and the centre pixel misses: not again
            self.tried[e] = np.concatenate([self.tried[e], [[xy[0], xy[1], float(ob.yaw[e]), tilt]]])
            self.planned[e] = False
        here_missed = not ob.masks[self.target_channel][e][h // 2, w // 2]
        if dist <= cfg.approach_m:
            plan = plan_view(pts, centre, xy, float(ob.yaw[e]), float(ob.pan[e]), tilt, self.intrinsics, cfg,
                             self.obstacles[e], self.banned[e], skip_here=here_missed, tried=self.tried[e])
            if plan:
                self.queue[e], self.planned[e] = list(plan[1:]), True
                return A[plan[0]]
        # No short plan: walk (around the furniture, on a map of what was seen) to a spot nearer
        # the object, or to another spot beside it, and plan again from there.
        seq = self._walk_to_ring(e, xy, float(ob.yaw[e]), centre, avoid_here=dist <= cfg.stop_m)
        if seq:
            self.queue[e] = seq[1:]
            return A[seq[0]]
        # This instance cannot be reached: aim at another one of the category, if any shows.
        self.dropped[e] = np.concatenate([self.dropped[e], centre[None, :2]])
        self.dropped_at[e] = self.steps[e]
        self.points[e] = np.zeros((0, 3))
        return self._scan(e, tilt)

    def _target_blob(self, e, sel, points, xy):
        """The blob to aim at: the one nearest the remembered object (the same instance as
        before), else the one nearest the base; never one of the instances given up on."""
        ref = centre_estimate(self.points[e])[:2] if len(self.points[e]) else np.asarray(xy)
        best = (np.zeros(sel.shape, bool), np.zeros((0, 3)))
        best_d = np.inf
        for blob, pts in blobs(sel, points):
            c = centre_estimate(pts)[:2]
            if len(self.dropped[e]) and np.linalg.norm(self.dropped[e] - c, axis=1).min() < 0.25:
                continue
            d = float(np.linalg.norm(c - ref))
            if d < best_d:
                best, best_d = (blob, pts), d
        return best

    def _remember(self, e: int, pts: np.ndarray) -> None:
        """Merge the seen points into the object's (1 cm voxels, then thinned), or restart them
        when this blob is another instance than the remembered one."""
        old = self.points[e]
        if len(old) and _horizontal(centre_estimate(old), centre_estimate(pts)[:2]) > 0.25:
            old = np.zeros((0, 3))
        merged = np.concatenate([pts, old]) if len(old) else pts
        _, first = unique_rows(np.floor(merged / 0.01).astype(np.int64), return_index=True)
        merged = merged[np.sort(first)]
        if len(merged) > 4 * self.config.max_points:
            merged = merged[:: len(merged) // (4 * self.config.max_points) + 1]
        self.points[e] = merged
        self.seen_at[e] = self.steps[e]

    def _note_obstacles(self, e: int, ob: Observation) -> None:
        """Add this view's obstacle points (5 cm cells, 0.05-1.8 m high) to the env's set."""
        p = ob.points[e].reshape(-1, 3)
        p = p[np.isfinite(p[:, 0]) & (p[:, 2] > 0.05) & (p[:, 2] < 1.8)]
        if len(p) == 0:
            return
        cells = unique_rows(np.floor(p[:, :2] / 0.05).astype(np.int64))
        both = np.concatenate([np.floor(self.obstacles[e] / 0.05).astype(np.int64), cells])
        self.obstacles[e] = (unique_rows(both) + 0.5) * 0.05

    def _walk_to_ring(self, e: int, xy, yaw: float, centre, avoid_here: bool) -> list[str]:
        """The turns and the forward step toward the next waypoint of the shortest path to a free
        spot ``ring_m`` from the object's centre, on a local map of the seen obstacles ([]: no
        such path)."""
        cfg = self.config
        cell, half = _MAP_CELL_M, _MAP_HALF
        origin = np.asarray(xy) - half * cell  # a window around the base, rebuilt each step
        size = 2 * half
        occ = np.zeros((size, size), bool)
        obs_pts = self.obstacles[e]
        if len(self.banned[e]):  # a stalled step: something stands just ahead of where it was
            b = self.banned[e]
            ahead = np.stack([b[:, 0] + 0.25 * np.cos(b[:, 2]), b[:, 1] + 0.25 * np.sin(b[:, 2])], axis=1)
            obs_pts = np.concatenate([obs_pts, ahead])
        if len(obs_pts):
            rc = np.floor((obs_pts[:, ::-1] - origin[::-1]) / cell).astype(np.int64)
            inside = (rc >= 0).all(axis=1) & (rc < size).all(axis=1)
            occ[rc[inside, 0], rc[inside, 1]] = True
        yy, xx = (np.mgrid[0:size, 0:size] + 0.5) * cell
        wx, wy = xx + origin[0], yy + origin[1]
        here = np.hypot(wx - xy[0], wy - xy[1])
        ring = np.hypot(wx - centre[0], wy - centre[1])
        # The normal clearance first; then the narrow gaps the base still fits through, and a
        # wider ring (the planned view may stand up to stop_m off).
        for inflate_cells, (r_lo, r_hi) in ((4, cfg.ring_m), (3, cfg.ring_m), (3, (0.3, cfg.stop_m - 0.02))):
            free = ~pp.inflate(occ, inflate_cells) | (here < 0.1)
            goal = free & (ring >= r_lo) & (ring <= r_hi)
            if avoid_here:
                goal &= here > 0.2
            dist, nxt = pp.grid_dijkstra(free, goal)
            if np.isfinite(dist[half, half]):
                break
        else:
            return []
        path = pp.trace_path(nxt, (half, half))
        if len(path) < 2:
            return []
        way = pp.waypoint_on_path(path, free, round(0.75 / cell))
        to = origin + (way[::-1] + 0.5) * cell
        err = float(wrap_angle(np.arctan2(to[1] - xy[1], to[0] - xy[0]) - yaw))
        n = round(err / TURN_STEP_RAD)
        seq = ["turn_left" if n > 0 else "turn_right"] * abs(n)
        new_yaw = yaw + n * TURN_STEP_RAD
        if _banned(self.banned[e], np.asarray(xy)[None], np.array([new_yaw]))[0]:
            return seq or ["turn_left"]
        return seq + ["move_forward"]

    def _scan(self, e: int, tilt: float) -> int:
        """Nothing in view: reach the current scan tilt, then turn (a full turn at each)."""
        tilts = self.config.scan_tilts_rad
        want = tilts[min(self.unseen_turns[e] // self.config.scan_turns, len(tilts) - 1)]
        if abs(tilt - want) > self.config.scan_tilt_tol_rad:
            return self.actions["tilt_up" if want > tilt else "tilt_down"]
        self.unseen_turns[e] += 1
        return self.actions["turn_left"]


def centre_estimate(pts: np.ndarray) -> np.ndarray:
    """(3,) the middle of the points' extent (2nd to 98th percentile per axis), m: the seen
    surface of an object looked down at spans its near face and its top to the far edge, so the
    middle of its extent lies nearer its centre than the mean of its points does."""
    lo, hi = np.percentile(pts, [2.0, 98.0], axis=0)
    return 0.5 * (lo + hi)


def _horizontal(point, xy) -> float:
    return float(np.linalg.norm(np.asarray(point)[:2] - np.asarray(xy)[:2]))


def _blob_at(mask, points, row, col):
    """The connected blob of ``mask`` containing pixel (row, col) and its finite points."""
    from scipy import ndimage

    labels, _ = ndimage.label(mask)
    blob = labels == labels[row, col]
    pts = points[blob]
    return blob, pts[np.isfinite(pts[:, 0])]


def _banned(banned: np.ndarray, xy: np.ndarray, yaw: np.ndarray) -> np.ndarray:
    """(L,) bool: a forward step from ``xy`` (L, 2) heading ``yaw`` (L,) repeats one that stalled
    (within 0.1 m and 5 degrees)."""
    if len(banned) == 0:
        return np.zeros(len(xy), bool)
    near = np.linalg.norm(xy[:, None, :] - banned[None, :, :2], axis=-1) < 0.1
    same = np.abs(wrap_angle(yaw[:, None] - banned[None, :, 2])) < np.deg2rad(5.0)
    return (near & same).any(axis=1)


def _leg_clear(obstacles: np.ndarray, a: np.ndarray, b: np.ndarray, clearance: float) -> np.ndarray:
    """(L,) bool: no obstacle point within ``clearance`` of the segments a -> b (L, 2)."""
    if len(obstacles) == 0 or len(a) == 0:
        return np.ones(len(a), bool)
    t = np.linspace(0.2, 1.0, 5)
    samples = a[:, None, :] + t[None, :, None] * (b - a)[:, None, :]  # (L, 5, 2)
    from scipy.spatial import cKDTree

    d, _ = cKDTree(obstacles).query(samples.reshape(-1, 2), k=1, distance_upper_bound=clearance)
    return np.isinf(d).reshape(len(a), -1).all(axis=1)


def plan_view(pts: np.ndarray, centre: np.ndarray, xy, base_yaw: float, pan: float, tilt: float,
              intrinsics: CameraIntrinsics, cfg: GazeConfig, obstacles: np.ndarray | None = None,
              banned: np.ndarray | None = None, skip_here: bool = False,
              tried: np.ndarray | None = None) -> tuple[str, ...] | None:
    """The actions of the cheapest plan that puts the centre pixel on the object (``()``: the
    current pose is predicted to), or None.

    Args:
        pts: (P, 3) the object's seen points, m (start frame); centre: (3,) its estimated centre.
        xy: (2,) base centre; base_yaw, pan, tilt: rad. The head camera is at ``xy``,
            CAMERA_HEIGHT_M high.
        obstacles: (O, 2) seen obstacle points a leg must keep ``cfg.clearance_m`` from.
        banned: (K, 3) forward steps (x, y, heading) that stalled.
        skip_here: the current pose does not count (its centre pixel is seen to miss).
        tried: (T, 4) final poses (x, y, yaw, tilt) reached before whose centre pixel missed:
            they do not count either.

    Plans: up to two legs (turn k steps, one forward step), then turns to the final heading and
    tilts, each action costing 1. A final pose counts when its base is within ``cfg.stop_m`` of
    ``centre`` and some point projects within ``cfg.hit_px`` of the centre pixel's centre. Ties
    go to the pose with more points near the centre pixel (a surer hit).
    """
    obstacles = np.zeros((0, 2)) if obstacles is None else obstacles
    banned = np.zeros((0, 3)) if banned is None else banned
    if len(pts) > cfg.max_points:
        pts = pts[np.linspace(0, len(pts) - 1, cfg.max_points).astype(np.int64)]
    xy = np.asarray(xy, np.float64)
    step = TURN_STEP_RAD
    # Positions: (Q, 2), arrival heading index (Q,), cost (Q,), first action (Q,).
    k1 = np.arange(-cfg.leg1_turns, cfg.leg1_turns + 1)
    h1 = base_yaw + k1 * step
    p1 = xy + FORWARD_STEP_M * np.stack([np.cos(h1), np.sin(h1)], axis=1)
    ok1 = _leg_clear(obstacles, np.repeat(xy[None], len(k1), 0), p1, cfg.clearance_m) & \
        ~_banned(banned, np.repeat(xy[None], len(k1), 0), h1)
    k2 = np.arange(-cfg.leg2_turns, cfg.leg2_turns + 1)
    kk1, kk2 = np.meshgrid(k1[ok1], k2, indexing="ij")
    kk1, kk2 = kk1.ravel(), kk2.ravel()
    start2 = xy + FORWARD_STEP_M * np.stack([np.cos(base_yaw + kk1 * step), np.sin(base_yaw + kk1 * step)], axis=1)
    h2 = base_yaw + (kk1 + kk2) * step
    p2 = start2 + FORWARD_STEP_M * np.stack([np.cos(h2), np.sin(h2)], axis=1)
    ok2 = _leg_clear(obstacles, start2, p2, cfg.clearance_m) & ~_banned(banned, start2, h2)
    pos = np.concatenate([xy[None], p1[ok1], p2[ok2]])
    head = np.concatenate([[0], k1[ok1], (kk1 + kk2)[ok2]])
    cost = np.concatenate([[0], np.abs(k1[ok1]) + 1, (np.abs(kk1) + np.abs(kk2) + 2)[ok2]])
    first_k = np.concatenate([[0], k1[ok1], kk1[ok2]])
    second_k = np.concatenate([[0], np.zeros(ok1.sum(), np.int64), kk2[ok2]])
    legs = np.concatenate([[0], np.ones(ok1.sum(), np.int64), np.full(ok2.sum(), 2)])
    moved = np.concatenate([[False], np.ones(ok1.sum(), bool), np.ones(ok2.sum(), bool)])
    near = np.linalg.norm(pos - centre[None, :2], axis=1) <= cfg.stop_m
    pos, head, cost, first_k, moved = pos[near], head[near], cost[near], first_k[near], moved[near]
    second_k, legs = second_k[near], legs[near]
    if len(pos) == 0:
        return None
    # Each point's nearest lattice heading and tilt from each position, then the exact projection.
    f = focal_px(intrinsics)
    d = pts[None, :, :] - np.concatenate([pos, np.full((len(pos), 1), CAMERA_HEIGHT_M)], axis=1)[:, None, :]
    az = np.arctan2(d[..., 1], d[..., 0])
    el = np.arctan2(d[..., 2], np.linalg.norm(d[..., :2], axis=-1))
    cam0 = base_yaw + pan
    kf = np.round(wrap_angle(az - cam0) / step).astype(np.int64)  # (Q, P)
    j = np.round((el - tilt) / step).astype(np.int64)
    lo = int(np.ceil((HEAD_TILT_MIN - tilt) / step - 1e-6))
    hi = int(np.floor((HEAD_TILT_MAX - tilt) / step + 1e-6))
    close = (np.abs(wrap_angle(az - cam0 - kf * step)) * f * np.cos(el) < 2.0) & \
        (np.abs(el - tilt - j * step) * f < 2.0) & (j >= lo) & (j <= hi)
    qi, pi = np.nonzero(close)
    if len(qi) == 0:
        return None
    cand = np.unique(np.stack([qi, kf[qi, pi], j[qi, pi]], axis=1), axis=0)
    c_q, c_k, c_j = cand[:, 0], cand[:, 1], cand[:, 2]
    eye = np.concatenate([pos[c_q], np.full((len(c_q), 1), CAMERA_HEIGHT_M)], axis=1)
    fw, left, up = camera_axes_w(cam0 + c_k * step, tilt + c_j * step)  # (C, 3) each
    rel = pts[None, :, :] - eye[:, None, :]  # (C, P, 3)
    z = np.einsum("cpk,ck->cp", rel, fw)
    with np.errstate(divide="ignore", invalid="ignore"):
        u = 0.5 * intrinsics.width - f * np.einsum("cpk,ck->cp", rel, left) / z
        v = 0.5 * intrinsics.height - f * np.einsum("cpk,ck->cp", rel, up) / z
    du = np.abs(u - (intrinsics.width // 2 + 0.5))
    dv = np.abs(v - (intrinsics.height // 2 + 0.5))
    front = z > 1e-3
    hit = (front & (du <= cfg.hit_px) & (dv <= cfg.hit_px)).any(axis=1)
    if skip_here:
        hit &= moved[c_q] | (c_k != 0) | (c_j != 0)
    if tried is not None and len(tried):
        same = (np.linalg.norm(pos[c_q][:, None, :] - tried[None, :, :2], axis=-1) < 0.05) & \
            (np.abs(wrap_angle(base_yaw + c_k[:, None] * step - tried[None, :, 2])) < 0.5 * step) & \
            (np.abs(tilt + c_j[:, None] * step - tried[None, :, 3]) < 0.5 * step)
        hit &= ~same.any(axis=1)
    if not hit.any():
        return None
    support = (front & (du <= 3.0) & (dv <= 3.0)).sum(axis=1)
    total = cost[c_q] + np.abs(c_k - head[c_q]) + np.abs(c_j)
    order = np.lexsort((-support, total))
    best = order[hit[order]][0]
    q, k, jj = c_q[best], c_k[best], c_j[best]
    seq: list[str] = []
    turns = lambda n: ["turn_left" if n > 0 else "turn_right"] * abs(int(n))
    if legs[q] >= 1:
        seq += turns(first_k[q]) + ["move_forward"]
    if legs[q] >= 2:
        seq += turns(second_k[q]) + ["move_forward"]
    seq += turns(k - head[q])
    seq += ["tilt_up" if jj > 0 else "tilt_down"] * abs(int(jj))
    return tuple(seq)
