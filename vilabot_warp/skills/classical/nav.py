"""The navigation controller the three Find* skills share: map, explore, approach, stop.

Per env it keeps a top-down semantic map (``SemanticMap``, Warp kernels) of the episode so far,
explores the nearest frontier by geodesic distance until the target is seen, then walks the
shortest path on the inflated obstacle map to a stand-off spot and stops facing the target.
Subclasses (``find_person``, ``find_object``, ``find_target``) say which map cells are the
target. It reads only the observation (``Observation``): no privileged map or goal position.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field

import numpy as np
import torch
from scipy import ndimage

from vilabot_warp.conventions import FORWARD_STEP_M, TURN_STEP_RAD, wrap_angle
from vilabot_warp.sensors.types import CameraIntrinsics
from vilabot_warp.skills.classical import path_planning as pp
from vilabot_warp.skills.classical.frontier import crop_box, frontier_mask
from vilabot_warp.skills.classical.observation import ForwardMemory, Observation
from vilabot_warp.skills.classical.protocol import (
    action_array,
    env_id_array,
    require_actions,
    require_channels,
)
from vilabot_warp.skills.classical.semantic_map import MapConfig, SemanticMap

#: Names of the controller's own navigation actions, in ``path_planning``'s code order.
NAV_NAMES = ("stop", "move_forward", "turn_left", "turn_right")

#: ``NavController.stop_reason`` codes: why the last ``stop`` was chosen (0 while none was).
STOP_AT_TARGET = 1  # the seen target is close and faced
STOP_EXHAUSTED = 2  # nothing reachable is left to explore (even after recoveries): the search gave up

_APPROACH, _EXPLORE = 1, 2  # path modes: what a cached path leads to


@dataclass(frozen=True)
class NavConfig:
    """Attributes:
    map: the semantic map's configuration.
    cluster_m: target cells within this of the nearest target cell form the target, m.
    approach_centre: measure approach and stop distances to the target cluster's centroid
        (FindPer: success is to the person's centre) instead of to its nearest cell.
    inflate_m: obstacles grown by this for planning (base radius plus a margin), m.
    tight_inflate_m: when no spot near the target, or no frontier, can be reached at
        ``inflate_m``, plan again with obstacles grown by only this (the base radius and a few
        mm): the narrow passages between furniture that the base still fits through, m.
    lookahead_m: how far along the path the next waypoint lies, m.
    approach_m: stand-off from the target's nearest observed cell the robot walks to, m.
    stop_m: stop once the nearest target cell is this close (and the target is faced), m.
    face_tol_rad: the target centroid's bearing must be this close to the camera heading, rad.
    heading_tol_rad: walk toward a waypoint once the base heading is this close to it, rad.
    initial_spin_steps: turns in place at the start, to map the surroundings.
    exhausted_turns: with no reachable frontier left, turn this many times before giving up.
    plan_margin_cells: the planning window is the seen area plus this margin.
    replan_every: a path is followed for at most this many steps before planning again (a bump
        or a change of goal kind replans at once).
    arrive_m: a goal cell this close (geodesically) counts as reached, m.
    visit_radius_m: frontier within this of a reached frontier goal is struck off, m.
    inspect_range_m, inspect_fov_frac: an inspect-channel cell within ``inspect_range_m`` (m) and
        within ``inspect_fov_frac`` of the camera's half horizontal field of view of its heading
        counts as looked at.
    inspect_stand_m: where to stand to look at an inspect-channel cell, m from it.
    bump_move_m: a forward step that moved the base less than this hit something, m.
    bump_ahead_m, bump_side_m: the box marked as obstacle after a bump: [start, stop) ahead of
        and [start, stop) to the left of the base centre, sampled every map cell, m (the side's
        stop lies a hair past 0.15 so that 0.15 is included).
    max_recoveries: with no reachable frontier left, first distrust the map this many times: forget
        the obstacle, explored and bump cells within ``recover_radius_m`` (m) of the robot and look
        around again (``initial_spin_steps`` turns). A person who walked past leaves a trail of
        obstacle cells, and bumps against what the camera cannot see (a person's legs below the
        view) box the robot in: in the composed V2.1 run (110 episodes) 26 of the 34 FindObj
        failures were such traps (22 bump marks, 4 a person's trail), most ended by
        STOP_EXHAUSTED within 150 steps of the stage start.
    verify_stop_px: 0, or a stop at the target needs at least this many pixels of the first mapped
        channel (the person, the goal object, the target receptacle) in the frame it is made in;
        with fewer, the target cells within ``verify_reject_m`` (m) of the robot are struck off
        for the episode and the search goes on. The map keeps every frame's labels, so with a
        segmenter one frame's false detection is a target; looked at again from the stop, it is
        often gone (FindPer with pred: 27.3% -> 54.5% at 10 px, 63.6% at 318 px, README
        "Perception"). ``skill_eval.make_policy`` sets it with ``--seg pred`` only (gt labels do
        not err), per skill (``skill_eval.PRED_VERIFY_STOP_PX``, ``eval.stop_frames``).
    min_label_share: 0, or a mapped cell counts as its channel's only where at least this share
        of the points that fell in it over the episode were labelled so (``MapConfig.count_labels``,
        switched on with it). The map otherwise keeps any cell one frame labelled: with a
        segmenter that splits a piece of furniture between near twins from view to view, the
        twin it labelled the target in a few views was a target for good.
    label_share_channels: the mapped channels ``min_label_share`` holds to (None: all of them).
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
    heading_tol_rad: float = 0.6 * TURN_STEP_RAD
    initial_spin_steps: int = 36
    exhausted_turns: int = 36
    plan_margin_cells: int = 20
    replan_every: int = 4
    arrive_m: float = 0.2
    visit_radius_m: float = 0.8
    inspect_range_m: float = 1.3
    inspect_fov_frac: float = 0.8
    inspect_stand_m: float = 0.9
    bump_move_m: float = 0.5 * FORWARD_STEP_M
    bump_ahead_m: tuple[float, float] = (0.20, 0.36)
    bump_side_m: tuple[float, float] = (-0.15, 0.151)
    max_recoveries: int = 3
    recover_radius_m: float = 1.5
    verify_stop_px: int = 0
    verify_reject_m: float = 1.5
    min_label_share: float = 0.0
    label_share_channels: tuple[str, ...] | None = None


class NavController:
    """Map, explore, approach, stop: the shared machinery of the three Find* skills.

    Subclasses name the channels they map (``mapped_channels``) and say which map cells are the
    target (``target_cells``).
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
        require_channels(type(self).__name__, self.mapped_channels, channels)
        actions = require_actions(type(self).__name__, NAV_NAMES, action_names)
        self.num_envs = num_envs
        self.channels = tuple(channels)
        self.channel_index = {c: self.mapped_channels.index(c) for c in self.mapped_channels}
        held = self.mapped_channels if config.label_share_channels is None else config.label_share_channels
        require_channels(type(self).__name__, tuple(held), self.mapped_channels)
        self._share_rows = np.array([self.channel_index[c] for c in held], np.int64)  # held to min_label_share
        self.action_index = np.array([actions[a] for a in NAV_NAMES], np.int64)
        # Skill action index -> path_planning code (-1: an action the controller never takes).
        self.code_of = np.full(len(action_names), -1, np.int64)
        self.code_of[self.action_index] = np.arange(len(NAV_NAMES))
        self.intrinsics = intrinsics
        self.config = config
        map_config = dataclasses.replace(config.map, count_labels=True) if config.min_label_share > 0 else config.map
        self.map = SemanticMap(num_envs, len(self.mapped_channels), intrinsics, map_config)
        g = config.map.size_cells
        self.bumps = np.zeros((num_envs, g, g), bool)
        self.visited = np.zeros((num_envs, g, g), bool)
        self.inspected = np.zeros((num_envs, g, g), bool)
        self.rejected = np.zeros((num_envs, g, g), bool)  # target cells a stop's frame did not bear out
        self.frame_px = np.zeros(num_envs, np.int64)  # the first mapped channel's pixels in this frame
        self.steps = np.zeros(num_envs, np.int64)
        self.memory = ForwardMemory(num_envs, pp.MOVE_FORWARD)  # in path_planning's action codes
        self.bumped = np.zeros(num_envs, bool)
        self.inflate_cells = round(config.inflate_m / config.map.cell_m)
        self._inflate_disk = pp.disk(self.inflate_cells)
        self._tight_disk = pp.disk(config.tight_inflate_m / config.map.cell_m)
        self._visit_disk = pp.disk(round(config.visit_radius_m / config.map.cell_m))
        self.no_frontier = np.zeros(num_envs, np.int64)
        self.recoveries = np.zeros(num_envs, np.int64)
        self.spin_until = np.full(num_envs, config.initial_spin_steps, np.int64)  # turn in place while steps < this
        self._robot_disk = pp.disk(config.map.robot_radius_m / config.map.cell_m)
        self.stop_reason = np.zeros(num_envs, np.int8)
        # The last planned path per env (global cells, robot first) and when it was planned:
        # followed for a few steps between plans (planning is the controller's main cost).
        self.path: list[np.ndarray | None] = [None] * num_envs
        self.path_step = np.zeros(num_envs, np.int64)
        self.path_mode = np.zeros(num_envs, np.int64)
        self._scratch = pp.DijkstraScratch()  # the planner's work arrays, reused by every plan

    def reset(self, env_ids) -> None:
        ids = env_id_array(env_ids)
        self.map.reset(ids)
        self.bumps[ids] = False
        self.visited[ids] = False
        self.inspected[ids] = False
        self.rejected[ids] = False
        self.steps[ids] = 0
        self.no_frontier[ids] = 0
        self.recoveries[ids] = 0
        self.spin_until[ids] = self.config.initial_spin_steps
        self.stop_reason[ids] = 0
        self.memory.reset(ids)
        for i in ids:
            self.path[int(i)] = None

    # -- what subclasses decide -------------------------------------------------------------

    def target_cells(self, env: int, semantic: np.ndarray) -> np.ndarray:
        """(G, G) bool map cells of the thing to reach in env ``env`` (``semantic`` (C, G, G),
        the ``mapped_channels`` in order)."""
        raise NotImplementedError

    # -- the loop ---------------------------------------------------------------------------

    def act(self, obs, active=None) -> torch.Tensor:
        """(N,) actions; envs where ``active`` (N,) bool is False get turn_left without any planning
        (an evaluator's envs that have run their share of episodes)."""
        ob = Observation.from_obs(obs, self.channels, self.intrinsics)
        n = ob.num_envs
        active = np.ones(n, bool) if active is None else np.asarray(active, bool)
        self._note_bumps(ob)
        self._clear_footprint_bumps(ob, active)
        masks = ob.stack(self.mapped_channels)
        self.map.update(ob.depth, masks, ob.camera, active)
        if self.config.verify_stop_px:  # only a stop that is looked at again reads it
            self.frame_px[:] = masks[:, 0].reshape(n, -1).sum(1)
        # The layers hold only 0 and 1, so a bool view reads them without copying every env's
        # 480^2 cells each step (the copies were 4% of a composed run); nothing below writes them.
        obstacle = self.map.obstacle.numpy().view(np.bool_)
        explored = self.map.explored.numpy().view(np.bool_)
        semantic = self.map.semantic.numpy().view(np.bool_)
        share = self.config.min_label_share
        if share > 0:
            point_hits, label_hits = self.map.point_hits.numpy(), self.map.label_hits.numpy()
        actions = np.full(n, pp.TURN_LEFT, np.int64)
        g = self.config.map.size_cells
        for e in (int(i) for i in np.flatnonzero(active)):
            robot_rc = tuple(int(v) for v in self.map.world_to_cell(ob.xy[e]))
            # Everything below works in a window: the seen area plus a margin (a 480^2 map is
            # mostly unseen; the window keeps planning at a few ms).
            rows, cols = crop_box([explored[e]], [robot_rc], self.config.plan_margin_cells, (g, g))
            win = _Window(rows, cols, self.map)
            blocked = (obstacle[e] | self.bumps[e])[rows, cols]
            labelled = semantic[e][:, rows, cols]
            if share > 0:  # only the cells enough of whose points were labelled so
                k = self._share_rows
                labelled = labelled.copy()
                labelled[k] &= label_hits[e][:, rows, cols][k] >= share * point_hits[e][None, rows, cols]
            actions[e] = self._decide(e, win, blocked, explored[e][rows, cols], labelled,
                                      ob.xy[e], ob.cam_yaw[e], ob.yaw[e])
        self.memory.record(actions, ob.xy, active)
        self.steps[active] += 1
        return torch.as_tensor(self.action_index[actions], dtype=torch.long)

    def taken(self, actions) -> None:
        """The actions (N,) the env executed after the last ``act`` (see ``Controller``): a forward
        step is then tested for a bump only where one was taken."""
        self.memory.last_action[:] = self.code_of[action_array(actions)]

    def _note_bumps(self, ob: Observation) -> None:
        """A forward step that barely moved hit something the map missed: mark it in front."""
        cfg = self.config
        hit = self.memory.stalled(ob.xy, cfg.bump_move_m)
        self.bumped = hit
        cell = cfg.map.cell_m
        for e in np.flatnonzero(hit):
            yaw = ob.yaw[e]
            fwd = np.array([np.cos(yaw), np.sin(yaw)])
            left = np.array([-fwd[1], fwd[0]])
            pts = [ob.xy[e] + a * fwd + b * left for a in np.arange(*cfg.bump_ahead_m, cell)
                   for b in np.arange(*cfg.bump_side_m, cell)]
            rc = self.map.world_to_cell(np.array(pts))
            g = cfg.map.size_cells
            ok = (rc >= 0).all(1) & (rc < g).all(1)
            self.bumps[e, rc[ok, 0], rc[ok, 1]] = True

    def _clear_footprint_bumps(self, ob: Observation, active) -> None:
        """The base stands on free floor: no bump mark lies under it (the map's obstacle layer is
        cleared there too). Bump boxes placed ahead of a stalled step are coarse; without this a
        robot that slid on beside one stands inside marks that wall it in."""
        k = self._robot_disk.shape[0] // 2
        g = self.config.map.size_cells
        for e in np.flatnonzero(active):
            r, c = (int(v) for v in self.map.world_to_cell(ob.xy[e]))
            r0, r1, c0, c1 = max(0, r - k), min(g, r + k + 1), max(0, c - k), min(g, c + k + 1)
            disk = self._robot_disk[r0 - r + k:r1 - r + k, c0 - c + k:c1 - c + k]
            self.bumps[e, r0:r1, c0:c1] &= ~disk

    def _recover(self, e: int, xy) -> None:
        """Forget the map around env ``e``'s robot (obstacle, explored and bump cells within
        ``recover_radius_m``) and look around again: see ``NavConfig.max_recoveries``."""
        cfg = self.config
        rc = self.map.world_to_cell(xy)
        g = cfg.map.size_cells
        rr, cc = np.ogrid[:g, :g]
        near = (rr - rc[0]) ** 2 + (cc - rc[1]) ** 2 <= (cfg.recover_radius_m / cfg.map.cell_m) ** 2
        self.map.clear_cells(e, near)
        self.bumps[e] &= ~near
        self.recoveries[e] += 1
        self.no_frontier[e] = 0
        self.spin_until[e] = self.steps[e] + cfg.initial_spin_steps
        self.path[e] = None

    def _decide(self, e, win, obstacle, explored, semantic, xy, cam_yaw, base_yaw) -> int:
        """One action (a ``path_planning`` code) for env ``e``; the maps are the window ``win``'s crops."""
        robot_rc = win.cell_of(xy)
        target = self.target_cells(e, semantic)
        if self.config.verify_stop_px:
            target = target & ~self.rejected[e][win.rows, win.cols]
        mode = _APPROACH if target.any() else _EXPLORE
        if mode == _EXPLORE or self._target_far(win, target, xy):
            act = self._follow_cached(e, mode, xy, base_yaw)
            if act is not None:
                return act
        plan = None
        if mode == _APPROACH:
            plan = self._plan(obstacle, robot_rc)
            act = self._approach(e, win, plan, target, xy, cam_yaw, base_yaw)
            if act is None:
                act = self._approach(e, win, self._plan(obstacle, robot_rc, tight=True), target, xy, cam_yaw,
                                     base_yaw)
            if act is not None:
                return act
        # Explore: the target is not seen yet (or no spot near it can be reached).
        return self._explore(e, win, obstacle, explored, semantic, xy, cam_yaw, base_yaw, plan)

    def _explore(self, e, win, obstacle, explored, semantic, xy, cam_yaw, base_yaw, plan) -> int:
        """Head for the nearest reachable frontier (or stand-off spot of a receptacle not yet
        looked at); ``plan``: the window's plan at ``inflate_m`` when already made, else None."""
        cfg = self.config
        cell = cfg.map.cell_m
        visited = self.visited[e][win.rows, win.cols]  # views: writes go to the env's layers
        robot_rc = win.cell_of(xy)
        if self.steps[e] < self.spin_until[e]:
            return pp.TURN_LEFT
        frontier = frontier_mask(explored, obstacle) & ~visited
        pending = None
        if self.inspect_channel is not None:
            pending = self._mark_inspected(e, win, semantic, xy, cam_yaw)
            if pending.any():
                stand = pp.within(pending, cfg.inspect_stand_m, cell)
                frontier = frontier | (stand & ~obstacle & ~visited)
        # Only the nearest candidate matters here: the search stops once it is found (the same
        # goal, distance and path as a full search; see ``grid_dijkstra``'s ``stop_at``).
        plan = plan or self._plan(obstacle, robot_rc, stop_at=frontier)
        dist = plan[1]
        cand = frontier & np.isfinite(dist)
        if not cand.any():
            plan = self._plan(obstacle, robot_rc, tight=True, stop_at=frontier)
            dist = plan[1]
            cand = frontier & np.isfinite(dist)
        if not cand.any() and self.recoveries[e] < cfg.max_recoveries:
            self._recover(e, xy)
            return pp.TURN_LEFT
        if not cand.any():
            visited |= frontier
            self.no_frontier[e] += 1
            # Nothing left to explore: look around once more, then give up.
            if self.no_frontier[e] < cfg.exhausted_turns:
                return pp.TURN_LEFT
            self.stop_reason[e] = STOP_EXHAUSTED
            return pp.STOP
        goal = np.unravel_index(np.argmin(np.where(cand, dist, np.inf)), dist.shape)
        if pending is not None and pending.any() and dist[goal] * cell < cfg.arrive_m:
            act = self._face_pending(win, pending, xy, cam_yaw)
            if act is not None:
                return act
        if dist[goal] * cell < cfg.arrive_m:
            # Arrived at a frontier: strike off the frontier around here and move on.
            mark = np.zeros(dist.shape, bool)
            mark[goal] = True
            visited |= pp.dilate(mark, self._visit_disk)
            return pp.TURN_LEFT
        return self._step_to(goal, plan, win, xy, base_yaw, e, _EXPLORE)

    def _face_pending(self, win, pending, xy, cam_yaw) -> int | None:
        """At a stand-off spot of a receptacle not yet looked at: a turn toward its nearest part,
        or None when it is faced already (or not near)."""
        cfg = self.config
        pts = win.xy_of(np.argwhere(pending))
        d = np.linalg.norm(pts - xy, axis=1)
        if d.min() <= cfg.inspect_stand_m + 0.3:
            c = pts[d <= d.min() + 0.3].mean(axis=0)
            act = pp.turn_toward(cam_yaw, np.arctan2(c[1] - xy[1], c[0] - xy[0]), cfg.face_tol_rad)
            if act != pp.STOP:
                return act
        return None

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
            return self._face_or_stop(e, cam_yaw, bearing, win, target, xy)
        # Stand-off spots: reachable cells within approach_m of the target, else the reachable
        # cells nearest to it (a deep counter keeps the base farther away).
        reach = np.isfinite(dist)
        best = goal_dist[reach].min()
        if best > cfg.approach_m + 0.4:
            return None
        spots = reach & (goal_dist <= max(cfg.approach_m, best + 0.1))
        goal = np.unravel_index(np.argmin(np.where(spots, dist, np.inf)), dist.shape)
        if dist[goal] * cfg.map.cell_m <= cfg.arrive_m:
            return self._face_or_stop(e, cam_yaw, bearing, win, target, xy)
        return self._step_to(goal, plan, win, xy, base_yaw, e, _APPROACH)

    def _face_or_stop(self, e, cam_yaw, bearing, win, target, xy) -> int:
        """Turn toward ``bearing``; once faced, stop (and note why), or, where the frame does not
        bear the target out (``verify_stop_px``), strike off its cells near the robot and turn on."""
        act = pp.turn_toward(cam_yaw, bearing, self.config.face_tol_rad)
        if act == pp.STOP and self.config.verify_stop_px and self.frame_px[e] < self.config.verify_stop_px:
            rc = np.argwhere(target)
            near = np.linalg.norm(win.xy_of(rc) - xy, axis=1) <= self.config.verify_reject_m
            self.rejected[e][win.rows, win.cols][rc[near, 0], rc[near, 1]] = True
            self.path[e] = None
            return pp.TURN_LEFT
        if act == pp.STOP:
            self.stop_reason[e] = STOP_AT_TARGET
        return act

    def _mark_inspected(self, e, win, semantic, xy, cam_yaw) -> np.ndarray:
        """Strike off the inspect-channel cells in view and close; return those still pending."""
        cfg = self.config
        inspected = self.inspected[e][win.rows, win.cols]
        pending = semantic[self.channel_index[self.inspect_channel]] & ~inspected
        rc = np.argwhere(pending)
        if len(rc):
            rel = win.xy_of(rc) - xy
            d = np.linalg.norm(rel, axis=1)
            bearing = wrap_angle(np.arctan2(rel[:, 1], rel[:, 0]) - cam_yaw)
            half_fov = 0.5 * np.deg2rad(self.intrinsics.hfov_deg)
            seen = (d <= cfg.inspect_range_m) & (np.abs(bearing) <= cfg.inspect_fov_frac * half_fov)
            inspected[rc[seen, 0], rc[seen, 1]] = True
            pending[rc[seen, 0], rc[seen, 1]] = False
        return pending

    def _plan(self, obstacle, robot_rc, tight: bool = False, stop_at=None):
        """Geodesic distance from the robot over the inflated map of the window (grown by
        ``tight_inflate_m`` instead of ``inflate_m`` when ``tight``); with ``stop_at``, only as
        far as the nearest of those cells (``pp.grid_dijkstra``).

        Returns its free mask, distances (cells, inf where unreachable) and each cell's next step
        back toward the robot.
        """
        structure = self._tight_disk if tight else self._inflate_disk
        free = ~pp.dilate(obstacle, structure)
        rr, cc = robot_rc
        # The robot stands where it is: keep the cells around it enterable so it can leave.
        k = structure.shape[0] // 2
        r0, r1 = max(0, rr - k), min(free.shape[0], rr + k + 1)
        c0, c1 = max(0, cc - k), min(free.shape[1], cc + k + 1)
        free[r0:r1, c0:c1] |= ~obstacle[r0:r1, c0:c1]
        src = np.zeros_like(free)
        src[rr, cc] = free[rr, cc] = True
        dist, nxt = pp.grid_dijkstra(free, src, stop_at=stop_at, scratch=self._scratch)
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
        return pp.heading_action(base_yaw, xy, pts[j], cfg.heading_tol_rad)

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
        return pp.heading_action(base_yaw, xy, win.xy_of(way), self.config.heading_tol_rad)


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
