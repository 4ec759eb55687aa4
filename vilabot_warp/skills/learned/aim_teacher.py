"""A DAgger teacher for GazeAtObj that decides from the student's own memory, as the field teacher
does for the Find skills.

Why: the classical GazeAtObj plans over its own memory of the object's points and the obstacles
it saw (two-leg plans it keeps to once chosen, poses it tried, instances it dropped), none of
which the student has; a student trained on its labels reached 45.5% on the test homes against
its 79.5%. This teacher reads only what ``EgoMapMemory`` hands the student: the aim features
(``aim.py``: the object in view, its remembered centre, the cheapest lattice direction that puts
the centre pixel on it, and their tests decided), the goal field's look-ahead bearing, the
goal-region flag (``decision_flags``) and the stall flag. So every label is a function of the
student's input.

The rule, per env and step:

1. give up after ``aim_give_up_steps`` (the classical skill's): ``stop``;
2. nothing in view or remembered: reach the scan tilt, then turn left (a full turn at each);
3. the centre pixel on the object and its centre within ``aim_stop_m``: ``stop``;
4. in view, and a lattice direction puts the centre pixel on it within reach: turn (then tilt)
   toward the cheapest;
4b. a side step under way (the memory's ``aim_sidestep_m``: a forward step stalled near the
   object): turn until the object is abeam, then step forward;
5. farther than ``aim_stop_m`` and outside the goal field's region: walk the goal field's
   look-ahead bearing when it reaches the robot, else straight at the object (a stalled step:
   turn left);
6. remembered but out of view: turn, then tilt, back toward it;
7. the nearest pixel of it more than half a lattice step off: turn, then tilt, toward it;
8. within half a step and still missed: a forward step while there is room (the bearing changes
   with the distance), else a turn toward it.
"""

from __future__ import annotations

import numpy as np
import torch

from vilabot_warp.errors import UserError
from vilabot_warp.skills.classical.protocol import action_array, env_id_array, require_actions
from vilabot_warp.skills.learned import aim
from vilabot_warp.skills.learned.memory import EgoMapMemory

#: ``AimTeacher.rule`` codes: which rule of the module docstring chose the last action.
(RULE_GIVE_UP, RULE_SCAN, RULE_STOP, RULE_HIT, RULE_APPROACH, RULE_LOOK_BACK, RULE_OFFSET, RULE_NUDGE,
 RULE_SIDESTEP) = range(1, 10)
ACTIONS = ("stop", "move_forward", "turn_left", "turn_right", "tilt_up", "tilt_down")


class AimTeacher:
    """The rule above for a batch of envs; reads ``memory`` (the student's, after ``observe``).

    ``act(groups)``, ``taken`` and ``reset`` as the field teacher's.
    """

    def __init__(self, memory: EgoMapMemory, action_names):
        if memory.aim is None or not memory.config.decision_flags or not memory.config.fields:
            raise UserError("the aim teacher needs a memory with aim_summary, decision_flags and fields "
                            "(policy.memory_config('gaze_at_obj'))")
        self.memory = memory
        self.num_envs = memory.num_envs
        self.ids = require_actions("AimTeacher", ACTIONS, action_names)
        self.field = 1 + memory.channels.index(memory.config.target_channel)
        self.rule = np.zeros(self.num_envs, np.int8)

    def reset(self, env_ids) -> None:
        env_id_array(env_ids)  # nothing of its own: the memory restarts

    def taken(self, actions) -> None:
        action_array(actions)  # the memory is told by the student's commit

    def act(self, groups, active=None) -> torch.Tensor:
        mem = self.memory
        n, a, bw = self.num_envs, mem.num_actions, mem.bearing_width
        nf = 1 + len(mem.channels)
        bearings = groups["memory"][:, a + 3:a + 3 + nf * bw].reshape(n, nf, bw).numpy()
        proprio = groups["proprio"].numpy().astype(np.float64)
        rc = mem.map.world_to_cell(proprio[:, 0:2])
        out = np.empty(n, np.int64)
        for e in range(n):
            inside = mem.target_field_at(e, rc[e]) <= mem.config.flag_goal_field_m
            out[e] = self._decide(e, mem.aim.features[e], bearings[e, self.field], inside, bool(mem.stalled[e]))
        return torch.from_numpy(out)

    def _decide(self, e: int, f: np.ndarray, bearing: np.ndarray, inside: bool, stalled: bool) -> int:
        ids = self.ids
        if f[aim.GIVE_UP]:
            return self._by(e, RULE_GIVE_UP, ids["stop"])
        if not f[aim.REMEMBERED]:
            side = f[aim.SCAN_TILT_SIDE]
            return self._by(e, RULE_SCAN, ids["turn_left"] if side == 0 else self._tilt(side))
        if f[aim.STOP]:
            return self._by(e, RULE_STOP, ids["stop"])
        if f[aim.SEEN] and f[aim.HIT] and (f[aim.HIT_K] != 0 or f[aim.HIT_J] != 0):
            act = self._turn(f[aim.HIT_K]) if f[aim.HIT_K] != 0 else self._tilt(f[aim.HIT_J])
            return self._by(e, RULE_HIT, act)
        if len(f) > aim.SIDESTEP and f[aim.SIDESTEP] != 0:
            side = f[aim.SIDESTEP_TURN]
            return self._by(e, RULE_SIDESTEP, self._turn(side) if side != 0 else ids["move_forward"])
        if not f[aim.NEAR] and not inside:
            if stalled:
                return self._by(e, RULE_APPROACH, ids["turn_left"])
            side = bearing[-1] if bearing[2] > 0 else f[aim.BEARING_SIDE]
            return self._by(e, RULE_APPROACH, ids["move_forward"] if side == 0 else self._turn(side))
        if not f[aim.SEEN]:
            side = f[aim.BEARING_SIDE]
            return self._by(e, RULE_LOOK_BACK, self._turn(side) if side != 0 else self._tilt(f[aim.ELEVATION]))
        if f[aim.OFFSET_U_SIDE] != 0:
            return self._by(e, RULE_OFFSET, self._turn(f[aim.OFFSET_U_SIDE]))
        if f[aim.OFFSET_V_SIDE] != 0:
            return self._by(e, RULE_OFFSET, self._tilt(f[aim.OFFSET_V_SIDE]))
        if f[aim.ROOM] and not stalled:
            return self._by(e, RULE_NUDGE, ids["move_forward"])
        return self._by(e, RULE_NUDGE, self._turn(f[aim.OFFSET_U]))

    def _turn(self, side) -> int:
        return self.ids["turn_left"] if side > 0 else self.ids["turn_right"]

    def _tilt(self, side) -> int:
        return self.ids["tilt_up"] if side > 0 else self.ids["tilt_down"]

    def _by(self, e: int, rule: int, action: int) -> int:
        self.rule[e] = rule
        return action
