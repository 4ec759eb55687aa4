"""What a composed episode did, step by step: enough to draw it from above and to render its camera.

The composed runner records one ``EpisodeTrace`` per episode it is asked to picture (``--video N``
and the Fig. 1 pictures); ``eval.figures`` and ``eval.video`` turn a trace into a PNG or an MP4 by
re-rendering the robot's camera from the recorded poses (with RGB), so the run itself never pays
for RGB. Saved as one ``.npz`` per episode (``save`` / ``load``).
"""

from __future__ import annotations

import json
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np


@dataclass
class EpisodeTrace:
    """One composed episode. Row t is the state *before* step t; the last row is the final state.

    Attributes:
        scene: the home's name; episode: the episode number; task: "V1.1" ...; query: the request.
        plan: the plan's steps (empty when the planner refused).
        stage_names: (S,) the skills run, in order (e.g. find_per, find_obj, gaze_at_obj, ...).
        stage_success: (S,) bool each stage's success test.
        stage_end: (S,) int row index at which each stage ended.
        plan_step: (S,) int index into ``plan`` each stage carries out (-1: before the request).
        goal_text: (S,) what each stage sought, in words.
        base_xy: (T, 2) m; base_yaw: (T,) rad; head_pan, head_tilt: (T,) rad; lift, extension: (T,) m.
        held: (T,) instance id held (0 = none).
        moved_object: (T,) instance id of the object moved from its stage pose (0 = none);
            object_motion: (T, 4) its (dx, dy, dz, dyaw) from there (m, rad).
        person: the episode's person (instance id); person_motion: (T, 4) (dx, dy, 0, dyaw) of that
            person from their stage pose (m, rad); person_xy: (T, 2) where they are, m.
        stage_of_row: (T,) int index into ``stage_names`` of the stage each row belongs to.
    """

    scene: str
    episode: int
    task: str
    query: str
    plan: list = field(default_factory=list)
    stage_names: list = field(default_factory=list)
    stage_success: list = field(default_factory=list)
    stage_end: list = field(default_factory=list)
    plan_step: list = field(default_factory=list)
    goal_text: list = field(default_factory=list)
    base_xy: np.ndarray = None
    base_yaw: np.ndarray = None
    head_pan: np.ndarray = None
    head_tilt: np.ndarray = None
    lift: np.ndarray = None
    extension: np.ndarray = None
    held: np.ndarray = None
    moved_object: np.ndarray = None
    object_motion: np.ndarray = None
    person: int = 0
    person_motion: np.ndarray = None
    person_xy: np.ndarray = None
    stage_of_row: np.ndarray = None

    ARRAYS = ("base_xy", "base_yaw", "head_pan", "head_tilt", "lift", "extension", "held", "moved_object",
              "object_motion", "person_motion", "person_xy", "stage_of_row")

    def save(self, path: str | Path) -> Path:
        path = Path(path)
        meta = {k: v for k, v in asdict(self).items() if k not in self.ARRAYS}
        np.savez_compressed(path, meta=np.array(json.dumps(meta)), **{k: getattr(self, k) for k in self.ARRAYS})
        return path

    @staticmethod
    def load(path: str | Path) -> EpisodeTrace:
        with np.load(path, allow_pickle=False) as z:
            meta = json.loads(str(z["meta"]))
            return EpisodeTrace(**meta, **{k: z[k] for k in EpisodeTrace.ARRAYS})


class TraceRecorder:
    """Accumulates the rows of one env's episode while the runner steps (numpy copies)."""

    def __init__(self, scene: str, episode: int, task: str, query: str, person: int):
        self.trace = EpisodeTrace(scene=scene, episode=episode, task=task, query=query, person=person)
        self.rows: dict[str, list] = {k: [] for k in EpisodeTrace.ARRAYS}

    def record(self, env, i: int, stage_index: int) -> None:
        """Append env ``i``'s current state as a row of stage ``stage_index``."""
        s = env.state
        walking = bool(env.episode.walk_len[i] > 1)
        row = {
            "base_xy": s.base_xy[i].numpy().copy(), "base_yaw": float(s.base_yaw[i]),
            "head_pan": float(s.head_pan[i]), "head_tilt": float(s.head_tilt[i]),
            "lift": float(s.lift[i]), "extension": float(s.extension[i]), "held": int(s.held[i]),
            "moved_object": int(s.moved_object[i]), "object_motion": s.object_motion[i].numpy().copy(),
            "person_motion": np.array([*(s.human_xy[i] - s.human_home_xy[i]).tolist(), 0.0,
                                       float(s.human_dyaw[i])], np.float32) if walking else np.zeros(4, np.float32),
            "person_xy": s.human_xy[i].numpy().copy(), "stage_of_row": stage_index,
        }
        for k, v in row.items():
            self.rows[k].append(v)

    def end_stage(self, name: str, success: bool, plan_step: int, goal_text: str) -> None:
        t = self.trace
        t.stage_names.append(name)
        t.stage_success.append(bool(success))
        t.stage_end.append(len(self.rows["base_xy"]) - 1)
        t.plan_step.append(int(plan_step))
        t.goal_text.append(goal_text)

    def finish(self, plan: list) -> EpisodeTrace:
        t = self.trace
        t.plan = list(plan)
        for k, v in self.rows.items():
            setattr(t, k, np.asarray(v))
        return t
