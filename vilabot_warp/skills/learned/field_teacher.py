"""A DAgger teacher for the Find skills that decides from the student's own memory.

Why: the classical explorer plans on its own 0.05 m map with its own rules (cached paths, the
nearest frontier by its planner, stand-off spots), and which frontier it heads for is not a
function of the map the student keeps: a hand-written follower of the student's fields agreed
with it on only 71% of its states (README, "FindPer, why imitation stalls"), and a student
trained on labels it cannot predict swings left and right in place. This teacher acts only on
what ``EgoMapMemory`` hands the student (its geodesic fields, their look-ahead bearings, its
semantic map, the step count, whether the last step stalled), so every label is a function of
the student's input and can be imitated exactly; PPO then improves on it.

The rule, per env and step (``FieldTeacherConfig`` holds the figures):

1. the first ``spin_steps`` steps: turn left (map the surroundings, as the explorer does);
2. the target seen and within ``stop_m`` of the base (FindPer: its cells' centroid; the others:
   its nearest cell, once inside the goal field's region), or inside that region with the last
   forward step stalled (it cannot come closer): face it, then ``stop``;
3. a forward step that stalled: turn left (the bump is marked; the fields catch up within
   ``MemoryConfig.field_every`` steps);
4. inside the goal region but farther (FindPer's centroid lies behind the surface seen): walk at
   the target;
5. the target's field reaches the robot: walk its look-ahead bearing (forward within
   ``heading_tol_rad``, else turn toward it);
6. FindObj, standing by a start receptacle not looked at yet (``MemoryConfig.inspect_channel``):
   turn to it; else the frontier field's bearing the same way (its goals include the stand-off
   cells of the start receptacles not looked at yet);
7. nothing reachable: turn left ``exhausted_turns`` times, then ``stop``.

The target is where the memory's ``target_summary`` puts it; FindObj's is a goal-object cell
within ``MemoryConfig.goal_on_m`` of a start-receptacle cell (an object on a receptacle of the
start category), as the classical FindObj's.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import torch

from vilabot_warp.conventions import TURN_STEP_RAD, wrap_angle
from vilabot_warp.errors import UserError
from vilabot_warp.skills.classical.protocol import action_array, env_id_array, require_actions
from vilabot_warp.skills.learned.memory import EgoMapMemory

#: Per Find skill: the semantic channel whose field leads to the target, and whether the stop
#: distance is measured to the target cells' centroid (FindPer's success is to the person's centre).
TARGETS = {"find_per": ("person", True), "find_tar": ("target_receptacle", False),
           "find_obj": ("goal_object", False)}


#: ``FieldTeacher.rule`` codes: which rule of the module docstring chose the last action.
RULE_SPIN, RULE_STALL, RULE_FACE, RULE_CLOSE_IN, RULE_TARGET, RULE_FRONTIER, RULE_EXHAUSTED, RULE_INSPECT = range(1, 9)


@dataclass(frozen=True)
class FieldTeacherConfig:
    """Attributes:
    spin_steps: turns in place at the start, steps.
    stop_m: stop once the target is this close (centroid or nearest cell, see ``TARGETS``), m.
    goal_field_m: the target-field distance at which the robot counts as inside its goal region
        (free cells within ``MemoryConfig.goal_radius_m`` of the target), m.
    face_tol_rad: stop once the target's centroid is this close to the camera heading, rad.
    heading_tol_rad: walk once the look-ahead bearing is this close to ahead, rad.
    exhausted_turns: with nothing reachable, turn this many times, then stop.
    """

    spin_steps: int = 36
    stop_m: float = 0.7
    goal_field_m: float = 0.05
    cluster_m: float = 0.9
    face_tol_rad: float = float(np.deg2rad(12.0))
    heading_tol_rad: float = 0.6 * TURN_STEP_RAD
    exhausted_turns: int = 36


def default_config(skill: str) -> FieldTeacherConfig:
    """The classical skill's figures for ``skill`` (FindPer stops at 0.7 m of the centroid; the
    receptacle skills stop inside the goal region). Where the target is (its cells, their centre)
    is the memory's ``target_summary``, with the memory's figures."""
    if skill == "find_per":
        return FieldTeacherConfig()
    return FieldTeacherConfig(stop_m=0.6)


def flag_settings(skill: str, config: FieldTeacherConfig) -> dict:
    """The ``MemoryConfig`` fields whose ``decision_flags`` decide this teacher's tests for ``skill``."""
    return {"flag_spin_steps": config.spin_steps, "flag_stop_m": config.stop_m,
            "flag_stop_to_centre": TARGETS[skill][1], "flag_face_rad": config.face_tol_rad,
            "flag_goal_field_m": config.goal_field_m}


def flag_settings_of(memory) -> dict:
    """The same fields of a ``MemoryConfig``."""
    return {k: getattr(memory, k) for k in ("flag_spin_steps", "flag_stop_m", "flag_stop_to_centre",
                                            "flag_face_rad", "flag_goal_field_m")}


class FieldTeacher:
    """The rule above for a batch of envs; reads ``memory`` (the student's, after ``observe``).

    ``act(groups)`` takes the student's groups (the memory vector holds the bearings); ``taken``
    and ``reset`` as every ``Controller``.
    """

    def __init__(self, skill: str, memory: EgoMapMemory, action_names, config: FieldTeacherConfig | None = None):
        if skill not in TARGETS:
            raise UserError(f"the field teacher drives the Find skills {tuple(TARGETS)}, not {skill!r}")
        if not (memory.config.fields and memory.config.waypoint_m > 0):
            raise UserError("the field teacher needs a memory with fields and look-ahead bearings (waypoint_m > 0)")
        channel, self.to_centroid = TARGETS[skill]
        if channel not in memory.channels:
            raise UserError(f"{skill}: the memory has no {channel!r} channel ({memory.channels})")
        if memory.config.target_channel != channel:
            raise UserError(f"the field teacher of {skill} needs a memory whose target_channel is {channel!r} "
                            f"(policy.memory_config), not {memory.config.target_channel!r}")
        self.skill, self.memory = skill, memory
        self.config = config or default_config(skill)
        if memory.config.decision_flags and flag_settings(skill, self.config) != flag_settings_of(memory.config):
            raise UserError(f"the memory's decision flags test {flag_settings_of(memory.config)}, the field teacher "
                            f"{flag_settings(skill, self.config)}: the student would read other tests than its teacher's")
        self.num_envs = memory.num_envs
        self.ids = require_actions("FieldTeacher", ("stop", "move_forward", "turn_left", "turn_right"), action_names)
        self.channel = memory.channels.index(channel)
        self.no_way = np.zeros(self.num_envs, np.int64)
        self.rule = np.zeros(self.num_envs, np.int8)  # which RULE_* chose each env's last action

    def reset(self, env_ids) -> None:
        self.no_way[env_id_array(env_ids)] = 0

    def taken(self, actions) -> None:
        action_array(actions)  # nothing to remember: the memory is told by the student's commit

    def act(self, groups, active=None) -> torch.Tensor:
        mem = self.memory
        n = self.num_envs
        a = mem.num_actions
        nf = 1 + len(mem.channels)
        bearings = groups["memory"][:, a + 3:a + 3 + nf * mem.bearing_width].reshape(n, nf, mem.bearing_width).numpy()
        proprio = groups["proprio"].numpy().astype(np.float64)
        xy = proprio[:, 0:2]
        self.pan = proprio[:, 4]
        cam_yaw = np.arctan2(proprio[:, 2], proprio[:, 3]) + self.pan
        rc = mem.map.world_to_cell(xy)
        out = np.empty(n, np.int64)
        for e in range(n):
            out[e] = self._decide(e, bearings[e], xy[e], cam_yaw[e], rc[e])
        return torch.from_numpy(out)

    def _decide(self, e, bearings, xy, cam_yaw, rc) -> int:
        mem, cfg, ids = self.memory, self.config, self.ids
        if mem.steps[e] < cfg.spin_steps:
            return self._by(e, RULE_SPIN, ids["turn_left"])
        found = mem.target_summary(e, xy)
        field = 1 + self.channel
        if found is not None:
            nearest, centre = found
            bearing = np.arctan2(centre[1] - xy[1], centre[0] - xy[0])
            near = float(np.linalg.norm(centre - xy)) if self.to_centroid else nearest
            inside = mem.target_field_at(e, rc) <= cfg.goal_field_m
            # Close enough, or in the goal region and blocked from closing in (a person's body,
            # a chair in the way): face the target and stop.
            if near <= cfg.stop_m or (inside and (mem.stalled[e] or not self.to_centroid)):
                return self._by(e, RULE_FACE, self._face(bearing - cam_yaw, ids["stop"]))
            if mem.stalled[e]:
                return self._by(e, RULE_STALL, ids["turn_left"])
            if inside:
                # In the goal region but not yet close (FindPer's centroid lies behind the seen
                # surface): walk straight at the target.
                base = cam_yaw - self.pan[e]
                return self._by(e, RULE_CLOSE_IN, self._walk(np.array([np.cos(bearing - base), np.sin(bearing - base)])))
            if bearings[field, 2] > 0:
                return self._by(e, RULE_TARGET, self._walk(bearings[field]))
        if mem.stalled[e]:
            return self._by(e, RULE_STALL, ids["turn_left"])
        act = self._face_pending(e, xy, cam_yaw)
        if act is not None:
            return self._by(e, RULE_INSPECT, act)
        if bearings[0, 2] > 0:
            self.no_way[e] = 0
            return self._by(e, RULE_FRONTIER, self._walk(bearings[0]))
        self.no_way[e] += 1
        return self._by(e, RULE_EXHAUSTED, ids["turn_left"] if self.no_way[e] <= cfg.exhausted_turns else ids["stop"])

    def _face_pending(self, e, xy, cam_yaw):
        """Standing by an inspect-channel cell not looked at yet: a turn toward the nearby ones
        (looking marks them), or None (none near, or no inspect channel)."""
        mem = self.memory
        if mem.inspect_index is None:
            return None
        found = mem.pending_summary(e, xy)
        if found is None or found[0] > mem.config.inspect_stand_m + mem.config.inspect_cluster_m:
            return None
        c = found[1]
        # Faced: None, and the next observation marks them looked at.
        return self._face(np.arctan2(c[1] - xy[1], c[0] - xy[0]) - cam_yaw, None)

    def _face(self, err: float, faced):
        """A turn toward a bearing ``err`` (rad) off the camera heading, or ``faced`` within
        ``face_tol_rad``."""
        err = float(wrap_angle(err))
        if abs(err) <= self.config.face_tol_rad:
            return faced
        return self.ids["turn_left"] if err > 0 else self.ids["turn_right"]

    def _by(self, e: int, rule: int, action: int) -> int:
        self.rule[e] = rule
        return action

    def _walk(self, bearing) -> int:
        err = float(np.arctan2(bearing[1], bearing[0]))
        if abs(err) <= self.config.heading_tol_rad:
            return self.ids["move_forward"]
        return self.ids["turn_left"] if err > 0 else self.ids["turn_right"]


def memory_teacher(skill: str, memory: EgoMapMemory, action_names):
    """The teacher of ``skill`` that reads ``memory``: the field teacher (Find skills), the aim
    teacher (GazeAtObj, ``aim_teacher.py``) or the place teacher (PlaceObj, ``place.py``)."""
    if skill == "gaze_at_obj":
        from vilabot_warp.skills.learned.aim_teacher import AimTeacher

        return AimTeacher(memory, action_names)
    if skill == "place_obj":
        from vilabot_warp.skills.learned.place import PlaceTeacher

        return PlaceTeacher(memory, action_names)
    return FieldTeacher(skill, memory, action_names)


class FieldTeacherPolicy:
    """The field teacher (or GazeAtObj's aim teacher, PlaceObj's place teacher) driving on its own (``vilabot skill-eval
    --policy field-teacher``): its memory, observed, asked and told the action each step; the level
    a student of it aims at."""

    def __init__(self, skill: str, num_envs: int, channels, action_names, intrinsics):
        from vilabot_warp.skills.learned.policy import memory_config

        self.memory = EgoMapMemory(num_envs, channels, len(action_names), intrinsics, memory_config(skill), action_names)
        self.teacher = memory_teacher(skill, self.memory, action_names)
        self.forward_action = tuple(action_names).index("move_forward")

    def reset(self, env_ids) -> None:
        self.memory.reset(env_ids)
        self.teacher.reset(env_ids)

    def __call__(self, obs) -> torch.Tensor:
        groups = self.memory.observe(obs)
        actions = self.teacher.act({"memory": groups["memory"], "proprio": obs["proprio"].detach().cpu()})
        self.memory.commit(actions, self.forward_action)
        return actions
