"""The learned skills' memory: the robot's own semantic map, handed over as an egocentric crop.

A reactive CNN on one image cannot explore a home (it forgets where it has been), so the policy
gets what the classical skills keep: a top-down map built from its own depth, segmentation and
pose (``SemanticMap``, the same Warp kernels, batched), nothing privileged. Per env and step,
``EgoMapMemory.observe(obs)`` returns

- ``egomap`` (N, K, S, S) float32: an S x S crop of ``crop_cell_m`` cells centred on the robot and
  turned to its heading (row 0 is ahead, column 0 to the left). Layers, in order: obstacle
  (with the places a forward step stalled), explored, the robot's trail, one per semantic
  channel, with ``inspect_channel`` that channel's cells not yet looked at, and with ``fields``
  the map's geodesic distance (m / ``field_scale_m``, clipped to 1;
  1 where unreachable) to the nearest frontier and to the nearest free cell within
  ``goal_radius_m`` of each semantic channel's cells. With ``visit_radius_m`` a frontier the
  robot has reached is struck off (every frontier cell within that radius of where it stood),
  as the classical explorer strikes off its goals: some frontiers stay open however close the
  robot comes (a pocket no ray reaches), and a field that still points at one sends the robot
  back to where it stands. The fields are computed from the map alone,
  as the classical skills compute their plans from theirs, every ``field_every`` steps.
- ``memory`` (N, A + 3 [+ B (1 + C)] [+ 8] [+ 7] [+ 6] [+ 19 or 21] [+ 14], B = 3, +1 with ``bearing_turns``, +1 with ``walk_band_rad``) float32: the last action one-hot (A actions, plus "none" at
  an episode start; zeros without ``last_action``), steps so far / ``max_steps``, whether the last forward step stalled, and with
  ``waypoint_m`` for each field the bearing of the point ``waypoint_m`` down its steepest descent
  from the robot, relative to the base heading, as (cos, sin, 1) (0, 0, 0 where the field does not
  reach the robot). The classical explorer turns toward such a look-ahead point on its path and
  walks once it is within 6 degrees of ahead; the crop alone resolves that bearing to about one
  0.1 m cell at 0.75 m (8 degrees), so a student reading only the crop confuses "forward" with
  a turn and swings left and right around its path. With ``bearing_turns`` each field's entry
  gains a fourth value, the bearing in 10-degree turns clipped to +-3 (0 where unreachable):
  the walk-or-turn boundary (6 degrees) is then 0.6 of a unit, not a change of 0.1 in a sine that
  a network fed a few thousand map features beside it did not resolve (students of the field
  teacher turned where it walked on 83-87% of its walking states within 5 degrees of ahead).
  With ``walk_band_rad`` each entry gains one more value, the side of that bearing: 0 within the
  band of ahead, +1 left, -1 right (the classical explorer's walk-or-turn test, made from the
  same bearing).
  With ``target_channel`` 8 values follow: where the target is on the map (``target_summary``:
  seen, nearest and centre distances, the centre's bearing as cos, sin, turns and side, and the
  target field's distance at the robot). With ``inspect_summary`` 7 more: where the nearest
  inspect-channel cells not looked at yet are (``pending_summary``: seen, nearest and centre
  distances, the centre's bearing as cos, sin, turns and side). With ``decision_flags`` 6 more:
  the field teacher's tests, decided (spinning; the target near, inside its region, its side;
  the receptacle cells still to look at near, their side). With ``aim_summary`` 19 more (21 with
  ``aim_sidestep_m``: the side step under way, its turn):
  GazeAtObj's aim features (``aim.py``). With ``place_summary`` 14 more: the classical PlaceObj's
  tests, decided (``place.py``).
- ``view`` (N, 1 + C, h, w) float32 (``view_size`` set): the image, average-pooled, depth / 5 m.

``commit(actions)`` tells it the action taken; ``reset(env_ids)`` starts episodes afresh.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np
import torch
import torch.nn.functional as F
from scipy import ndimage
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import dijkstra
from tensordict import TensorDict

from vilabot_warp.conventions import CAMERA_HEIGHT_M, TURN_STEP_RAD, band_side, wrap_angle
from vilabot_warp.errors import UserError
from vilabot_warp.sensors.types import CameraIntrinsics
from vilabot_warp.skills.classical.frontier import frontier_mask
from vilabot_warp.skills.classical.path_planning import within
from vilabot_warp.skills.classical.semantic_map import MapConfig, SemanticMap, unproject
from vilabot_warp.skills.learned.aim import AimMemory
from vilabot_warp.skills.learned.place import PlaceMemory


@dataclass(frozen=True)
class MemoryConfig:
    """Attributes:
    crop_cells: S, the egocentric crop is S x S cells.
    crop_cell_m: its cell size, m.
    fields: add the geodesic distance layers (navigation skills).
    field_window_cells: the fields are computed in a window of this many 0.1 m cells around the
        robot (the map beyond it is not planned over).
    field_every: recompute the fields every this many steps (they live in the map frame, so the
        crop stays right as the robot moves in between).
    field_scale_m: distances are divided by this and clipped to 1.
    goal_radius_m: a semantic channel's field counts free cells within this of its cells as goal.
    inflate_cells: obstacles grow by this many 0.1 m cells for the fields (the robot's radius).
    tight_inflate_cells: a field that does not reach the robot with ``inflate_cells`` is planned
        again with obstacles grown by only this many cells (0: never, the memory of the checkpoints
        trained before it). The classical explorer does the same (``NavConfig.tight_inflate_m``):
        a doorway or a gap between furniture the base fits through can close at the full
        clearance on the memory's 0.1 m cells, and a field teacher on a val home then walked an
        11.8 m detour to a person 1.9 m away, lost every route and gave up (the classical
        FindPer found them in 38 steps).
    view_size: (w, h) of the pooled image group, or None for none.
    max_steps: the step count is given as a fraction of this.
    bump_move_m: a forward step that moved less than this stalled: the cells ahead are marked.
    visit_radius_m: once the robot stands within ``arrive_m`` of a frontier (by the frontier
        field), the frontier cells within this of it no longer count (m; 0: never struck off,
        the memory of the checkpoints trained before it).
    arrive_m: see ``visit_radius_m``, m.
    waypoint_m: add each field's look-ahead bearing to ``memory`` (m down the descent; 0: none,
        the memory of the checkpoints trained before it).
    bearing_turns: add each look-ahead bearing in 10-degree turns, clipped to +-3 (see the
        module docstring; False: not, the memory of the checkpoints trained before it).
    inspect_channel: a semantic channel whose cells must be looked at from close by before the
        search gives up on them (FindObj's start receptacles: a small object on one shows only from
        near); the free cells within ``inspect_stand_m`` of its cells not yet looked at join the
        frontier field's goals, as the classical explorer's stand-off spots join its frontier.
        None: off (the memory of the checkpoints trained before it).
    inspect_range_m, inspect_fov_frac: a cell counts as looked at once it lies within
        ``inspect_range_m`` (m) and within ``inspect_fov_frac`` of the camera's half horizontal
        field of view of its heading (the classical explorer's figures).
    inspect_stand_m: see ``inspect_channel``, m.
    walk_band_rad: add each look-ahead bearing's side: 0 within this of ahead (walk), +1 left of
        it, -1 right of it (0 where unreachable; the reached flag tells the two apart). The
        field teacher walks within the same band (``FieldTeacherConfig.heading_tol_rad``); a
        student fed only the bearing still turned where it walked on most of its states within
        10 degrees of ahead (FindObj at 60 DAgger iterations: 1 in 3), so the boundary is given
        as the classical explorer has it. 0: off (the memory of the checkpoints trained before it).
    goal_on: (channel, support): the channel's field counts only its cells within ``goal_on_m``
        of a ``support`` cell (FindObj: a goal object on a start receptacle, the only one that
        ends the search). Without it the goal field's reached flag and bearing also point at
        goal objects elsewhere, which the teacher ignores, and its student could not tell when
        to follow that field. None: off (the memory of the checkpoints trained before it).
    goal_on_m: see ``goal_on``, m.
    target_channel: add where the skill's target is to ``memory``, as the field teacher and the
        classical Find skills reckon it from the map (see ``target_summary``): whether its cells
        are mapped, the distance to the nearest (m) and to the centre of those within
        ``target_cluster_m`` of it (m), that centre's bearing from the base heading (cos, sin,
        turns, side of ``walk_band_rad``) and the target field's distance at the robot (m, 0 inside
        its goal region). The teacher's stop, face and close-in rules test these; from the
        egomap alone a student read them to a cell at best (the field's 0.05 m "inside" test is
        0.006 of its unit) and disagreed with it on half of those states (FindPer, 90 DAgger
        iterations, 8 train homes). None: off (the memory of the checkpoints trained before it).
    target_cluster_m: see ``target_channel``, m.
    inspect_summary: add where the nearest cells still to be looked at are (with
        ``inspect_channel``; see ``pending_summary``): whether any are mapped, the distance to the
        nearest (m) and to the centre of those within ``inspect_cluster_m`` of it (m), that
        centre's bearing from the base heading (cos, sin, turns, side). The field teacher turns
        to that centre when it stands within ``inspect_stand_m`` + ``inspect_cluster_m`` of it;
        a FindObj student reading those cells from the egomap's layer alone agreed with that
        turn on 3 of 16 states (60 DAgger iterations, 8 train homes it had not trained on).
        False: off (the memory of the checkpoints trained before it).
    inspect_cluster_m: see ``inspect_summary``, m.
    inspect_face_nearest: the point ``pending_summary`` gives to face is the nearest cell still to
        be looked at, not the centre of the cells within ``inspect_cluster_m`` of it. Why: a cell
        counts as looked at only within ``inspect_fov_frac`` of the half field of view (16.8
        degrees), and the centre of a cluster 1.1 m off can lie within the 12-degree face
        tolerance while its nearest cells lie at 17-21 degrees: the field teacher took that as
        faced, the frontier's bearing turned it away, the cells to its left were still pending, and
        it turned left and right in turn for 300 steps at a val home's counter (the classical
        FindObj strikes off the frontier where it stands once faced and moves on). Faced within 12
        degrees, the nearest cell is marked at the next step. False: the centre (the memory of the
        checkpoints trained before it).
    last_action: give the last action's one-hot in ``memory`` (False: those values stay 0, the
        vector keeps its width). A student that reads its own last action can learn to answer it
        rather than the state, the "copycat" problem of imitation with a history (Wen et al.,
        NeurIPS 2020): the field teacher never reads it (a stalled step has its own flag), and a
        FindObj student stood still at a goal object straight ahead for 170 steps answering
        each turn_left with turn_right and each turn_right with turn_left (357 states, teacher:
        move_forward; 8 train homes it had not trained on). True: the checkpoints trained before it.
    decision_flags: add the field teacher's tests, each already decided (needs ``target_channel``):
        still spinning (steps < ``flag_spin_steps``); the target within ``flag_stop_m`` (of its
        centre with ``flag_stop_to_centre``, else of its nearest cell); inside its goal region (its
        field at the robot <= ``flag_goal_field_m``); the side of its centre from the camera
        heading (0 within ``flag_face_rad``, else +1 left, -1 right); the receptacle cells still to
        be looked at within ``inspect_stand_m`` + ``inspect_cluster_m``; their centre's side, the
        same way. Why: a student given only the distances and bearings those tests threshold draws
        its own boundary near each threshold, not the teacher's: a FindObj MLP student on a val
        home turned left toward receptacle cells 1.31 m off (the teacher turns to them within
        1.2 m) and, one turn later, right with the teacher, for 370 steps (the walk band's side,
        given since ``walk_band_rad``, had fixed the same fault for the walk rule). The thresholds
        are the teacher's (``policy.memory_config``; ``FieldTeacher`` refuses a memory whose flags
        disagree with it). False: off (the memory of the checkpoints trained before it).
    flag_spin_steps, flag_stop_m, flag_stop_to_centre, flag_face_rad, flag_goal_field_m: see
        ``decision_flags`` (steps, m, -, rad, m).
    aim_summary: add GazeAtObj's aim features of ``target_channel`` (``skills/learned/aim.py``:
        the object in view, its remembered centre, the cheapest lattice direction that puts the
        centre pixel on it, the aim teacher's tests decided). False: off (the memory of the
        checkpoints trained before it).
    aim_memory_steps, aim_stop_m, aim_nudge_min_m, aim_turns, aim_tilts, aim_scan_tilts_rad,
        aim_scan_turns, aim_give_up_steps: see ``aim.py`` (steps, m, m, turns, tilts, rad, turns,
        steps; the stop distance, the scan and the give-up are the classical GazeAtObj's).
    aim_sidestep_m: a forward step that stalls with the object's centre this near starts a side
        step (``aim.py``), m; 0: off (no side-step columns; the memory of the checkpoints before it).
    aim_sidestep_max: side steps in a row (circling the object) before they are given up.
    place_summary: add the classical PlaceObj's tests of the robot's own depth, segmentation, pose
        and joints, each decided (``skills/learned/place.py``; needs the skill's action names).
        False: off (the memory of the checkpoints trained before it).
    """

    crop_cells: int = 48
    crop_cell_m: float = 0.1
    fields: bool = True
    field_window_cells: int = 128
    field_every: int = 4
    field_scale_m: float = 8.0
    goal_radius_m: float = 0.8
    inflate_cells: int = 2
    tight_inflate_cells: int = 0
    view_size: tuple[int, int] | None = None
    max_steps: int = 500
    bump_move_m: float = 0.05
    visit_radius_m: float = 0.0
    arrive_m: float = 0.2
    waypoint_m: float = 0.0
    bearing_turns: bool = False
    inspect_channel: str | None = None
    inspect_range_m: float = 1.3
    inspect_fov_frac: float = 0.8
    inspect_stand_m: float = 0.9
    walk_band_rad: float = 0.0
    goal_on: tuple[str, str] | None = None
    goal_on_m: float = 0.3
    target_channel: str | None = None
    target_cluster_m: float = 0.9
    inspect_summary: bool = False
    inspect_cluster_m: float = 0.3
    inspect_face_nearest: bool = False
    last_action: bool = True
    decision_flags: bool = False
    flag_spin_steps: int = 36
    flag_stop_m: float = 0.6
    flag_stop_to_centre: bool = False
    flag_face_rad: float = float(np.deg2rad(12.0))
    flag_goal_field_m: float = 0.05
    aim_summary: bool = False
    aim_memory_steps: int = 30
    aim_stop_m: float = 0.72
    aim_nudge_min_m: float = 0.4
    aim_turns: int = 4
    aim_tilts: int = 3
    aim_scan_tilts_rad: tuple[float, ...] = tuple(float(np.deg2rad(a)) for a in (-30.0, -60.0, -45.0, -15.0))
    aim_scan_turns: int = 36
    aim_give_up_steps: int = 200
    aim_sidestep_m: float = 0.0
    aim_sidestep_max: int = 8
    place_summary: bool = False

    def to_dict(self) -> dict:
        return asdict(self)

    @classmethod
    def from_dict(cls, d: dict) -> MemoryConfig:
        d = dict(d)
        for key in ("view_size", "goal_on", "aim_scan_tilts_rad"):
            if d.get(key) is not None:
                d[key] = tuple(d[key])
        return cls(**d)


def descent_point(field: np.ndarray, start, length_cells: float):
    """The cell ``length_cells`` (cell units) down the steepest 8-neighbour descent of ``field``
    (h, w) geodesic distances (inf: unreachable) from cell ``start``, or where the descent ends
    (a goal cell or a local minimum) first; None when neither ``start`` nor a neighbour is reachable."""
    h, w = field.shape
    r, c = start
    if not (0 <= r < h and 0 <= c < w):
        return None
    steps = ((-1, -1), (-1, 0), (-1, 1), (0, -1), (0, 1), (1, -1), (1, 0), (1, 1))
    walked = 0.0
    here = field[r, c]  # inf where the robot's cell is inside grown obstacles: any finite neighbour is better
    while walked < length_cells:
        best, best_rc = here, None
        for dr, dc in steps:
            rr, cc = r + dr, c + dc
            if 0 <= rr < h and 0 <= cc < w and field[rr, cc] < best:
                best, best_rc = field[rr, cc], (rr, cc)
        if best_rc is None:
            break
        walked += np.hypot(best_rc[0] - r, best_rc[1] - c)
        (r, c), here = best_rc, best
    return (r, c) if np.isfinite(here) else None


def num_layers(config: MemoryConfig, num_channels: int) -> int:
    """K, the egomap's layers for a skill with ``num_channels`` semantic channels."""
    return 3 + num_channels + (config.inspect_channel is not None) + ((1 + num_channels) if config.fields else 0)


def _grid_graph(free: np.ndarray):
    """The 8-connected graph of the free cells of ``free`` (h, w), edge weights in cells."""
    h, w = free.shape
    idx = np.arange(h * w).reshape(h, w)
    rows, cols, weights = [], [], []
    for dr, dc, cost in ((0, 1, 1.0), (1, 0, 1.0), (1, 1, 2 ** 0.5), (1, -1, 2 ** 0.5)):
        r0, r1 = max(0, -dr), h - max(0, dr)
        c0, c1 = max(0, -dc), w - max(0, dc)
        both = free[r0:r1, c0:c1] & free[r0 + dr:r1 + dr, c0 + dc:c1 + dc]
        a, b = idx[r0:r1, c0:c1][both], idx[r0 + dr:r1 + dr, c0 + dc:c1 + dc][both]
        rows += [a, b]
        cols += [b, a]
        weights += [np.full(a.size, cost)] * 2
    return coo_matrix((np.concatenate(weights), (np.concatenate(rows), np.concatenate(cols))),
                      shape=(h * w, h * w)).tocsr()


def distance_fields(obstacle: np.ndarray, explored: np.ndarray, semantic: np.ndarray, robot_rc, config: MemoryConfig,
                    cell_m: float, visited: np.ndarray | None = None, pending: np.ndarray | None = None) -> np.ndarray:
    """(1 + C, h, w) float32 geodesic distances, m (inf: unreachable), over one window's maps:
    to the nearest frontier cell, or free cell within ``inspect_stand_m`` of a ``pending`` (h, w)
    bool cell where given (either not ``visited`` (h, w) bool, where given), then to the free
    cells within ``goal_radius_m`` of each channel of ``semantic`` (C, h, w). Obstacles are grown by
    ``inflate_cells`` (a field that does not reach the robot then: by ``tight_inflate_cells``, where
    set); the robot's own cell and its free neighbours stay enterable (it must be able to leave
    where it stands)."""
    # Where each field's goals lie, before the clearance: the free cells among them are its goals.
    frontier = frontier_mask(explored, obstacle)
    if pending is not None and pending.any():
        frontier |= ndimage.distance_transform_edt(~pending) * cell_m <= config.inspect_stand_m
    wanted = [frontier if visited is None else frontier & ~visited]
    for ch in semantic:
        wanted.append(ndimage.distance_transform_edt(~ch) * cell_m <= config.goal_radius_m if ch.any()
                      else np.zeros(obstacle.shape, bool))
    out = np.full((len(wanted),) + obstacle.shape, np.inf, np.float32)
    passes = [config.inflate_cells] + ([config.tight_inflate_cells] if config.tight_inflate_cells > 0 else [])
    for inflate in passes:
        # A field that does not reach the robot at the full clearance is planned again with
        # obstacles grown less, through the gaps the base still fits (tight_inflate_cells).
        todo = [g for g in range(len(wanted)) if not np.isfinite(out[g][robot_rc]) and wanted[g].any()]
        if not todo:
            break
        free = _free_cells(obstacle, robot_rc, inflate)
        graph = _grid_graph(free)
        for g in todo:
            src = np.flatnonzero(wanted[g] & free)
            if src.size:
                out[g] = dijkstra(graph, directed=False, indices=src, min_only=True).reshape(free.shape) * cell_m
    return out


def _free_cells(obstacle: np.ndarray, robot_rc, inflate_cells: int) -> np.ndarray:
    """(h, w) bool: the cells outside ``obstacle`` grown by ``inflate_cells`` (4-connected steps),
    with the robot's own cell and its free neighbours kept enterable (it must be able to leave)."""
    disk = ndimage.generate_binary_structure(2, 1)
    blocked = ndimage.binary_dilation(obstacle, structure=disk, iterations=inflate_cells)
    r, c = robot_rc
    k = inflate_cells
    blocked[max(0, r - k):r + k + 1, max(0, c - k):c + k + 1] &= obstacle[max(0, r - k):r + k + 1, max(0, c - k):c + k + 1]
    return ~blocked


class EgoMapMemory:
    """Per-env map memory for a batch of ``num_envs`` robots (numpy / Warp on the CPU).

    Args:
        num_envs: N.
        channels: the skill's semantic channel names (the image's channels after depth).
        num_actions: A, the skill's action count.
        intrinsics: the head camera's.
        config: what to build.
        action_names: the skill's actions by name (``place_summary`` needs them).
    """

    def __init__(self, num_envs: int, channels, num_actions: int, intrinsics: CameraIntrinsics,
                 config: MemoryConfig = MemoryConfig(), action_names=None):
        if num_envs < 1 or num_actions < 1:
            raise UserError(f"EgoMapMemory needs num_envs >= 1 and num_actions >= 1, got {num_envs}, {num_actions}")
        self.num_envs, self.channels, self.num_actions = num_envs, tuple(channels), num_actions
        self.config, self.intrinsics = config, intrinsics
        self.map = SemanticMap(num_envs, len(self.channels), intrinsics, MapConfig())
        g = self.map.config.size_cells
        self.pool = max(1, round(config.crop_cell_m / self.map.config.cell_m))  # fine cells per crop cell
        self.bumps = np.zeros((num_envs, g, g), np.uint8)
        self.trail = np.zeros((num_envs, g, g), np.uint8)
        self.visited = np.zeros((num_envs, g, g), bool)  # struck-off frontier (visit_radius_m)
        self.inspected = np.zeros((num_envs, g, g), bool)  # inspect-channel cells looked at
        if config.inspect_channel is not None and config.inspect_channel not in self.channels:
            raise UserError(f"MemoryConfig.inspect_channel {config.inspect_channel!r} is not one of {self.channels}")
        self.inspect_index = None if config.inspect_channel is None else self.channels.index(config.inspect_channel)
        if config.goal_on is not None and not set(config.goal_on) <= set(self.channels):
            raise UserError(f"MemoryConfig.goal_on {config.goal_on!r} names a channel not in {self.channels}")
        self.goal_on_index = None if config.goal_on is None else tuple(self.channels.index(c) for c in config.goal_on)
        if config.target_channel is not None and config.target_channel not in self.channels:
            raise UserError(f"MemoryConfig.target_channel {config.target_channel!r} is not one of {self.channels}")
        if config.target_channel is not None and not (config.fields and config.waypoint_m > 0):
            raise UserError("MemoryConfig.target_channel needs fields and look-ahead bearings (waypoint_m > 0)")
        if config.inspect_summary and config.inspect_channel is None:
            raise UserError("MemoryConfig.inspect_summary needs an inspect_channel")
        if config.decision_flags and config.target_channel is None:
            raise UserError("MemoryConfig.decision_flags needs a target_channel")
        if config.aim_summary and config.target_channel is None:
            raise UserError("MemoryConfig.aim_summary needs a target_channel")
        self.aim = AimMemory(num_envs, intrinsics, config) if config.aim_summary else None
        if config.place_summary and (action_names is None or len(action_names) != num_actions):
            raise UserError("MemoryConfig.place_summary needs the skill's action names, one per action")
        self.place = PlaceMemory(num_envs, self.channels, action_names, intrinsics) if config.place_summary else None
        self.last_action = np.full(num_envs, -1, np.int64)
        self.last_xy = np.zeros((num_envs, 2))
        self.stalled = np.zeros(num_envs, bool)
        self.steps = np.zeros(num_envs, np.int64)
        nf = 1 + len(self.channels)
        w = config.field_window_cells
        self.fields = torch.ones((num_envs, nf, w, w))  # normalised, in the map frame
        self.raw_fields = np.full((num_envs, nf, w, w), np.inf, np.float32)  # the same in m, unclipped
        self.field_origin = np.zeros((num_envs, 2), np.int64)  # fine (row, col) of the window's corner
        self.field_age = np.full(num_envs, 10 ** 9, np.int64)

    @property
    def num_layers(self) -> int:
        return num_layers(self.config, len(self.channels))

    def reset(self, env_ids) -> None:
        ids = np.asarray(env_ids.cpu() if isinstance(env_ids, torch.Tensor) else env_ids, np.int64).reshape(-1)
        if ids.size == 0:
            return
        self.map.reset(ids)
        self.bumps[ids] = 0
        self.trail[ids] = 0
        self.visited[ids] = False
        self.inspected[ids] = False
        self.last_action[ids] = -1
        self.stalled[ids] = False
        self.steps[ids] = 0
        self.field_age[ids] = 10 ** 9
        if self.aim is not None:
            self.aim.reset(ids)
        if self.place is not None:
            self.place.reset(ids)

    def commit(self, actions, forward_action: int | None) -> None:
        """Remember the actions (N,) taken after the last ``observe`` (for the stall test and ``memory``)."""
        a = np.asarray(actions.cpu() if isinstance(actions, torch.Tensor) else actions, np.int64).reshape(-1)
        self.last_action[:] = a
        if self.place is not None:
            self.place.commit(a)
        self.forward_action = forward_action
        self.steps += 1
        self.field_age += 1

    def observe(self, obs) -> TensorDict:
        """The memory groups for this observation (after folding it into the maps)."""
        cfg, n = self.config, self.num_envs
        image = obs["image"].detach().cpu()
        p = obs["proprio"].detach().cpu().numpy().astype(np.float64)
        xy, yaw, pan, tilt = p[:, 0:2], np.arctan2(p[:, 2], p[:, 3]), p[:, 4], p[:, 5]
        depth = image[:, 0].numpy()
        masks = (image[:, 1:] > 0.5).numpy()
        camera = np.stack([xy[:, 0], xy[:, 1], np.full(n, CAMERA_HEIGHT_M), yaw + pan, tilt], 1).astype(np.float32)
        self.map.update(depth, masks, camera)
        rc = self.map.world_to_cell(xy)
        g = self.map.config.size_cells
        inside = (rc >= 0).all(1) & (rc < g).all(1)
        fwd = getattr(self, "forward_action", None)
        moved = np.linalg.norm(xy - self.last_xy, axis=1)
        self.stalled = (self.last_action == fwd) & (moved < cfg.bump_move_m) if fwd is not None else np.zeros(n, bool)
        for e in np.flatnonzero(self.stalled):
            ahead = xy[e] + np.array([np.cos(yaw[e]), np.sin(yaw[e])])[None] * np.arange(0.2, 0.4, 0.05)[:, None]
            side = np.array([-np.sin(yaw[e]), np.cos(yaw[e])])
            pts = (ahead[:, None] + side[None, None] * np.arange(-0.15, 0.16, 0.05)[None, :, None]).reshape(-1, 2)
            cells = self.map.world_to_cell(pts)
            ok = (cells >= 0).all(1) & (cells < g).all(1)
            self.bumps[e, cells[ok, 0], cells[ok, 1]] = 1
        ins = np.flatnonzero(inside)
        self.trail[ins, rc[ins, 0], rc[ins, 1]] = 1
        self.last_xy = xy.copy()
        obstacle = np.maximum(self.map.obstacle.numpy(), self.bumps)
        explored = self.map.explored.numpy()
        semantic = self.map.semantic.numpy()[:, : len(self.channels)]
        layers = [obstacle[:, None], explored[:, None], self.trail[:, None], semantic]
        pending = None
        if self.inspect_index is not None:
            # What is still to be looked at is part of the state the search acts on: a layer.
            self._mark_inspected(semantic[:, self.inspect_index] > 0, xy, yaw + pan)
            pending = (semantic[:, self.inspect_index] > 0) & ~self.inspected
            layers.append(pending[:, None].astype(np.uint8))
        # A window around each robot, pooled to the crop's cell size (max: a thin wall survives).
        half_m = 0.5 * cfg.crop_cells * cfg.crop_cell_m * 1.5
        win = int(np.ceil(half_m / self.map.config.cell_m / self.pool)) * 2 * self.pool
        origin = np.clip(rc - win // 2, 0, g - win)
        stack = np.concatenate(layers, axis=1)
        crops = np.stack([stack[e, :, origin[e, 0]:origin[e, 0] + win, origin[e, 1]:origin[e, 1] + win] for e in range(n)])
        pooled = F.max_pool2d(torch.from_numpy(crops).float(), self.pool)
        out = [self._sample(pooled, origin, self.pool, xy, yaw, "nearest")]
        if cfg.fields:
            if cfg.visit_radius_m > 0:
                self._strike_reached_frontier(xy, rc)
            self._refresh_fields(obstacle, explored, semantic, rc, pending)
            # Sampled as 1 - field with zero padding: outside the window reads unreachable (1).
            out.append(1.0 - self._sample(1.0 - self.fields, self.field_origin, self.pool, xy, yaw, "bilinear"))
        vec = self._memory_vector()
        if cfg.fields and cfg.waypoint_m > 0:
            vec = torch.cat([vec, self._waypoint_bearings(xy, yaw, rc)], 1)
        # Each summary once per env and step: the features and the flags read the same answer.
        targets = [self.target_summary(e, xy[e]) for e in range(n)] if cfg.target_channel is not None else None
        pendings = ([self.pending_summary(e, xy[e]) for e in range(n)]
                    if cfg.inspect_summary or (cfg.decision_flags and self.inspect_index is not None) else None)
        if cfg.target_channel is not None:
            vec = torch.cat([vec, self._target_features(xy, yaw, rc, targets)], 1)
        if cfg.inspect_summary:
            vec = torch.cat([vec, self._pending_features(xy, yaw, pendings)], 1)
        if cfg.decision_flags:
            vec = torch.cat([vec, self._decision_flags(xy, yaw + pan, rc, targets, pendings)], 1)
        if self.aim is not None:
            goal = masks[:, self.channels.index(cfg.target_channel)] & (depth > 0)
            points = unproject(depth, camera, self.intrinsics)
            moved = (self.last_action == fwd) & ~self.stalled if fwd is not None else np.zeros(n, bool)
            aim_vec = self.aim.observe(goal, points, xy, yaw + pan, tilt, self.steps, self.stalled, moved)
            vec = torch.cat([vec, torch.from_numpy(aim_vec)], 1)
        if self.place is not None:
            vec = torch.cat([vec, torch.from_numpy(self.place.observe(obs))], 1)
        groups = {"egomap": torch.cat(out, 1), "memory": vec}
        if cfg.view_size is not None:
            w, h = cfg.view_size
            view = F.adaptive_avg_pool2d(image.float(), (h, w))
            view[:, 0] /= 5.0
            groups["view"] = view
        return TensorDict(groups, batch_size=[n])

    def _memory_vector(self) -> torch.Tensor:
        n, a = self.num_envs, self.num_actions
        vec = np.zeros((n, a + 3), np.float32)
        if self.config.last_action:
            last = np.where(self.last_action < 0, a, self.last_action)
            vec[np.arange(n), last] = 1.0
        vec[:, a + 1] = np.minimum(self.steps / self.config.max_steps, 2.0)
        vec[:, a + 2] = self.stalled
        return torch.from_numpy(vec)

    def _waypoint_bearings(self, xy, yaw, rc) -> torch.Tensor:
        """(N, B (1 + C)): per field, (cos, sin, 1[, turns]) of the look-ahead point's bearing from
        the base heading, or zeros where the field does not reach the robot (see ``waypoint_m``,
        ``bearing_turns``)."""
        cfg = self.config
        cell = self.map.config.cell_m * self.pool
        n, nf = self.raw_fields.shape[:2]
        out = np.zeros((n, nf, self.bearing_width), np.float32)
        for e in range(n):
            start = tuple(int(v) for v in (rc[e] - self.field_origin[e]) // self.pool)
            for f in range(nf):
                point = descent_point(self.raw_fields[e, f], start, cfg.waypoint_m / cell)
                if point is None:
                    continue
                # The window cell's centre in world metres (cells are ``pool`` fine map cells).
                fine = self.field_origin[e] + (np.array(point) + 0.5) * self.pool
                wy, wx = (fine - self.map.half) * self.map.config.cell_m
                bearing = np.arctan2(wy - xy[e, 1], wx - xy[e, 0]) - yaw[e]
                at_robot = np.hypot(wx - xy[e, 0], wy - xy[e, 1]) < 0.5 * cell
                if at_robot:
                    bearing = 0.0
                out[e, f, :3] = (np.cos(bearing), np.sin(bearing), 1.0)
                if cfg.bearing_turns:
                    out[e, f, 3] = np.clip(wrap_angle(bearing) / TURN_STEP_RAD, -3.0, 3.0)
                if cfg.walk_band_rad > 0:
                    b = float(wrap_angle(bearing))
                    out[e, f, -1] = band_side(b, cfg.walk_band_rad)
        return torch.from_numpy(out.reshape(n, nf * self.bearing_width))

    @property
    def bearing_width(self) -> int:
        """Values per field in the memory vector's bearings: (cos, sin, reached[, turns][, side])."""
        return 3 + int(self.config.bearing_turns) + int(self.config.walk_band_rad > 0)

    #: Values of ``_target_features``: seen, nearest m, centre m, cos, sin, turns, side, field m.
    TARGET_WIDTH = 8

    def target_summary(self, e: int, xy):
        """Where env ``e``'s target lies on its map, from base position ``xy`` (2,): (nearest cell's
        distance m, the centre (2,) of the cells within ``target_cluster_m`` of it), or None when
        none is mapped. The target is ``target_channel``'s cells, with ``goal_on`` only those near
        its support channel (FindObj: a goal object on a start receptacle)."""
        cfg = self.config
        channel = self.channels.index(cfg.target_channel)
        semantic = self.map.semantic.numpy()[e]
        cells = semantic[channel] > 0
        if self.goal_on_index is not None and self.goal_on_index[0] == channel and cells.any():
            # Only support cells within goal_on_m of a goal cell matter: the distance transform
            # runs on the goal cells' bounding box grown by that much, not the whole map (it runs
            # for every env and step, for the memory and for the teacher).
            fine = self.map.config.cell_m
            rows, cols = np.nonzero(cells)
            pad = int(np.ceil(cfg.goal_on_m / fine)) + 1
            r0, c0 = max(rows.min() - pad, 0), max(cols.min() - pad, 0)
            r1, c1 = rows.max() + pad + 1, cols.max() + pad + 1
            support = semantic[self.goal_on_index[1], r0:r1, c0:c1] > 0
            if not support.any():
                return None
            on = np.zeros_like(cells)
            on[r0:r1, c0:c1] = within(support, cfg.goal_on_m, fine)
            cells &= on
        if not cells.any():
            return None
        points = self.map.cell_to_world(np.argwhere(cells))
        d = np.linalg.norm(points - xy, axis=1)
        return float(d.min()), points[d <= d.min() + cfg.target_cluster_m].mean(axis=0)

    def target_field_at(self, e: int, rc) -> float:
        """The target field's distance (m) at fine map cell ``rc`` (inf: unreachable, or outside
        the window)."""
        field = 1 + self.channels.index(self.config.target_channel)
        at = (np.asarray(rc) - self.field_origin[e]) // self.pool
        w = self.raw_fields.shape[-1]
        if not ((at >= 0).all() and (at < w).all()):
            return float("inf")
        return float(self.raw_fields[e, field, at[0], at[1]])

    def _place_features(self, found, xy, yaw) -> tuple:
        """(seen, nearest m, centre m, cos, sin, turns, side) of a ``target_summary`` or
        ``pending_summary`` answer ``found`` from base pose ``xy`` (2,), ``yaw`` (all zero where
        nothing is mapped; distances clipped to 3 m, turns to +-3)."""
        if found is None:
            return (0.0,) * 7
        near, centre = found
        b = float(wrap_angle(np.arctan2(centre[1] - xy[1], centre[0] - xy[0]) - yaw))
        side = band_side(b, self.config.walk_band_rad)
        return (1.0, min(near, 3.0), min(float(np.linalg.norm(centre - xy)), 3.0), np.cos(b), np.sin(b),
                float(np.clip(b / TURN_STEP_RAD, -3.0, 3.0)), side)

    def _target_features(self, xy, yaw, rc, targets=None) -> torch.Tensor:
        """(N, 8): see ``MemoryConfig.target_channel`` (zeros where no target is mapped; the
        field's distance clipped to 1 m); ``targets``: each env's ``target_summary`` where known."""
        out = np.zeros((self.num_envs, self.TARGET_WIDTH), np.float32)
        for e in range(self.num_envs):
            found = self.target_summary(e, xy[e]) if targets is None else targets[e]
            if found is not None:
                out[e] = (*self._place_features(found, xy[e], yaw[e]), min(self.target_field_at(e, rc[e]), 1.0))
        return torch.from_numpy(out)

    #: Values of ``_pending_features``: seen, nearest m, centre m, cos, sin, turns, side.
    PENDING_WIDTH = 7

    def pending_summary(self, e: int, xy):
        """Where env ``e``'s inspect-channel cells not looked at yet lie, from base position ``xy``
        (2,): (nearest cell's distance m, the point (2,) to face: the centre of those within
        ``inspect_cluster_m`` of it, or with ``inspect_face_nearest`` that cell), or None when
        there are none."""
        rc = np.argwhere(self.pending(e))
        if not len(rc):
            return None
        points = self.map.cell_to_world(rc)
        d = np.linalg.norm(points - xy, axis=1)
        if self.config.inspect_face_nearest:
            return float(d.min()), points[int(np.argmin(d))]
        return float(d.min()), points[d <= d.min() + self.config.inspect_cluster_m].mean(axis=0)

    def _pending_features(self, xy, yaw, pendings=None) -> torch.Tensor:
        """(N, 7): see ``MemoryConfig.inspect_summary``; ``pendings``: each env's
        ``pending_summary`` where known."""
        out = np.zeros((self.num_envs, self.PENDING_WIDTH), np.float32)
        for e in range(self.num_envs):
            found = self.pending_summary(e, xy[e]) if pendings is None else pendings[e]
            out[e] = self._place_features(found, xy[e], yaw[e])
        return torch.from_numpy(out)

    #: Values of ``_decision_flags``: spinning, target near, inside, target side, pending near, pending side.
    DECISION_WIDTH = 6

    def _decision_flags(self, xy, cam_yaw, rc, targets=None, pendings=None) -> torch.Tensor:
        """(N, 6): see ``MemoryConfig.decision_flags``; ``cam_yaw`` (N,) the camera heading (base
        yaw plus pan), rad; ``targets``, ``pendings``: each env's summaries where known."""
        cfg = self.config
        out = np.zeros((self.num_envs, self.DECISION_WIDTH), np.float32)
        out[:, 0] = self.steps < cfg.flag_spin_steps
        for e in range(self.num_envs):
            found = self.target_summary(e, xy[e]) if targets is None else targets[e]
            if found is not None:
                nearest, centre = found
                near = float(np.linalg.norm(centre - xy[e])) if cfg.flag_stop_to_centre else nearest
                out[e, 1] = near <= cfg.flag_stop_m
                out[e, 2] = self.target_field_at(e, rc[e]) <= cfg.flag_goal_field_m
                out[e, 3] = self._face_side(centre, xy[e], cam_yaw[e])
            if self.inspect_index is None:
                continue
            found = self.pending_summary(e, xy[e]) if pendings is None else pendings[e]
            if found is not None:
                out[e, 4] = found[0] <= cfg.inspect_stand_m + cfg.inspect_cluster_m
                out[e, 5] = self._face_side(found[1], xy[e], cam_yaw[e])
        return torch.from_numpy(out)

    def _face_side(self, centre, xy, cam_yaw) -> float:
        """0 where ``centre`` (2,) lies within ``flag_face_rad`` of the camera heading from ``xy``,
        else +1 (left) or -1 (right)."""
        return band_side(float(wrap_angle(np.arctan2(centre[1] - xy[1], centre[0] - xy[0]) - cam_yaw)),
                         self.config.flag_face_rad)

    def pending(self, e: int) -> np.ndarray:
        """(G, G) bool: env ``e``'s inspect-channel cells not looked at yet (none without one)."""
        if self.inspect_index is None:
            return np.zeros(self.inspected.shape[1:], bool)
        return (self.map.semantic.numpy()[e, self.inspect_index] > 0) & ~self.inspected[e]

    def _mark_inspected(self, cells, xy, cam_yaw) -> None:
        """Mark the ``cells`` (N, G, G) bool within range and in view of each camera as looked at."""
        cfg = self.config
        half_fov = 0.5 * np.deg2rad(self.intrinsics.hfov_deg)
        for e in range(self.num_envs):
            rc = np.argwhere(cells[e] & ~self.inspected[e])
            if not len(rc):
                continue
            rel = self.map.cell_to_world(rc) - xy[e]
            bearing = wrap_angle(np.arctan2(rel[:, 1], rel[:, 0]) - cam_yaw[e])
            seen = (np.hypot(rel[:, 0], rel[:, 1]) <= cfg.inspect_range_m) & \
                   (np.abs(bearing) <= cfg.inspect_fov_frac * half_fov)
            self.inspected[e, rc[seen, 0], rc[seen, 1]] = True

    def _strike_reached_frontier(self, xy, rc) -> None:
        """Where the frontier field says the robot stands at a frontier, strike off the frontier
        around it (``visit_radius_m``) and plan the fields afresh in this step."""
        cfg, fine = self.config, self.map.config.cell_m
        w = self.fields.shape[-1]
        at = (rc - self.field_origin) // self.pool  # the robot's cell in its field window
        inside = (at >= 0).all(1) & (at < w).all(1)
        g = self.map.config.size_cells
        k = int(np.ceil(cfg.visit_radius_m / fine))
        rr, cc = np.mgrid[-k:k + 1, -k:k + 1]
        disk = rr ** 2 + cc ** 2 <= (cfg.visit_radius_m / fine) ** 2
        for e in np.flatnonzero(inside & (self.field_age < 10 ** 9)):
            d = float(self.fields[e, 0, at[e, 0], at[e, 1]]) * cfg.field_scale_m
            if d > cfg.arrive_m:
                continue
            r, c = rc[e]
            r0, r1, c0, c1 = max(0, r - k), min(g, r + k + 1), max(0, c - k), min(g, c + k + 1)
            self.visited[e, r0:r1, c0:c1] |= disk[r0 - r + k:r1 - r + k, c0 - c + k:c1 - c + k]
            self.field_age[e] = cfg.field_every  # due now

    def _refresh_fields(self, obstacle, explored, semantic, rc, pending=None) -> None:
        """Plan the fields of the envs that are due; ``pending`` (N, G, G) bool: the inspect
        channel's cells not yet looked at (None: no inspect channel)."""
        cfg = self.config
        g = self.map.config.size_cells
        w = cfg.field_window_cells * self.pool
        cell = self.map.config.cell_m * self.pool
        due = np.flatnonzero(self.field_age >= cfg.field_every)
        if due.size == 0:
            return
        windows, origins = [], []
        for e in due:
            o = np.clip(rc[e] - w // 2, 0, g - w)
            sl = (slice(o[0], o[0] + w), slice(o[1], o[1] + w))
            todo = pending[e] if pending is not None else np.zeros_like(self.visited[e])
            windows.append(np.concatenate([obstacle[e][None, sl[0], sl[1]], explored[e][None, sl[0], sl[1]],
                                           self.visited[e][None, sl[0], sl[1]], todo[None, sl[0], sl[1]],
                                           semantic[e][:, sl[0], sl[1]]]))
            origins.append(o)
        pooled = F.max_pool2d(torch.from_numpy(np.stack(windows)).float(), self.pool).numpy() > 0
        for k, e in enumerate(due):
            robot = tuple(int(v) for v in (rc[e] - origins[k]) // self.pool)
            visited = pooled[k, 2] if cfg.visit_radius_m > 0 else None
            todo = pooled[k, 3] if pending is not None else None
            sem = pooled[k, 4:]
            if self.goal_on_index is not None:
                goal, support = self.goal_on_index
                sem = sem.copy()
                # within, not a distance transform: with no support cell in the window the
                # transform's distances run from the window's corner, which kept goal cells there.
                sem[goal] &= within(sem[support], cfg.goal_on_m, cell)
            d = distance_fields(pooled[k, 0], pooled[k, 1], sem, robot, cfg, cell, visited, todo)
            self.fields[e] = torch.from_numpy(np.minimum(d / cfg.field_scale_m, 1.0))
            self.raw_fields[e] = d
            self.field_origin[e] = origins[k]
            self.field_age[e] = 0

    def _sample(self, source: torch.Tensor, origin: np.ndarray, pool: int, xy, yaw, mode: str) -> torch.Tensor:
        """Sample ``source`` (N, K, h, w), whose cell (0, 0) is fine map cell ``origin`` (N, 2) and
        whose cells are ``pool`` fine cells, at the egocentric crop's cell centres."""
        cfg = self.config
        s = cfg.crop_cells
        ahead = (s / 2 - np.arange(s) - 0.5) * cfg.crop_cell_m  # row i: metres ahead
        left = (s / 2 - np.arange(s) - 0.5) * cfg.crop_cell_m  # column j: metres to the left
        f, lft = np.meshgrid(ahead, left, indexing="ij")  # (S, S)
        c, sn = np.cos(yaw)[:, None, None], np.sin(yaw)[:, None, None]
        px = xy[:, 0, None, None] + f * c - lft * sn
        py = xy[:, 1, None, None] + f * sn + lft * c
        fine = self.map.config.cell_m
        half = self.map.half
        u = (px / fine + half - origin[:, 1, None, None]) / pool  # source column, continuous
        v = (py / fine + half - origin[:, 0, None, None]) / pool
        h, w = source.shape[-2:]
        grid = torch.from_numpy(np.stack([2 * u / w - 1, 2 * v / h - 1], -1).astype(np.float32))
        return F.grid_sample(source, grid, mode=mode, padding_mode="zeros", align_corners=False)

