"""PlaceObj's controller: face the target, lift clear of it, reach over it (or to the person), release."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import torch
from scipy.spatial import cKDTree

from vilabot_warp.conventions import FORWARD_STEP_M, TURN_STEP_RAD, wrap_angle
from vilabot_warp.robot import arm
from vilabot_warp.sensors.types import CameraIntrinsics
from vilabot_warp.skills.classical import path_planning as pp
from vilabot_warp.skills.classical.observation import Observation, blobs, nearest_blob
from vilabot_warp.skills.classical.protocol import (
    action_array,
    env_id_array,
    require_actions,
    require_channels,
)

_NO_TURN, _LEFT, _RIGHT = 0, 1, 2  # the turn memory's codes

#: ``PlaceController.tests`` columns, each a test of the controller decided: 1 / 0, or a side
#: (+1 left or up, -1 right or down, 0 neither). In ``place_rule``'s order:
#: REFUSED the last motion was refused; SEEN the target in view; (not seen:) LOOK_BACK tilting
#: down lost it; RESUME the view unmoved since the last arm goal (the arm tests then read that
#: goal); SEARCH_DOWN the search may tilt lower; (seen:) TURN_SIDE the target's centroid off the
#: face tolerance; FLIPPED the last two turns were left and right; ARM_IN; TOP_LOOK its blob
#: reaches the top row, not yet looked above; EDGE_LOOK its near edge may lie below the view;
#: STEP too far for the arm and room to step; LIFT_SIDE the lift away from its goal; EXTEND one
#: more extend stays within the reach wanted; TO_PERSON a hand-over (no receptacle in view).
(REFUSED, SEEN, LOOK_BACK, RESUME, SEARCH_DOWN, TURN_SIDE, FLIPPED, ARM_IN, TOP_LOOK, EDGE_LOOK, STEP,
 LIFT_SIDE, EXTEND, TO_PERSON) = range(14)
TESTS_WIDTH = 14
#: ``place_rule``'s rule codes (which rule chose the action).
(RULE_REFUSED, RULE_LOOK_BACK, RULE_RESUME, RULE_SEARCH, RULE_FACE, RULE_TOP, RULE_EDGE, RULE_STEP, RULE_LIFT,
 RULE_EXTEND, RULE_RELEASE) = range(1, 12)


def place_rule(t, actions: dict[str, int]) -> tuple[int, int]:
    """(action, rule code) the controller takes for its tests ``t`` (TESTS_WIDTH,), ``actions``
    the skill's action ids by name. A function of the tests alone, so a learned policy handed the
    tests (``skills/learned/place.py``) can be taught it."""
    A = actions
    if t[REFUSED]:
        # The refused motion has failed the place already: release rather than repeat it.
        return A["release"], RULE_REFUSED
    if not t[SEEN]:
        if t[LOOK_BACK]:
            return A["tilt_up"], RULE_LOOK_BACK
        if t[RESUME]:
            return _arm_rule(t, A, RULE_RESUME)
        return (A["tilt_down"] if t[SEARCH_DOWN] else A["turn_left"]), RULE_SEARCH
    if t[TURN_SIDE] != 0 and t[ARM_IN] and not t[FLIPPED]:
        return A["turn_left" if t[TURN_SIDE] > 0 else "turn_right"], RULE_FACE
    if t[TOP_LOOK]:
        return A["tilt_up"], RULE_TOP
    if t[EDGE_LOOK]:
        return A["tilt_down"], RULE_EDGE
    if t[STEP]:
        return A["move_forward"], RULE_STEP
    return _arm_rule(t, A, None)


def _arm_rule(t, A: dict[str, int], rule: int | None) -> tuple[int, int]:
    """Lift (arm in) to the goal, extend to its reach, release (``rule``: the code to report, None:
    the arm rule's own)."""
    if t[LIFT_SIDE] != 0:
        return A["lift_up" if t[LIFT_SIDE] > 0 else "lift_down"], rule or RULE_LIFT
    if t[EXTEND]:
        return A["extend"], rule or RULE_EXTEND
    return A["release"], rule or RULE_RELEASE


@dataclass(frozen=True)
class PlaceConfig:
    """Attributes (heights above the floor; distances horizontal from the base centre unless said):
    search_tilt_min_rad: nothing of the target in view: tilt down while the head is above this,
        then turn, rad.
    face_tol_rad: turn (arm in) until the target's centroid bears within this of the base, rad.
    arm_line_half_width_m: the target's part on the arm's line is its points within this sideways
        of it (a gripper's width), m ...
    arm_line_slack_m: ... or, when none is, those within this of the nearest sideways, m.
    handover_lift_m: the lift for a hand-over: chest height, m.
    person_behind_m: a person's centre is estimated this far behind the centroid of what is seen
        of them (about half a person's depth: their front is what is seen), m.
    handover_radius_m: hand over within this of the person's centre, reaching no farther ...
    handover_gap_m: ... and stopping this short of the nearest surface of them on the arm's line
        (their box reaches out past the surface seen at that height: arms, knees), m ...
    handover_band_m: ... among their points within this of the hand-over height (knees below
        a chest-height arm do not stop it; from 0.8 m or more, where hand-overs start, they
        would keep the gripper out of reach), m; all their points when none is.
    lift_clearance_m: onto a receptacle, lift this above the highest point seen of it (a
        backrest, a rim), m (at most the lift's top).
    past_edge_m: ... and reach this past its near edge on the arm's line, at most to the middle of
        its seen depth, m.
    edge_tilt_min_rad: onto a receptacle, while its blob reaches the image's bottom row (its near
        edge may lie below the view) tilt down, arm in, while the head is above this, rad. From
        0.75 m at the stow tilt (-30 deg) the lowest ray meets a 0.45 m top 0.83 m out, so a low
        receptacle's (bed, coffee table, tv stand) near edge was unseen: the controller took the
        top's first visible row for the edge and stepped on into the furniture (a collision
        fails the place). In the composed V1.1 run (110 episodes) 10 of the 24 PlaceObj losses
        were time-outs at such low receptacles with a collision almost every step (the refused
        move repeated), the rest quick failed releases.
    top_tilt_max_rad: onto a receptacle, while its blob reaches the image's top row (a headboard or
        backrest may rise above the view) tilt up, arm in, once per episode, while the head is below
        this, rad. From a bed's foot at the stow tilt the top row meets the headboard 0.4 m under
        its top: the controller lifted over the pillows, and the extend into the bed's box (whose
        top is the headboard's) was refused. In the composed V1.1 run (1,100 episodes) 76 of the
        119 PlaceObj time-outs were at beds, 20 at couches.
    part_gap_m: the target's top is the highest point of its blob and of the blobs of its
        category that come within this of it horizontally: pillows on a bed (0.45 m long, in
        front of the headboard) split its mask in two, and the nearest blob alone is the
        mattress, m.
    held_clear_m: a held object hangs from the gripper point: depth points within this of it are
        the object, not an obstacle to a step (the catalogue's largest objects, a pan and a pillow,
        reach 0.27 m from their centre), m. Counting them stopped every step towards a receptacle
        beyond the arm's reach (the release fell short of its edge).
    step_obstacle_min_m, step_obstacle_max_m: too far for the arm: points between these heights
        are obstacles to a step (below: the floor), m.
    corridor_half_width_m: the corridor ahead that a step sweeps, half its width, m.
    base_front_m, step_margin_m: step only while the nearest obstacle in the corridor is farther
        than the base's front (its radius) + a step + this margin, m.
    lift_tol_m: move the lift (arm in) until within this of the wanted height, m.
    reach_tol_m: extend while one more step still ends within this past the wanted reach, m.
    arm_in_m: an extension below this counts as retracted (turns, steps and lift moves only
        then), m.
    full_extension_tol_m: an extension within this of the maximum counts as full, m.
    """

    search_tilt_min_rad: float = float(np.deg2rad(-50.0))
    face_tol_rad: float = 0.6 * TURN_STEP_RAD
    arm_line_half_width_m: float = 0.1
    arm_line_slack_m: float = 0.05
    handover_lift_m: float = 0.9
    person_behind_m: float = 0.2
    handover_radius_m: float = 0.4
    handover_gap_m: float = 0.08
    handover_band_m: float = 0.2
    lift_clearance_m: float = 0.12
    past_edge_m: float = 0.15
    edge_tilt_min_rad: float = float(np.deg2rad(-70.0))
    top_tilt_max_rad: float = 0.0
    part_gap_m: float = 0.6
    held_clear_m: float = 0.3
    step_obstacle_min_m: float = 0.08
    step_obstacle_max_m: float = 1.45
    corridor_half_width_m: float = 0.22
    base_front_m: float = 0.17
    step_margin_m: float = 0.1
    lift_tol_m: float = 0.06
    reach_tol_m: float = 0.05
    arm_in_m: float = 1e-6
    full_extension_tol_m: float = 1e-3


class PlaceController:
    """PlaceObj: face the target (receptacle or person, whichever channel shows), raise the lift
    clear of it, extend until the gripper is over it (or just short of the person), release.

    Every arm motion the env would refuse counts a collision and fails the episode, and so does
    a bump of the base, so the controller plans from the unprojected depth before it moves:
    the lift goes above the highest point seen of the target's nearest blob, the arm extends
    only to a reach its points say is clear, and the base steps forward only while the corridor
    ahead is free for more than a step. Gripper geometry is the robot's
    (``vilabot_warp.robot.arm``).

    A motion that did not happen (the joint or the base where it was, short of its limit) was
    refused: that collision has failed the place already, so the controller releases at once
    rather than repeat it until the episode's time runs out (119 of the 1,100 composed V1.1
    episodes did, a quarter of the run's steps).
    """

    def __init__(self, num_envs: int, channels: tuple[str, ...], action_names: tuple[str, ...],
                 intrinsics: CameraIntrinsics, config: PlaceConfig | None = None):
        require_channels(type(self).__name__, ("target_receptacle", "person"), channels)
        need = ("release", "turn_left", "turn_right", "lift_up", "extend")
        self.actions = require_actions(type(self).__name__, need, action_names)
        self.num_envs = num_envs
        self.channels = tuple(channels)
        self.intrinsics = intrinsics
        self.config = config or PlaceConfig()
        self.last_turns = np.zeros((num_envs, 2), np.int64)  # the last two turn codes (_NO_TURN: none)
        # The highest point of the target seen this episode, m: after tilting down to see a near
        # edge, a backrest or headboard (whose height the success test's box top is) may leave the view.
        self.top_seen = np.full(num_envs, -np.inf)
        # ... and the farthest point of it seen on the arm's line (start frame xy, NaN: none yet):
        # a view tilted down to the near edge shows little beyond it.
        self.far_seen = np.full((num_envs, 2), np.nan)
        # The head tilt at which the target last showed (NaN: not yet), and the lowest tilt the
        # edge search may use (NaN: edge_tilt_min_rad): tilting down to a near edge can lose a
        # thin top (a counter on legs) from view, and the search must look up again, not turn.
        self.seen_tilt = np.full(num_envs, np.nan)
        self.tilt_floor = np.full(num_envs, np.nan)
        self.top_checked = np.zeros(num_envs, bool)  # the look-up for a top above the view is done
        # The last arm goal and where the base stood for it: (lift m, reach m, x m, y m, yaw rad).
        self.goal = np.full((num_envs, 5), np.nan)
        # The last action and the joints and base before it: was the motion refused?
        self.last_action = np.full(num_envs, -1, np.int64)
        self.last_pose = np.zeros((num_envs, 4))  # (x, y, lift, extension)

    def reset(self, env_ids) -> None:
        ids = env_id_array(env_ids)
        self.last_turns[ids] = _NO_TURN
        self.top_seen[ids] = -np.inf
        self.far_seen[ids] = np.nan
        self.seen_tilt[ids] = np.nan
        self.tilt_floor[ids] = np.nan
        self.top_checked[ids] = False
        self.goal[ids] = np.nan
        self.last_action[ids] = -1

    def act(self, obs, active=None) -> torch.Tensor:
        """(N,) actions; envs where ``active`` (N,) bool is False get turn_left undecided (the composed
        run's envs in another stage: deciding for them was a tenth of its time, and their memory is
        reset when their place stage starts)."""
        ob = Observation.from_obs(obs, self.channels, self.intrinsics)
        active = np.ones(ob.num_envs, bool) if active is None else np.asarray(active, bool)
        out = np.full(ob.num_envs, self.actions["turn_left"], np.int64)
        for e in np.flatnonzero(active):
            e = int(e)
            out[e] = a = place_rule(self.tests(e, ob), self.actions)[0]
            self.remember_pose(e, ob)
            self.remember_action(e, a)
        return torch.as_tensor(out, dtype=torch.long)

    def remember_pose(self, e: int, ob: Observation) -> None:
        """The base and joints env ``e`` acts from (the refusal test compares the next ones)."""
        self.last_pose[e] = (ob.xy[e, 0], ob.xy[e, 1], ob.lift[e], ob.extension[e])

    def remember_action(self, e: int, a: int) -> None:
        """The action env ``e`` takes (the turn memory and the refusal test read it)."""
        left, right = self.actions["turn_left"], self.actions["turn_right"]
        turn = _LEFT if a == left else _RIGHT if a == right else _NO_TURN
        self.last_turns[e] = (self.last_turns[e, 1], turn)
        self.last_action[e] = a

    def taken(self, actions) -> None:
        """The actions (N,) the env executed after the last ``act`` (see ``Controller``): the refusal
        test and the turn memory read those, not the ones this controller chose."""
        a = action_array(actions)
        left, right = self.actions["turn_left"], self.actions["turn_right"]
        self.last_turns[:, 1] = np.where(a == left, _LEFT, np.where(a == right, _RIGHT, _NO_TURN))
        self.last_action[:] = a

    def _refused(self, e: int, ob: Observation) -> bool:
        """The last action was a step, lift or extend short of its limit that left the base or the
        joint where it was: the env refused it (a bump, or the gripper into furniture)."""
        A, a = self.actions, int(self.last_action[e])
        x, y, lift, ext = self.last_pose[e]
        tol = 1e-4
        if a == A.get("move_forward"):
            return float(np.hypot(ob.xy[e, 0] - x, ob.xy[e, 1] - y)) < tol
        if a == A["extend"]:
            return abs(ob.extension[e] - ext) < tol and ext < arm.ARM_EXTENSION_MAX_M - tol
        if a == A["lift_up"]:
            return abs(ob.lift[e] - lift) < tol and lift < arm.LIFT_MAX_M - tol
        if a == A.get("lift_down"):
            return abs(ob.lift[e] - lift) < tol and lift > arm.LIFT_MIN_M + tol
        return False

    def tests(self, e: int, ob: Observation) -> np.ndarray:
        """(TESTS_WIDTH,) float32: env ``e``'s tests for this observation (see ``place_rule``), and
        the controller's memory moved on as the branch the rule takes moves it.

        Every test is decided whichever rule fires (a later one is not left at 0 because an
        earlier one fires), so that a learned policy given them must still learn their order."""
        A, cfg = self.actions, self.config
        t = np.zeros(TESTS_WIDTH, np.float32)
        if self._refused(e, ob):
            t[REFUSED] = 1.0
            return t  # release: the episode ends, nothing more to remember
        valid = ob.valid[e]
        rec = ob.masks["target_receptacle"][e] & valid
        to_person = not rec.any()
        t[TO_PERSON] = to_person
        xy, yaw = ob.xy[e], ob.yaw[e]
        blob_mask, blob = nearest_blob(ob.masks["person"][e] & valid if to_person else rec, ob.points[e], xy)
        tilt = float(ob.tilt[e])
        arm_in = ob.extension[e] < cfg.arm_in_m
        t[ARM_IN] = arm_in
        if len(blob) == 0:
            t[LOOK_BACK] = "tilt_up" in A and np.isfinite(self.seen_tilt[e]) and tilt < self.seen_tilt[e] - 1e-3
            # Seen from here a step ago and gone, the view unmoved: the held object, raised with
            # the lift, hides it. Carry on with the goal measured then.
            t[RESUME] = np.isfinite(self.goal[e, 0]) and self._still(e, ob) and abs(tilt - self.seen_tilt[e]) < 1e-3
            floor = cfg.search_tilt_min_rad if np.isnan(self.tilt_floor[e]) else \
                max(cfg.search_tilt_min_rad, self.tilt_floor[e])
            t[SEARCH_DOWN] = "tilt_down" in A and tilt > floor + 1e-3
            if t[RESUME]:
                self._arm_tests(t, ob, e, float(self.goal[e, 0]), float(self.goal[e, 1]))
            if t[LOOK_BACK]:
                self.tilt_floor[e] = self.seen_tilt[e]  # tilting down lost it: look back, go no lower
            return t
        t[SEEN] = 1.0
        self.seen_tilt[e] = tilt
        if not to_person:
            self.top_seen[e] = max(self.top_seen[e], self._top_of(blob, rec, ob.points[e]))
        fwd = np.array([np.cos(yaw), np.sin(yaw)])
        left = np.array([-fwd[1], fwd[0]])
        centre = blob[:, :2].mean(axis=0)
        act = pp.turn_toward(yaw, float(np.arctan2(centre[1] - xy[1], centre[0] - xy[0])), cfg.face_tol_rad)
        t[TURN_SIDE] = 1.0 if act == pp.TURN_LEFT else -1.0 if act == pp.TURN_RIGHT else 0.0
        # The centroid of a big receptacle's visible part moves as the view turns: a left-right
        # flip means it is straight enough ahead.
        t[FLIPPED] = set(self.last_turns[e]) == {_LEFT, _RIGHT}
        facing = not (t[TURN_SIDE] != 0 and arm_in and not t[FLIPPED])  # turn only with the arm in: a turn sweeps it sideways
        level = np.abs(blob[:, 2] - cfg.handover_lift_m) <= cfg.handover_band_m
        near, far = self._arm_line_span(blob[level] if to_person and level.any() else blob, xy, fwd, left)
        if not to_person:
            if np.isfinite(self.far_seen[e, 0]):
                far = max(far, float((self.far_seen[e] - xy) @ fwd))
            if facing:
                self.far_seen[e] = xy + far * fwd
        # A headboard or backrest may rise above the view: see its top.
        t[TOP_LOOK] = (not to_person and not self.top_checked[e] and arm_in and blob_mask[0].any()
                       and "tilt_up" in A and tilt < cfg.top_tilt_max_rad - 1e-3)
        if facing and not to_person and not self.top_checked[e] and arm_in and not t[TOP_LOOK]:
            self.top_checked[e] = True
        edge_floor = cfg.edge_tilt_min_rad if np.isnan(self.tilt_floor[e]) else \
            max(cfg.edge_tilt_min_rad, self.tilt_floor[e])
        # Its near edge may be below the view: see it before measuring.
        t[EDGE_LOOK] = (not to_person and arm_in and "tilt_down" in A and tilt > edge_floor + 1e-3
                        and self._edge_below_view(blob_mask, ob.points[e]))
        want_lift, want_reach = self._arm_goal(blob, centre, xy, near, far, to_person, self.top_seen[e])
        if facing and not t[TOP_LOOK] and not t[EDGE_LOOK]:
            self.goal[e] = (want_lift, want_reach, xy[0], xy[1], yaw)
        # Too far for the arm: step closer, but only with a step and a margin free ahead.
        step_room = cfg.base_front_m + FORWARD_STEP_M + cfg.step_margin_m
        t[STEP] = (want_reach > arm.ARM_REACH_M and arm_in and "move_forward" in A
                   and self._clear_ahead(ob.points[e], valid, xy, fwd, left, ob.holding[e], float(ob.lift[e])) > step_room)
        self._arm_tests(t, ob, e, want_lift, want_reach)
        return t

    def _arm_tests(self, t: np.ndarray, ob: Observation, e: int, want_lift: float, want_reach: float) -> None:
        """Fill ``t``'s arm tests for lifting (arm in) to ``want_lift`` m and reaching ``want_reach``
        m from the base centre."""
        A, cfg = self.actions, self.config
        lift, ext = float(ob.lift[e]), float(ob.extension[e])
        if abs(lift - want_lift) > cfg.lift_tol_m and ext < cfg.arm_in_m:
            t[LIFT_SIDE] = 1.0 if lift < want_lift else -1.0 if "lift_down" in A else 0.0
        reach_now = arm.ARM_ROOT_FORWARD_M + ext + arm.GRIPPER_LENGTH_M
        t[EXTEND] = (reach_now + arm.EXTEND_STEP_M <= want_reach + cfg.reach_tol_m
                     and ext < arm.ARM_EXTENSION_MAX_M - cfg.full_extension_tol_m)

    def _top_of(self, blob, mask, points) -> float:
        """The highest point of the target's blob ``blob`` (P, 3) and of the other blobs of its
        category's ``mask`` (H, W) within ``part_gap_m`` of it, m: objects on a bed (pillows)
        split its mask, and the headboard beyond them is the box top the arm must clear."""
        top = float(blob[:, 2].max())
        tree = cKDTree(blob[:: max(1, len(blob) // 500), :2])
        for _, pts in blobs(mask, points):
            high = float(pts[:, 2].max())
            if high > top and tree.query(pts[:: max(1, len(pts) // 200), :2])[0].min() <= self.config.part_gap_m:
                top = high
        return top

    def _still(self, e: int, ob: Observation) -> bool:
        """The base stands where it stood for the last arm goal."""
        x, y, yaw = self.goal[e, 2:]
        return bool(np.hypot(ob.xy[e, 0] - x, ob.xy[e, 1] - y) < 1e-4
                    and abs(float(wrap_angle(float(ob.yaw[e]) - yaw))) < 1e-4)

    def _edge_below_view(self, blob_mask, points) -> bool:
        """The target's blob reaches the image's bottom row above the floor: what is below the view
        may be its near edge (a low top seen from above), not the floor."""
        bottom = blob_mask[-1]
        if not bottom.any():
            return False
        z = points[-1, bottom, 2]
        z = z[np.isfinite(z)]
        return bool(len(z)) and float(np.median(z)) > self.config.step_obstacle_min_m

    def _arm_line_span(self, blob, xy, fwd, left) -> tuple[float, float]:
        """(near, far): how far ahead of the base the target's part on the arm's line starts and
        ends, m (``blob`` (P, 3) its points; ``fwd``, ``left`` the base's axes)."""
        cfg = self.config
        rel = blob[:, :2] - xy
        along, side = rel @ fwd, np.abs(rel @ left)
        ahead = side < cfg.arm_line_half_width_m
        if not ahead.any():
            ahead = side <= side.min() + cfg.arm_line_slack_m
        return float(along[ahead].min()), float(along[ahead].max())

    def _arm_goal(self, blob, centre, xy, near, far, to_person, top_seen=-np.inf) -> tuple[float, float]:
        """(lift m, reach m from the base centre) to release at (``top_seen``: the highest point of
        the target seen so far, m)."""
        cfg = self.config
        if to_person:
            # Hand over at chest height, reaching no farther than needed to be near their centre.
            dist = float(np.linalg.norm(centre - xy)) + cfg.person_behind_m
            return cfg.handover_lift_m, min(dist - cfg.handover_radius_m, near - cfg.handover_gap_m)
        # Clear the highest part seen, then over the top past the edge.
        want_lift = min(max(float(blob[:, 2].max()), top_seen) + cfg.lift_clearance_m, arm.LIFT_MAX_M)
        return want_lift, min(near + cfg.past_edge_m, 0.5 * (near + far))

    def _clear_ahead(self, points, valid, xy, fwd, left, holding=False, lift=0.0) -> float:
        """How far ahead of the base centre the corridor a step sweeps is clear, m (inf: all of it).
        ``points`` (H, W, 3), ``valid`` (H, W): the env's unprojected depth and its returns;
        ``holding``, ``lift``: an object hangs from the retracted gripper at this height."""
        cfg = self.config
        z = points[..., 2]
        obstacle = points[valid & (z > cfg.step_obstacle_min_m) & (z < cfg.step_obstacle_max_m)]
        obstacle = obstacle[np.isfinite(obstacle[:, 0])]
        if holding:
            grip = np.array([*(xy + (arm.ARM_ROOT_FORWARD_M + arm.GRIPPER_LENGTH_M) * fwd), lift])
            obstacle = obstacle[np.linalg.norm(obstacle - grip, axis=1) > cfg.held_clear_m]
        orel = obstacle[:, :2] - xy
        corridor = np.abs(orel @ left) < cfg.corridor_half_width_m
        return float((orel[corridor] @ fwd).min()) if corridor.any() else np.inf
