"""The composed run: each env of a batch carries one episode through its plan, skill by skill.

Stages, one robot state carried through (``HomeEnv.begin_stage``):

    V1: FindPer -> (request, plan) -> FindObj -> GazeAtObj -> PickObj -> FindTar   -> PlaceObj
    V2: FindPer -> (request, plan) -> FindObj -> GazeAtObj -> PickObj -> FindPer again -> PlaceObj (hand over)

A plan cursor per env says which stage it is in; the envs of a batch are in different stages at
one step, and each skill's policy acts for the envs in its stage. A stage that fails ends the
episode; so does the paper's limit of 2,050 steps in all. The table's columns: FindPer (stage 1),
FindObj, PickObj (gaze and grasp), FindTar (the receptacle, or the person found again), Overall
(the place / hand-over, i.e. the whole plan).

Every episode's result depends only on its own seed: env ``i`` of the batch runs episodes of home
``i mod H`` one after another and, once that home's queue is empty, takes over episodes of the home
with the most left (the env moves to that home; homes differ in episode length, and without this
the batch ran on with a few envs busy and the rest casting for nothing). Worker processes share
those queues (``HomeQueues`` over a shared cursor per home), so they end together instead of one
finishing its fixed share while the other runs on. The policies keep per-env memory that a stage
start resets and nothing is shared between envs, so any split of the episodes over workers, and
any env an episode lands on, gives the same lines.
"""

from __future__ import annotations

import contextlib
import dataclasses
import inspect
import math
from collections.abc import Callable, Sequence

import numpy as np
import torch

from vilabot_warp.env.task import StageGoal
from vilabot_warp.eval.composed_episodes import TASKS, ComposedEpisode, start_spec, told_receptacle
from vilabot_warp.eval.episode_trace import TraceRecorder

MAX_STEPS = 2050
COLUMNS = ("FindPer", "FindObj", "PickObj", "FindTar", "Overall")
#: (skill, the table column its success feeds (None: none of its own), plan step index it carries out).
STAGES = {
    "relocate": (("find_per", "FindPer", -1), ("find_obj", "FindObj", 0), ("gaze_at_obj", None, 1),
                 ("pick_obj", "PickObj", 1), ("find_tar", "FindTar", 2), ("place_obj", "Overall", 3)),
    "deliver": (("find_per", "FindPer", -1), ("find_obj", "FindObj", 0), ("gaze_at_obj", None, 1),
                ("pick_obj", "PickObj", 1), ("find_per", "FindTar", 2), ("place_obj", "Overall", 2)),
}
SKILLS = ("find_per", "find_obj", "gaze_at_obj", "pick_obj", "find_tar", "place_obj")


@dataclasses.dataclass
class _Slot:
    """An env's episode in progress."""

    episode: ComposedEpisode
    plan: object  # planner.plan.Plan or None
    refusal: str | None
    stage: int = 0
    stage_steps: dict = dataclasses.field(default_factory=dict)
    success: dict = dataclasses.field(default_factory=lambda: dict.fromkeys(COLUMNS, False))
    collisions: int = 0
    recorder: TraceRecorder | None = None


def _plan_ok(episode: ComposedEpisode, plan) -> bool:
    """The plan fetches an object the request accepts (and, in V1, to the requested receptacle)."""
    if plan is None or plan.object not in episode.accepted:
        return False
    return TASKS[episode.task][0] != "relocate" or plan.receptacle == episode.target


class HomeQueues:
    """The episodes still to run, per home, in their given order, taken one at a time.

    Args:
        episodes: the episodes (``episode.home`` indexes ``0..num_homes-1``).
        num_homes: H.
        cursors: how many of each home's episodes are taken, (H,) ints; a ``multiprocessing.Array``
            shared by worker processes that were all given the same ``episodes``, or None (this
            process alone).
    """

    def __init__(self, episodes: Sequence[ComposedEpisode], num_homes: int, cursors=None):
        self._lists = [[] for _ in range(num_homes)]
        for ep in episodes:
            self._lists[ep.home].append(ep)
        if cursors is not None and len(cursors) != num_homes:
            raise ValueError(f"{len(cursors)} shared cursors for {num_homes} homes")
        self._cursors = [0] * num_homes if cursors is None else cursors
        self._lock = contextlib.nullcontext() if cursors is None else cursors.get_lock()

    def take(self, home: int) -> ComposedEpisode | None:
        """The next episode of ``home``, else of the home with the most left (lowest index on a
        tie); None when no home has any left."""
        with self._lock:
            left = [len(eps) - c for eps, c in zip(self._lists, self._cursors)]
            h = home if left[home] else max(range(len(left)), key=left.__getitem__)
            if not left[h]:
                return None
            self._cursors[h] += 1
            return self._lists[h][self._cursors[h] - 1]


class ComposedRunner:
    """Runs composed episodes on a ``HomeEnv`` built over all six skills (``auto_reset`` off).

    Args:
        env: the batched env; env ``i`` starts in home ``i mod len(env.scenes)``.
        policies: skill name -> (act(obs[, active]) -> actions, reset(env_ids)).
        plan_of: episode -> (Plan or None, refusal reason or None): the planner's answer.
        seed: the episode seed (for the told receptacle).
        trace_keys: episode keys to record an ``EpisodeTrace`` of.
    """

    def __init__(self, env, policies: dict, plan_of: Callable, seed: int = 0, trace_keys=()):
        self.env, self.policies, self.plan_of, self.seed = env, policies, plan_of, seed
        self.trace_keys = set(trace_keys)
        self._takes_active = {k: "active" in inspect.signature(act).parameters for k, (act, _) in policies.items()}
        self._tasks = {t.name: t for t in env.tasks}

    def run(self, episodes, on_done: Callable[[dict, object], None], cursors=None) -> None:
        """Run ``episodes``; ``on_done(record, trace_or_None)`` as each ends (in the order they end).
        ``cursors``: shared with other processes running the same ``episodes`` (``HomeQueues``)."""
        env = self.env
        queues = HomeQueues(episodes, len(env.scenes), cursors)
        slots: list[_Slot | None] = [None] * env.num_envs
        for i in range(env.num_envs):
            slots[i] = self._start(i, queues)
        obs = env.refresh()  # the first view of every env's first episode
        # Only the envs with an episode are cast (with gt segmentation; see ``HomeEnv.set_live``).
        env.set_live([s is not None for s in slots])
        try:
            with torch.inference_mode():
                while any(s is not None for s in slots):
                    actions = self._act(obs, slots)
                    if self.trace_keys:
                        for i, slot in enumerate(slots):
                            if slot is not None and slot.recorder is not None:
                                slot.recorder.record(env, i, slot.stage)
                    obs, _, dones, extras = env.step(actions)
                    moved = []  # a new episode or a stowed arm: the camera must see it before acting
                    for i, slot in enumerate(slots):
                        if slot is None:
                            continue
                        timed_out = int(env.state.clock[i]) >= MAX_STEPS
                        if bool(dones[i]) or timed_out:
                            ok = bool(extras["success"][i]) and bool(dones[i])
                            moved.append(i)
                            if not self._advance(i, slot, ok, int(extras["episode_steps"][i]), timed_out):
                                on_done(self._record(i, slot, timed_out), self._finish_trace(i, slot))
                                slots[i] = self._start(i, queues)
                    if moved:
                        env.set_live([s is not None for s in slots])
                        # The others' state is as the step left it and rendered it.
                        obs = env.refresh(moved)
        finally:
            env.set_live(None)  # the env casts every camera again for whoever uses it next

    # ---- one env's plan cursor -------------------------------------------------------------------
    def _stages(self, slot: _Slot):
        return STAGES[TASKS[slot.episode.task][0]]

    def _start(self, i: int, queues: HomeQueues) -> _Slot | None:
        """Env ``i`` starts the next episode at FindPer (None: nothing left): of its own home's
        queue, else of the home with the most episodes left (lowest index on a tie)."""
        env = self.env
        ep = queues.take(i % len(env.scenes))
        if ep is None:
            return None
        plan, refusal = self.plan_of(ep)
        slot = _Slot(episode=ep, plan=plan, refusal=refusal)
        scene = env.scenes[ep.home]
        env.state.scene[i] = ep.home  # the env moves to the episode's home
        env.state.episode[i] = ep.episode
        env.state.skill[i] = env.task_index("find_per")
        goal = self._tasks["find_per"].stage_goal(scene, StageGoal(person=ep.person), np.array(ep.start_xy),
                                                  scene.center[ep.person, :2])
        start = start_spec(ep)
        env.set_episode(i, dataclasses.replace(goal, start_xy=start.start_xy, start_yaw=start.start_yaw,
                                               head_tilt=start.head_tilt, lift=start.lift, person=ep.person),
                        render=False)
        self.policies["find_per"][1](torch.tensor([i]))
        if ep.key in self.trace_keys:
            slot.recorder = TraceRecorder(ep.scene, ep.episode, ep.task, ep.query, ep.person)
        return slot

    def _advance(self, i: int, slot: _Slot, ok: bool, steps: int, timed_out: bool) -> bool:
        """The current stage of env ``i`` ended; start the next one. False: the episode is over."""
        env = self.env
        stages = self._stages(slot)
        skill, column, plan_step = stages[slot.stage]
        label = column or skill
        slot.stage_steps[label if label not in slot.stage_steps else f"{label}#2"] = steps
        slot.collisions += int(env.state.collisions[i])
        if column:
            slot.success[column] = ok
        if slot.recorder is not None:
            slot.recorder.end_stage(skill, ok, plan_step, self._goal_text(slot))
        if not ok or timed_out:
            return False
        if slot.stage == 0:  # the person heard the request: the plan must be one that serves it
            if slot.plan is None or not _plan_ok(slot.episode, slot.plan):
                return False
            if slot.episode.walks:
                env.start_walk([i])
        if slot.stage + 1 >= len(stages):
            return False
        slot.stage += 1
        next_skill = stages[slot.stage][0]
        scene = env.scenes[slot.episode.home]
        plan = slot.plan
        goal = StageGoal(object_category=plan.object,
                         start_receptacle=told_receptacle(scene, slot.episode, plan.object, self.seed),
                         target_receptacle=plan.receptacle or "", to_person=plan.receptacle is None,
                         person=slot.episode.person)
        s = env.state
        if self._tasks[next_skill].navigates:
            slot.stage_steps["stow"] = slot.stage_steps.get("stow", 0) + self._stow(i)
        spec = self._tasks[next_skill].stage_goal(scene, goal, s.base_xy[i].numpy(), s.human_xy[i].numpy())
        env.begin_stage(i, next_skill, spec, render=False)
        self.policies[next_skill][1](torch.tensor([i]))
        return True

    def _stow(self, i: int) -> int:
        """Put env ``i``'s arm and head in the navigation posture (retracted, lift and tilt stowed)
        before a navigation stage, charging the clock the steps those joint motions take; the steps."""
        from vilabot_warp.robot import arm, gripper

        s = self.env.state
        steps = (math.ceil(round(float(s.extension[i]) / arm.EXTEND_STEP_M, 6))
                 + math.ceil(round(abs(float(s.lift[i]) - arm.STOW_LIFT_M) / arm.LIFT_STEP_M, 6))
                 + math.ceil(round(abs(float(s.head_tilt[i]) - arm.STOW_TILT_RAD) / arm.TILT_STEP_RAD, 6))
                 + math.ceil(round(abs(float(s.head_pan[i])) / arm.PAN_STEP_RAD, 6)))
        s.extension[i], s.lift[i] = 0.0, arm.STOW_LIFT_M
        s.head_tilt[i], s.head_pan[i] = arm.STOW_TILT_RAD, 0.0
        s.clock[i] += steps
        gripper.carry(s, self.env.tables.inst_center)
        return steps

    def _goal_text(self, slot: _Slot) -> str:
        skill = self._stages(slot)[slot.stage][0]
        if slot.stage == 0 or skill == "find_per":
            return "the person"
        if skill in ("find_obj", "gaze_at_obj", "pick_obj"):
            return slot.plan.object
        return slot.plan.receptacle or "the person"

    def _act(self, obs, slots) -> torch.Tensor:
        env = self.env
        actions = torch.zeros(env.num_envs, dtype=torch.long)
        skill_of = env.state.skill
        for k, task in enumerate(env.tasks):
            mine = torch.tensor([s is not None for s in slots]) & (skill_of == k)
            if not mine.any():
                continue
            act, _ = self.policies[task.name]
            view = env.view_for(obs, task)
            a = act(view, mine.numpy()) if self._takes_active[task.name] else act(view)
            actions[mine] = torch.as_tensor(a, dtype=torch.long)[mine]
        # An env with no episode left idles on its current skill's first action (never read).
        return actions

    def _record(self, i: int, slot: _Slot, timed_out: bool) -> dict:
        ep, env = slot.episode, self.env
        stages = self._stages(slot)
        failed = next((stages[k][0] for k in range(len(stages)) if k == slot.stage), None)
        if slot.success["Overall"]:
            ended = "done"
        elif timed_out:
            ended = f"time-out in {failed}"
        elif slot.stage == 0 and slot.success["FindPer"]:
            ended = f"plan: {slot.refusal}" if slot.plan is None else "plan: wrong object or target"
        else:
            ended = f"{failed} failed"
        return {
            "scene": ep.scene, "episode": ep.episode, "task": ep.task,
            "query": ep.query, "query_type": ep.query_type, "request_id": ep.request_id,
            "plan": list(slot.plan.steps) if slot.plan is not None else None,
            "plan_ok": _plan_ok(ep, slot.plan), "person_walks": ep.walks,
            "steps": int(env.state.clock[i]), "collisions": slot.collisions,
            "stage_steps": slot.stage_steps, "ended": ended,
            "success": dict(slot.success),
        }

    def _finish_trace(self, i: int, slot: _Slot):
        if slot.recorder is None:
            return None
        slot.recorder.record(self.env, i, slot.stage)  # the final state
        return slot.recorder.finish(list(slot.plan.steps) if slot.plan is not None else [])
