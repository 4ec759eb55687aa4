"""Heuristic controllers for the six skills (HomeRobot's classical baseline), one batch at a time.

They read exactly the policies' observations (``vilabot_warp.skills.base``): the ``image`` group
(depth in metres, then the skill's binary semantic channels) and the ``proprio`` group (pose
relative to the episode start, head joints, arm joints, gripper). No privileged map, object
position or viewpoint.

Navigation skills (FindPer, FindObj, FindTar) keep a top-down semantic map per env
(``SemanticMap``, a Warp kernel), explore the nearest frontier by geodesic distance until the
target is seen, then walk the shortest path on the inflated obstacle map to a stand-off spot and
stop facing the target. GazeAtObj, PickObj and PlaceObj are scripted in image space.

Interface: ``controller.reset(env_ids)`` at every episode start, ``controller.act(obs) -> (N,)``
long action indices into the skill's ``action_names``.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import torch
from scipy import ndimage

from vilabot_warp.conventions import CAMERA_HEIGHT_M, FORWARD_STEP_M, TURN_STEP_RAD
from vilabot_warp.errors import UserError
from vilabot_warp.sensors.types import CameraIntrinsics
from vilabot_warp.skills.classical import path_planning as pp
from vilabot_warp.skills.classical.frontier import crop_box, frontier_mask
from vilabot_warp.skills.classical.semantic_map import MapConfig, SemanticMap, focal_px, unproject

#: Names of the controller's own navigation actions, in ``path_planning``'s code order.
_NAV_NAMES = ("stop", "move_forward", "turn_left", "turn_right")

#: ``NavController.stop_reason`` codes: why the last ``stop`` was chosen (0 while none was).
STOP_AT_TARGET = 1  # the seen target is close and faced
STOP_EXHAUSTED = 2  # nothing reachable is left to explore: the search gave up


def env_id_array(env_ids) -> np.ndarray:
    """(K,) int64 numpy env indices from a tensor, a sequence or a scalar (``reset``'s argument)."""
    return np.asarray(env_ids.cpu() if isinstance(env_ids, torch.Tensor) else env_ids, np.int64).reshape(-1)


def read_proprio(proprio: torch.Tensor) -> dict[str, np.ndarray]:
    """Split the (N, 10) ``proprio`` group into named numpy arrays (see ``skills.base``)."""
    p = proprio.detach().cpu().numpy().astype(np.float64)
    return {
        "xy": p[:, 0:2],
        "yaw": np.arctan2(p[:, 2], p[:, 3]),
        "pan": p[:, 4],
        "tilt": p[:, 5],
        "lift": p[:, 6],
        "extension": p[:, 7],
        "gripper_closed": p[:, 8] > 0.5,
        "holding": p[:, 9] > 0.5,
    }


@dataclass(frozen=True)
class NavConfig:
    """Attributes:
    map: the semantic map's configuration.
    cluster_m: target cells within this of the nearest target cell form the target.
    approach_centre: measure approach and stop distances to the target cluster's centroid
        (FindPer: success is to the person's centre) instead of to its nearest cell.
    inflate_m: obstacles grown by this for planning (base radius plus a margin), m.
    tight_inflate_m: when no spot near the target, or no frontier, can be reached at
        ``inflate_m``, plan again with obstacles grown by only this (the base radius and a few
        mm): the narrow passages between furniture that the base still fits through.
    lookahead_m: how far along the path the next waypoint lies, m.
    approach_m: stand-off from the target's nearest observed cell the robot walks to, m.
    stop_m: stop once the nearest target cell is this close (and the target is faced), m.
    face_tol_rad: the target centroid's bearing must be this close to the camera heading.
    initial_spin_steps: turns in place at the start, to map the surroundings.
    arrive_m: a goal cell this close (geodesically) counts as reached.
    visit_radius_m: frontier within this of a reached frontier goal is struck off.
    inspect_range_m: an inspect-channel cell within this and inside the camera's horizontal view
        counts as looked at.
    inspect_stand_m: where to stand to look at an inspect-channel cell, m from it.
    plan_margin_cells: the planning window is the seen area plus this margin.
    replan_every: a path is followed for at most this many steps before planning again (a bump
        or a change of goal kind replans at once).
    """

    map: MapConfig = field(default_factory=MapConfig)
    cluster_m: float = 0.5
    approach_centre: bool = False
    inflate_m: float = 0.22
    tight_inflate_m: float = 0.175
    lookahead_m: float = 0.75
    approach_m: float = 0.6
    stop_m: float = 0.75
    face_tol_rad: float = float(np.deg2rad(12.0))
    initial_spin_steps: int = 36
    plan_margin_cells: int = 20
    replan_every: int = 4
    arrive_m: float = 0.2
    visit_radius_m: float = 0.8
    inspect_range_m: float = 1.3
    inspect_stand_m: float = 0.9


class NavController:
    """Map, explore, approach, stop: the shared machinery of the three Find* skills.

    Subclasses say which map cells are the target (``target_cells``).
    """

    #: the skill's semantic channels the controller maps (subset of the skill's ``channels``)
    mapped_channels: tuple[str, ...] = ()
    #: a channel whose cells must be looked at from close by before the search gives up on them
    #: (FindObj: small objects on a receptacle are only seen within ~1.3 m at the stow tilt)
    inspect_channel: str | None = None

    default_config = NavConfig()

    def __init__(self, num_envs: int, channels: tuple[str, ...], action_names: tuple[str, ...],
                 intrinsics: CameraIntrinsics, config: NavConfig | None = None):
        config = config or self.default_config
        missing = [c for c in self.mapped_channels if c not in channels]
        if missing:
            raise UserError(f"{type(self).__name__} needs semantic channels {missing}; the skill has {channels}")
        bad = [a for a in _NAV_NAMES if a not in action_names]
        if bad:
            raise UserError(f"{type(self).__name__} needs actions {bad}; the skill has {action_names}")
        self.num_envs = num_envs
        self.channels = tuple(channels)
        self.channel_index = {c: channels.index(c) for c in self.mapped_channels}
        self.action_index = np.array([action_names.index(a) for a in _NAV_NAMES], np.int64)
        self.intrinsics = intrinsics
        self.config = config
        self.map = SemanticMap(num_envs, len(self.mapped_channels), intrinsics, config.map)
        g = config.map.size_cells
        self.bumps = np.zeros((num_envs, g, g), bool)
        self.visited = np.zeros((num_envs, g, g), bool)
        self.inspected = np.zeros((num_envs, g, g), bool)
        self.steps = np.zeros(num_envs, np.int64)
        self.last_action = np.full(num_envs, -1, np.int64)
        self.last_xy = np.zeros((num_envs, 2))
        self.bumped = np.zeros(num_envs, bool)
        self.inflate_cells = round(config.inflate_m / config.map.cell_m)
        self._inflate_disk = pp.disk(self.inflate_cells)
        self._tight_disk = pp.disk(config.tight_inflate_m / config.map.cell_m)
        self._visit_disk = pp.disk(round(config.visit_radius_m / config.map.cell_m))
        self.no_frontier = np.zeros(num_envs, np.int64)
        self.stop_reason = np.zeros(num_envs, np.int8)
        # The last planned path per env (global cells, robot first) and when it was planned:
        # followed for a few steps between plans (planning is the controller's main cost).
        self.path: list[np.ndarray | None] = [None] * num_envs
        self.path_step = np.zeros(num_envs, np.int64)
        self.path_mode = np.zeros(num_envs, np.int64)

    def reset(self, env_ids) -> None:
        ids = env_id_array(env_ids)
        self.map.reset(ids)
        self.bumps[ids] = False
        self.visited[ids] = False
        self.inspected[ids] = False
        self.steps[ids] = 0
        self.no_frontier[ids] = 0
        self.stop_reason[ids] = 0
        self.last_action[ids] = -1
        for i in ids:
            self.path[int(i)] = None

    # -- what subclasses decide -------------------------------------------------------------

    def target_cells(self, env: int, semantic: np.ndarray) -> np.ndarray:
        """(G, G) bool map cells of the thing to reach in env ``env`` (``semantic`` (C, G, G))."""
        raise NotImplementedError

    # -- the loop ---------------------------------------------------------------------------

    def act(self, obs, active=None) -> torch.Tensor:
        """(N,) actions; envs where ``active`` (N,) bool is False get turn_left without any planning
        (an evaluator's envs that have run their share of episodes)."""
        image = obs["image"].detach().cpu().numpy()
        prop = read_proprio(obs["proprio"])
        n = image.shape[0]
        active = np.ones(n, bool) if active is None else np.asarray(active, bool)
        depth = image[:, 0].astype(np.float32)
        masks = np.stack([image[:, 1 + self.channels.index(c)] for c in self.mapped_channels], axis=1) \
            if self.mapped_channels else np.zeros((n, 0) + depth.shape[1:], np.uint8)
        cam_yaw = prop["yaw"] + prop["pan"]
        camera = np.stack([prop["xy"][:, 0], prop["xy"][:, 1], np.full(n, CAMERA_HEIGHT_M), cam_yaw, prop["tilt"]],
                          axis=1).astype(np.float32)
        self._note_bumps(prop)
        self.map.update(depth, masks > 0.5, camera, active)
        obstacle = self.map.obstacle.numpy().astype(bool)
        explored = self.map.explored.numpy().astype(bool)
        semantic = self.map.semantic.numpy().astype(bool)
        actions = np.zeros(n, np.int64)
        g = self.config.map.size_cells
        for e in range(n):
            if not active[e]:
                actions[e] = pp.TURN_LEFT
                continue
            robot_rc = tuple(int(v) for v in self.map.world_to_cell(prop["xy"][e]))
            # Everything below works in a window: the seen area plus a margin (a 480^2 map is
            # mostly unseen; the window keeps planning at a few ms).
            rows, cols = crop_box([explored[e]], [robot_rc], self.config.plan_margin_cells, (g, g))
            win = _Window(rows, cols, self.map)
            a = self._decide(e, win, (obstacle[e] | self.bumps[e])[rows, cols], explored[e][rows, cols],
                             semantic[e][:, rows, cols], prop["xy"][e], cam_yaw[e], prop["yaw"][e])
            actions[e] = a
            self.last_action[e] = a
            self.last_xy[e] = prop["xy"][e]
            self.steps[e] += 1
        return torch.as_tensor(self.action_index[actions], dtype=torch.long)

    def _note_bumps(self, prop) -> None:
        """A forward step that barely moved hit something the map missed: mark it in front."""
        moved = np.linalg.norm(prop["xy"] - self.last_xy, axis=1)
        hit = (self.last_action == pp.MOVE_FORWARD) & (moved < 0.5 * FORWARD_STEP_M)
        self.bumped = hit
        cell = self.config.map.cell_m
        for e in np.flatnonzero(hit):
            yaw = prop["yaw"][e]
            fwd = np.array([np.cos(yaw), np.sin(yaw)])
            left = np.array([-fwd[1], fwd[0]])
            pts = [prop["xy"][e] + a * fwd + b * left for a in np.arange(0.20, 0.36, cell)
                   for b in np.arange(-0.15, 0.151, cell)]
            rc = self.map.world_to_cell(np.array(pts))
            g = self.config.map.size_cells
            ok = (rc >= 0).all(1) & (rc < g).all(1)
            self.bumps[e, rc[ok, 0], rc[ok, 1]] = True

    def _decide(self, e, win, obstacle, explored, semantic, xy, cam_yaw, base_yaw) -> int:
        """One action for env ``e``; the maps are the window ``win``'s crops."""
        cfg = self.config
        cell = cfg.map.cell_m
        visited = self.visited[e][win.rows, win.cols]  # views: writes go to the env's layers
        robot_rc = win.cell_of(xy)
        target = self.target_cells(e, semantic)
        mode = 1 if target.any() else 2
        if mode == 2 or self._target_far(win, target, xy):
            act = self._follow_cached(e, mode, xy, base_yaw)
            if act is not None:
                return act
        plan = None
        if mode == 1:
            plan = self._plan(obstacle, robot_rc)
            act = self._approach(e, win, plan, target, xy, cam_yaw, base_yaw)
            if act is None:
                act = self._approach(e, win, self._plan(obstacle, robot_rc, tight=True), target, xy, cam_yaw,
                                     base_yaw)
            if act is not None:
                return act
        # Explore: the target is not seen yet (or no spot near it can be reached).
        if self.steps[e] < cfg.initial_spin_steps:
            return pp.TURN_LEFT
        frontier = frontier_mask(explored, obstacle) & ~visited
        pending = None
        if self.inspect_channel is not None:
            pending = self._mark_inspected(e, win, semantic, xy, cam_yaw)
            if pending.any():
                stand = ndimage.distance_transform_edt(~pending) * cell <= cfg.inspect_stand_m
                frontier = frontier | (stand & ~obstacle & ~visited)
        plan = plan or self._plan(obstacle, robot_rc)
        dist = plan[1]
        cand = frontier & np.isfinite(dist)
        if not cand.any():
            plan = self._plan(obstacle, robot_rc, tight=True)
            dist = plan[1]
            cand = frontier & np.isfinite(dist)
        if not cand.any():
            visited |= frontier
            self.no_frontier[e] += 1
            # Nothing left to explore: look around once more, then give up.
            if self.no_frontier[e] < 36:
                return pp.TURN_LEFT
            self.stop_reason[e] = STOP_EXHAUSTED
            return pp.STOP
        goal = np.unravel_index(np.argmin(np.where(cand, dist, np.inf)), dist.shape)
        if pending is not None and pending.any() and dist[goal] * cell < cfg.arrive_m:
            # At a stand-off spot of a receptacle not yet looked at: face its nearest part.
            pts = win.xy_of(np.argwhere(pending))
            d = np.linalg.norm(pts - xy, axis=1)
            if d.min() <= cfg.inspect_stand_m + 0.3:
                c = pts[d <= d.min() + 0.3].mean(axis=0)
                act = pp.turn_toward(cam_yaw, np.arctan2(c[1] - xy[1], c[0] - xy[0]), cfg.face_tol_rad)
                if act != pp.STOP:
                    return act
        if dist[goal] * cell < cfg.arrive_m:
            # Arrived at a frontier: strike off the frontier around here and move on.
            mark = np.zeros(dist.shape, bool)
            mark[goal] = True
            visited |= ndimage.binary_dilation(mark, structure=self._visit_disk)
            return pp.TURN_LEFT
        return self._step_to(goal, plan, win, xy, base_yaw, e, 2)

    def _approach(self, e, win, plan, target, xy, cam_yaw, base_yaw):
        """Walk to a stand-off spot of the seen target, face it, stop; None when none is reachable."""
        cfg = self.config
        dist = plan[1]
        pts = win.xy_of(np.argwhere(target))
        d = np.linalg.norm(pts - xy, axis=1)
        near = d.min()
        # The target is the cluster of cells around its nearest one (a long counter: its near
        # end); face the cluster's centroid.
        centre = pts[d <= near + cfg.cluster_m].mean(axis=0)
        bearing = np.arctan2(centre[1] - xy[1], centre[0] - xy[0])
        if cfg.approach_centre:
            # Success is measured to the target's centre: approach and stop by the centroid.
            near = float(np.linalg.norm(centre - xy))
            goal_dist = np.linalg.norm(win.xy_of(np.stack(np.indices(dist.shape), -1)) - centre, axis=-1)
        else:
            goal_dist = ndimage.distance_transform_edt(~target) * cfg.map.cell_m
        if near <= cfg.stop_m:
            act = pp.turn_toward(cam_yaw, bearing, cfg.face_tol_rad)
            if act == pp.STOP:
                self.stop_reason[e] = STOP_AT_TARGET
            return act
        # Stand-off spots: reachable cells within approach_m of the target, else the reachable
        # cells nearest to it (a deep counter keeps the base farther away).
        reach = np.isfinite(dist)
        best = goal_dist[reach].min()
        if best > cfg.approach_m + 0.4:
            return None
        spots = reach & (goal_dist <= max(cfg.approach_m, best + 0.1))
        goal = np.unravel_index(np.argmin(np.where(spots, dist, np.inf)), dist.shape)
        if dist[goal] * cfg.map.cell_m <= cfg.arrive_m:
            act = pp.turn_toward(cam_yaw, bearing, cfg.face_tol_rad)
            if act == pp.STOP:
                self.stop_reason[e] = STOP_AT_TARGET
            return act
        return self._step_to(goal, plan, win, xy, base_yaw, e, 1)

    def _mark_inspected(self, e, win, semantic, xy, cam_yaw) -> np.ndarray:
        """Strike off the inspect-channel cells in view and close; return those still pending."""
        cfg = self.config
        inspected = self.inspected[e][win.rows, win.cols]
        pending = semantic[self.channel_index[self.inspect_channel]] & ~inspected
        rc = np.argwhere(pending)
        if len(rc):
            rel = win.xy_of(rc) - xy
            d = np.linalg.norm(rel, axis=1)
            bearing = pp.wrap_angle(np.arctan2(rel[:, 1], rel[:, 0]) - cam_yaw)
            half_fov = 0.5 * np.deg2rad(self.intrinsics.hfov_deg)
            seen = (d <= cfg.inspect_range_m) & (np.abs(bearing) <= 0.8 * half_fov)
            inspected[rc[seen, 0], rc[seen, 1]] = True
            pending[rc[seen, 0], rc[seen, 1]] = False
        return pending

    def _plan(self, obstacle, robot_rc, tight: bool = False):
        """Geodesic distance from the robot over the inflated map of the window (grown by
        ``tight_inflate_m`` instead of ``inflate_m`` when ``tight``).

        Returns its free mask, distances (cells, inf where unreachable) and each cell's next step
        back toward the robot.
        """
        structure = self._tight_disk if tight else self._inflate_disk
        free = ~ndimage.binary_dilation(obstacle, structure=structure)
        rr, cc = robot_rc
        # The robot stands where it is: keep the cells around it enterable so it can leave.
        k = structure.shape[0] // 2
        r0, r1 = max(0, rr - k), min(free.shape[0], rr + k + 1)
        c0, c1 = max(0, cc - k), min(free.shape[1], cc + k + 1)
        free[r0:r1, c0:c1] |= ~obstacle[r0:r1, c0:c1]
        src = np.zeros_like(free)
        src[rr, cc] = free[rr, cc] = True
        dist, nxt = pp.grid_dijkstra(free, src)
        return free, dist, nxt

    def _target_far(self, win, target, xy) -> bool:
        """Whether the target is far enough that following a cached path cannot overshoot it."""
        pts = win.xy_of(np.argwhere(target))
        return float(np.linalg.norm(pts - xy, axis=1).min()) > self.config.stop_m + 1.0

    def _follow_cached(self, e, mode, xy, base_yaw):
        """The next action along env ``e``'s cached path, or None when it is time to plan."""
        path = self.path[e]
        cfg = self.config
        if (path is None or self.path_mode[e] != mode or self.steps[e] - self.path_step[e] >= cfg.replan_every
                or self.bumped[e]):
            return None
        pts = self.map.cell_to_world(path)
        d = np.linalg.norm(pts - xy, axis=1)
        i = int(np.argmin(d))
        if d[i] > 0.15:
            return None
        la = int(cfg.lookahead_m / cfg.map.cell_m)
        j = min(i + la, len(path) - 1)
        if np.linalg.norm(pts[-1] - xy) < cfg.arrive_m + 0.1:
            return None
        return pp.heading_action(base_yaw, xy, pts[j], 0.6 * TURN_STEP_RAD)

    def _step_to(self, goal, plan, win, xy, base_yaw, e=None, mode=0) -> int:
        """One action along the shortest path from the robot to window cell ``goal``."""
        free, _, nxt = plan
        path = pp.trace_path(nxt, goal)[::-1]  # robot first
        if e is not None:
            self.path[e] = path + win.offset
            self.path_step[e] = self.steps[e]
            self.path_mode[e] = mode
        if len(path) < 2:
            return pp.TURN_LEFT
        way = pp.waypoint_on_path(path, free, int(self.config.lookahead_m / self.config.map.cell_m))
        return pp.heading_action(base_yaw, xy, win.xy_of(way), 0.6 * TURN_STEP_RAD)


class _Window:
    """A crop (rows, cols slices) of a map and its cell <-> map-frame conversions."""

    def __init__(self, rows: slice, cols: slice, smap: SemanticMap):
        self.rows, self.cols, self.map = rows, cols, smap
        self.offset = np.array([rows.start, cols.start])

    def cell_of(self, xy) -> tuple[int, int]:
        rc = self.map.world_to_cell(xy) - self.offset
        return int(rc[0]), int(rc[1])

    def xy_of(self, rc) -> np.ndarray:
        return self.map.cell_to_world(np.asarray(rc) + self.offset)


class FindPersonController(NavController):
    """FindPer: explore until person pixels are seen, walk to within ~0.75 m, face them, stop."""

    mapped_channels = ("person",)
    #: success is measured to the person's centre; the map sees their near surface, so the
    #: centroid of the observed cells (biased ~0.1-0.2 m toward the robot) is the estimate
    default_config = NavConfig(approach_m=0.6, stop_m=0.7, cluster_m=0.9, approach_centre=True)

    def target_cells(self, env, semantic):
        return semantic[self.channel_index["person"]]


class FindObjectController(NavController):
    """FindObj: explore until a goal object is seen on a start-receptacle instance, approach to
    ``approach_m`` of the object's observed cells, face it, stop.

    An object counts as "on a start receptacle" when some start-receptacle cell lies within
    ``on_m`` of it in the map.
    """

    mapped_channels = ("goal_object", "start_receptacle")
    inspect_channel = "start_receptacle"
    on_m: float = 0.3

    def target_cells(self, env, semantic):
        obj = semantic[self.channel_index["goal_object"]]
        rec = semantic[self.channel_index["start_receptacle"]]
        if not obj.any() or not rec.any():
            return np.zeros_like(obj)
        near_rec = ndimage.distance_transform_edt(~rec) * self.config.map.cell_m <= self.on_m
        return obj & near_rec


class FindTargetController(NavController):
    """FindTar: explore until a target receptacle is seen, approach it, face it, stop."""

    mapped_channels = ("target_receptacle",)

    def target_cells(self, env, semantic):
        return semantic[self.channel_index["target_receptacle"]]


class ScriptedImageController:
    """PickObj: steer by the target's pixels, no map.

    Centre the target channel's pixels with base turns, walk closer while the target is farther
    than ``reach_m`` (horizontal, from its depth), then take the skill's terminal action
    (``grasp``). While the target is not visible: tilt down to look at the surfaces, then turn.
    (GazeAtObj and PlaceObj have controllers of their own below.)
    """

    def __init__(self, num_envs: int, channels: tuple[str, ...], action_names: tuple[str, ...],
                 intrinsics: CameraIntrinsics, target_channel: str, terminal: str, reach_m: float):
        if target_channel not in channels:
            raise UserError(f"the skill has no {target_channel!r} channel (it has {channels})")
        self.num_envs = num_envs
        self.channel = channels.index(target_channel)
        self.actions = {a: i for i, a in enumerate(action_names)}
        if terminal not in self.actions:
            raise UserError(f"the skill has no {terminal!r} action (it has {action_names})")
        self.terminal = terminal
        self.reach_m = reach_m
        self.intrinsics = intrinsics
        self.steps = np.zeros(num_envs, np.int64)
        self.last_xy = np.zeros((num_envs, 2))
        self.last_action = np.full(num_envs, -1, np.int64)
        self.blocked = np.zeros(num_envs, bool)

    def reset(self, env_ids) -> None:
        ids = env_id_array(env_ids)
        self.steps[ids] = 0
        self.last_action[ids] = -1
        self.blocked[ids] = False

    def act(self, obs) -> torch.Tensor:
        image = obs["image"].detach().cpu().numpy()
        prop = read_proprio(obs["proprio"])
        n, _, h, w = image.shape
        depth = image[:, 0]
        mask = image[:, 1 + self.channel] > 0.5
        cams = np.stack([prop["xy"][:, 0], prop["xy"][:, 1], np.full(n, CAMERA_HEIGHT_M),
                         prop["yaw"] + prop["pan"], prop["tilt"]], axis=1).astype(np.float32)
        points = unproject(depth.astype(np.float32), cams, self.intrinsics)
        out = np.zeros(n, np.int64)
        fwd = self.actions.get("move_forward", -2)
        moved = np.linalg.norm(prop["xy"] - self.last_xy, axis=1)
        # A forward step that did not move: the furniture is in the way, this is as close as it gets.
        self.blocked |= (self.last_action == fwd) & (moved < 0.05)
        for e in range(n):
            out[e] = self._decide(e, mask[e], depth[e], points[e], prop, h, w)
            self.steps[e] += 1
        self.last_action[:] = out
        self.last_xy[:] = prop["xy"]
        return torch.as_tensor(out, dtype=torch.long)

    def _decide(self, e, mask, depth, points, prop, h, w) -> int:
        A = self.actions
        sel = mask & (depth > 0)
        if not sel.any():
            if prop["tilt"][e] > np.deg2rad(-45.0) and "tilt_down" in A:
                return A["tilt_down"]
            return A["turn_left"]
        uu = np.nonzero(sel)[1]
        du = (uu.mean() + 0.5 - 0.5 * w) / w
        pts = points[sel]
        pts = pts[np.isfinite(pts[:, 0])]
        horiz = np.linalg.norm(pts[:, :2] - prop["xy"][e], axis=1).min() if len(pts) else np.inf
        # A 10-degree step moves the image by about a quarter of its width: centre to within half a step.
        half_step = 0.5 * np.rad2deg(TURN_STEP_RAD) / self.intrinsics.hfov_deg
        if horiz > self.reach_m and "move_forward" in A and not self.blocked[e]:
            if abs(du) > half_step:
                return A["turn_left" if du < 0 else "turn_right"]
            return A["move_forward"]
        if abs(du) > half_step:
            return A["turn_left" if du < 0 else "turn_right"]
        return A[self.terminal]


def project_points(points: np.ndarray, xy: np.ndarray, cam_yaw: float, tilt: float,
                   intrinsics: CameraIntrinsics) -> np.ndarray:
    """(P, 3) world points -> (P, 2) continuous (u, v) image coordinates of a head camera at
    ``xy`` (CAMERA_HEIGHT_M high) with yaw ``cam_yaw`` and pitch ``tilt``; NaN behind the camera.

    The inverse of ``semantic_map.camera_ray``: pixel (row v, column u) covers
    [u, u + 1) x [v, v + 1) in these coordinates.
    """
    f = focal_px(intrinsics)
    cx, cy = 0.5 * intrinsics.width, 0.5 * intrinsics.height
    cyaw, syaw, cp, sp = np.cos(cam_yaw), np.sin(cam_yaw), np.cos(tilt), np.sin(tilt)
    fwd = np.array([cyaw * cp, syaw * cp, sp])
    right = np.array([syaw, -cyaw, 0.0])
    up = np.array([-cyaw * sp, -syaw * sp, cp])
    d = points - np.array([xy[0], xy[1], CAMERA_HEIGHT_M])
    z = d @ fwd
    with np.errstate(divide="ignore", invalid="ignore"):
        u = cx + f * (d @ right) / z
        v = cy - f * (d @ up) / z
    uv = np.stack([u, v], axis=1)
    uv[z <= 1e-3] = np.nan
    return uv


def nearest_blob(mask: np.ndarray, points: np.ndarray, xy: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The connected blob of ``mask`` (H, W) whose points lie nearest ``xy`` horizontally
    (several instances of a category may show): its (H, W) bool mask and (P, 3) finite points
    (all False and (0, 3) when the mask is empty). ``points``: (H, W, 3) unprojected depth."""
    labels, count = ndimage.label(mask)
    best = (np.zeros(mask.shape, bool), np.zeros((0, 3)))
    best_d = np.inf
    for k in range(1, count + 1):
        blob = labels == k
        pts = points[blob]
        pts = pts[np.isfinite(pts[:, 0])]
        if len(pts):
            d = float(np.linalg.norm(pts[:, :2].mean(axis=0) - xy))
            if d < best_d:
                best, best_d = (blob, pts), d
    return best


class GazeController:
    """GazeAtObj: find the goal object, walk to within reach, then put the centre pixel on it.

    Search: at the stow tilt, turn in place; after a full turn with nothing seen, look lower,
    then higher. Once the object's pixels show, their unprojected points stand for it: walk
    until their centroid is within ``reach_m`` (horizontally), then search the action sequences
    of up to three turns, tilts and forward steps whose predicted view (the points re-projected
    from the predicted pose) covers the centre pixel with the base still within ``stop_m``, and
    take the first action of the shortest. Stop once the centre pixel shows the object within
    ``stop_m`` (the success test allows 0.8 m to the object's centre).
    """

    SCAN_TILTS = (np.deg2rad(-30.0), np.deg2rad(-45.0), np.deg2rad(-15.0))

    def __init__(self, num_envs: int, channels: tuple[str, ...], action_names: tuple[str, ...],
                 intrinsics: CameraIntrinsics, target_channel: str = "goal_object", terminal: str = "stop",
                 reach_m: float = 0.65, stop_m: float = 0.72):
        if target_channel not in channels:
            raise UserError(f"the skill has no {target_channel!r} channel (it has {channels})")
        need = (terminal, "move_forward", "turn_left", "turn_right", "tilt_up", "tilt_down")
        missing = [a for a in need if a not in action_names]
        if missing:
            raise UserError(f"GazeController needs actions {missing}; the skill has {action_names}")
        self.num_envs = num_envs
        self.channel = channels.index(target_channel)
        self.actions = {a: i for i, a in enumerate(action_names)}
        self.terminal = terminal
        self.intrinsics = intrinsics
        self.reach_m, self.stop_m = reach_m, stop_m
        self.unseen_turns = np.zeros(num_envs, np.int64)
        self.last_xy = np.zeros((num_envs, 2))
        self.last_action = np.full(num_envs, -1, np.int64)
        self.blocked = np.zeros(num_envs, bool)

    def reset(self, env_ids) -> None:
        ids = env_id_array(env_ids)
        self.unseen_turns[ids] = 0
        self.last_action[ids] = -1
        self.blocked[ids] = False

    def act(self, obs) -> torch.Tensor:
        image = obs["image"].detach().cpu().numpy()
        prop = read_proprio(obs["proprio"])
        n = image.shape[0]
        depth = image[:, 0].astype(np.float32)
        cams = np.stack([prop["xy"][:, 0], prop["xy"][:, 1], np.full(n, CAMERA_HEIGHT_M),
                         prop["yaw"] + prop["pan"], prop["tilt"]], axis=1).astype(np.float32)
        points = unproject(depth, cams, self.intrinsics)
        moved = np.linalg.norm(prop["xy"] - self.last_xy, axis=1)
        # A forward step that did not move: furniture in the way; no more forward steps.
        self.blocked |= (self.last_action == self.actions["move_forward"]) & (moved < 0.05)
        out = np.array([self._decide(e, image[e, 1 + self.channel] > 0.5, depth[e], points[e], prop)
                        for e in range(n)], np.int64)
        self.last_action[:] = out
        self.last_xy[:] = prop["xy"]
        return torch.as_tensor(out, dtype=torch.long)

    def _decide(self, e, mask, depth, points, prop) -> int:
        A = self.actions
        h, w = mask.shape
        tilt = float(prop["tilt"][e])
        sel = mask & (depth > 0)
        if not sel.any():
            # Scan: a full turn at each of the scan tilts in turn.
            want = self.SCAN_TILTS[min(self.unseen_turns[e] // 36, len(self.SCAN_TILTS) - 1)]
            if abs(tilt - want) > 0.5 * TURN_STEP_RAD:
                return A["tilt_up" if want > tilt else "tilt_down"]
            self.unseen_turns[e] += 1
            return A["turn_left"]
        xy = prop["xy"][e]
        # Several instances of the category may show: keep the one nearest the base (the
        # success test measures to the instance under the centre pixel).
        blob, pts = nearest_blob(sel, points, xy)
        if len(pts) == 0:
            return A["turn_left"]
        cam_yaw = float(prop["yaw"][e] + prop["pan"][e])
        centre = pts.mean(axis=0)
        dist = float(np.linalg.norm(centre[:2] - xy))
        if blob[h // 2, w // 2] and dist <= self.stop_m:
            return A[self.terminal]
        bearing = float(np.arctan2(centre[1] - xy[1], centre[0] - xy[0]))
        if dist > self.reach_m and not self.blocked[e]:
            act = pp.turn_toward(cam_yaw, bearing, 0.6 * TURN_STEP_RAD)
            return A["move_forward"] if act == pp.STOP else A[_NAV_NAMES[act]]
        first = self._plan(pts, xy, cam_yaw, float(prop["yaw"][e]), tilt, centre, not self.blocked[e])
        if first is not None:
            return A[first]
        # Nothing short puts the centre pixel on it: face it, and look at its height.
        act = pp.turn_toward(cam_yaw, bearing, 0.6 * TURN_STEP_RAD)
        if act != pp.STOP:
            return A[_NAV_NAMES[act]]
        elevation = float(np.arctan2(centre[2] - CAMERA_HEIGHT_M, dist))
        if abs(elevation - tilt) > 0.6 * TURN_STEP_RAD:
            return A["tilt_up" if elevation > tilt else "tilt_down"]
        return A[self.terminal]

    def _plan(self, pts, xy, cam_yaw, base_yaw, tilt, centre, may_move):
        """The first action of the shortest sequence (<= 3) predicted to cover the centre pixel."""
        moves = ["turn_left", "turn_right", "tilt_up", "tilt_down"] + (["move_forward"] if may_move else [])
        h, w = self.intrinsics.height, self.intrinsics.width
        frontier = [((), np.asarray(xy, np.float64), cam_yaw, base_yaw, tilt)]
        for _depth in range(3):
            grown = []
            for seq, p, cy_, by_, t in frontier:
                for m in moves:
                    q, c2, b2, t2 = p, cy_, by_, t
                    if m == "turn_left":
                        c2, b2 = cy_ + TURN_STEP_RAD, by_ + TURN_STEP_RAD
                    elif m == "turn_right":
                        c2, b2 = cy_ - TURN_STEP_RAD, by_ - TURN_STEP_RAD
                    elif m == "tilt_up":
                        t2 = t + TURN_STEP_RAD
                    elif m == "tilt_down":
                        t2 = t - TURN_STEP_RAD
                    else:
                        q = p + FORWARD_STEP_M * np.array([np.cos(by_), np.sin(by_)])
                    if np.linalg.norm(centre[:2] - q) > self.stop_m:
                        continue
                    uv = project_points(pts, q, c2, t2, self.intrinsics)
                    ok = np.isfinite(uv[:, 0])
                    # The points sample the surface about a pixel apart: count a point within a
                    # pixel of the centre pixel as covering it.
                    du = np.abs(uv[ok, 0] - (w // 2 + 0.5))
                    dv = np.abs(uv[ok, 1] - (h // 2 + 0.5))
                    if np.any((du <= 1.0) & (dv <= 1.0)):
                        return (seq + (m,))[0]
                    grown.append((seq + (m,), q, c2, b2, t2))
            frontier = grown
        return None


class PlaceController:
    """PlaceObj: face the target (receptacle or person, whichever channel shows), raise the lift
    clear of it, extend until the gripper is over it (or just short of the person), release.

    Every arm motion the env would refuse counts a collision and fails the episode, and so does
    a bump of the base, so the controller plans from the unprojected depth before it moves:
    the lift goes above the highest point seen of the target's nearest blob, the arm extends
    only to a reach its points say is clear, and the base steps forward only while the corridor
    ahead is free for more than a step. Gripper geometry is the robot's
    (``vilabot_warp.robot.arm``).
    """

    def __init__(self, num_envs: int, channels: tuple[str, ...], action_names: tuple[str, ...],
                 intrinsics: CameraIntrinsics):
        for c in ("target_receptacle", "person"):
            if c not in channels:
                raise UserError(f"PlaceController needs the {c!r} channel (the skill has {channels})")
        need = ("release", "turn_left", "turn_right", "lift_up", "extend")
        missing = [a for a in need if a not in action_names]
        if missing:
            raise UserError(f"PlaceController needs actions {missing}; the skill has {action_names}")
        self.rec_ch = channels.index("target_receptacle")
        self.person_ch = channels.index("person")
        self.actions = {a: i for i, a in enumerate(action_names)}
        self.intrinsics = intrinsics
        self.num_envs = num_envs
        self.last_turns = np.zeros((num_envs, 2), np.int64)  # the last two turn codes (0: none)

    def reset(self, env_ids) -> None:
        ids = env_id_array(env_ids)
        self.last_turns[ids] = 0

    def act(self, obs) -> torch.Tensor:
        image = obs["image"].detach().cpu().numpy()
        prop = read_proprio(obs["proprio"])
        n = image.shape[0]
        cams = np.stack([prop["xy"][:, 0], prop["xy"][:, 1], np.full(n, CAMERA_HEIGHT_M),
                         prop["yaw"] + prop["pan"], prop["tilt"]], axis=1).astype(np.float32)
        points = unproject(image[:, 0].astype(np.float32), cams, self.intrinsics)
        out = np.array([self._decide(e, image[e], points[e], prop) for e in range(n)], np.int64)
        for e, a in enumerate(out):
            turn = 1 if a == self.actions["turn_left"] else 2 if a == self.actions["turn_right"] else 0
            self.last_turns[e] = (self.last_turns[e, 1], turn)
        return torch.as_tensor(out, dtype=torch.long)

    def _decide(self, e, image, points, prop) -> int:
        from vilabot_warp.robot import arm

        A = self.actions
        valid = image[0] > 0
        rec = (image[1 + self.rec_ch] > 0.5) & valid
        person = (image[1 + self.person_ch] > 0.5) & valid
        to_person = not rec.any()
        xy, yaw = prop["xy"][e], prop["yaw"][e]
        _, blob = nearest_blob(person if to_person else rec, points, xy)
        if len(blob) == 0:
            return A["tilt_down"] if "tilt_down" in A and prop["tilt"][e] > np.deg2rad(-50) else A["turn_left"]
        fwd = np.array([np.cos(yaw), np.sin(yaw)])
        left = np.array([-fwd[1], fwd[0]])
        centre = blob[:, :2].mean(axis=0)
        act = pp.turn_toward(yaw, float(np.arctan2(centre[1] - xy[1], centre[0] - xy[0])), 0.6 * TURN_STEP_RAD)
        # The centroid of a big receptacle's visible part moves as the view turns: a left-right
        # flip means it is straight enough ahead.
        flipped = set(self.last_turns[e]) == {1, 2}
        if act != pp.STOP and prop["extension"][e] < 1e-6 and not flipped:
            return A[_NAV_NAMES[act]]  # turn only with the arm in: a turn sweeps it sideways
        rel = blob[:, :2] - xy
        along, side = rel @ fwd, np.abs(rel @ left)
        ahead = side < 0.1  # the part of the target on the arm's line (a gripper's width)
        if not ahead.any():
            ahead = side <= side.min() + 0.05
        near, far = float(along[ahead].min()), float(along[ahead].max())
        lift, ext = float(prop["lift"][e]), float(prop["extension"][e])
        reach_now = arm.ARM_ROOT_FORWARD_M + ext + arm.GRIPPER_LENGTH_M
        if to_person:
            # Hand over at chest height, reaching no farther than needed to be within 0.4 m of
            # their centre (estimated 0.1 m behind the centroid of what is seen): their box
            # reaches out past the surface seen at that height (arms, knees).
            dist = float(np.linalg.norm(centre - xy)) + 0.1
            want_lift, want_reach = 0.9, min(dist - 0.4, near - 0.08)
        else:
            # Clear the highest part seen (a backrest, a rim), then over the top past the edge.
            want_lift = min(float(blob[:, 2].max()) + 0.12, arm.LIFT_MAX_M)
            want_reach = min(near + 0.15, 0.5 * (near + far))
        can_reach = arm.ARM_ROOT_FORWARD_M + arm.ARM_EXTENSION_MAX_M + arm.GRIPPER_LENGTH_M
        if want_reach > can_reach and ext < 1e-6 and "move_forward" in A:
            # Too far for the arm: step closer, but only with a step and a margin free ahead.
            obstacle = points[valid & (points[..., 2] < 1.45)]
            obstacle = obstacle[np.isfinite(obstacle[:, 0])]
            orel = obstacle[:, :2] - xy
            corridor = np.abs(orel @ left) < 0.22
            clear = float((orel[corridor] @ fwd).min()) if corridor.any() else np.inf
            if clear > 0.17 + FORWARD_STEP_M + 0.1:
                return A["move_forward"]
        if abs(lift - want_lift) > 0.06 and ext < 1e-6:
            if lift < want_lift:
                return A["lift_up"]
            if "lift_down" in A:
                return A["lift_down"]
        if reach_now + arm.EXTEND_STEP_M <= want_reach + 0.05 and ext < arm.ARM_EXTENSION_MAX_M - 1e-3:
            return A["extend"]
        return A["release"]


#: Skill name -> (controller class, extra keyword arguments).
NAV_CONTROLLERS = {
    "find_per": FindPersonController,
    "find_obj": FindObjectController,
    "find_tar": FindTargetController,
}
SCRIPTED = {
    "pick_obj": {"target_channel": "goal_object", "terminal": "grasp", "reach_m": 0.7},
}


def make_controller(skill: str, num_envs: int, channels, action_names, intrinsics: CameraIntrinsics,
                    terminal_action: str | None = None):
    """The heuristic controller of ``skill`` for a batch of ``num_envs``."""
    if skill in NAV_CONTROLLERS:
        return NAV_CONTROLLERS[skill](num_envs, tuple(channels), tuple(action_names), intrinsics)
    if skill == "place_obj":
        return PlaceController(num_envs, tuple(channels), tuple(action_names), intrinsics)
    if skill == "gaze_at_obj":
        return GazeController(num_envs, tuple(channels), tuple(action_names), intrinsics,
                              terminal=terminal_action or "stop")
    if skill in SCRIPTED:
        kw = dict(SCRIPTED[skill])
        if terminal_action is not None:
            kw["terminal"] = terminal_action
        return ScriptedImageController(num_envs, tuple(channels), tuple(action_names), intrinsics, **kw)
    raise UserError(f"no heuristic controller for skill {skill!r}; known: "
                    f"{sorted([*NAV_CONTROLLERS, *SCRIPTED, 'gaze_at_obj', 'place_obj'])}")
