"""Per-episode records and pictures for ``vilabot skill-eval --trace DIR``.

Why an episode failed is easier to see than to read: for every episode the tracer writes one
line of ``episodes.jsonl`` (home, episode, skill, what was sought, success, why it ended, steps,
SPL (null for the skills without a navigation goal), start and final base position, the distance
from there to the nearest goal point), and for every failed one a top-down PNG of the home's free
space with the base's path, where it started and stopped, and the goal points (the viewpoints
that count, or the person), titled with what was sought and why the episode ended.

The env resets a finished episode inside ``step``, so the tracer copies what it draws (the
path so far and the goal points) before each step, for the envs still running.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from vilabot_warp.errors import UserError


class EpisodeTracer:
    """Collects each env's path and goals while ``skill-eval`` runs; writes them as episodes end.

    Args:
        out_dir: created if missing; gets ``episodes.jsonl`` and ``fail_<home>_<episode>.png``.
        num_envs: the env's batch size.
        draw_all: draw the successful episodes too (``ok_<home>_<episode>.png``).
    """

    def __init__(self, out_dir: str | Path, num_envs: int, draw_all: bool = False):
        self.out_dir = Path(out_dir)
        self.draw_all = draw_all
        try:
            self.out_dir.mkdir(parents=True, exist_ok=True)
        except OSError as error:  # a file in the way, no permission: one line, not a traceback
            raise UserError(f"--trace {out_dir}: cannot make that folder ({error.strerror or error})") from error
        self.paths: list[list[np.ndarray]] = [[] for _ in range(num_envs)]
        self.goals: list[np.ndarray] = [np.zeros((0, 2), np.float32)] * num_envs
        self.person: list[bool] = [False] * num_envs
        self.sought: list[str] = [""] * num_envs
        self.records = self.out_dir / "episodes.jsonl"
        self.records.write_text("")

    def before_step(self, env) -> None:
        """Note every env's base position and current goal points (world xy, m)."""
        s = env.state
        xy = s.base_xy.detach().cpu().numpy()
        hxy = s.human_xy.detach().cpu().numpy()
        for i in range(env.num_envs):
            if not self.paths[i]:  # a new episode: its goals
                task = env.task_of(i)
                self.person[i] = task.name == "find_per" or bool(env.to_person[i])
                self.sought[i] = describe_goal(env, i)
                if not self.person[i]:
                    valid = env.vp_valid[i].detach().cpu().numpy()
                    self.goals[i] = env.vp_xy[i].detach().cpu().numpy()[valid].copy()
            if self.person[i]:  # follow a walking person (V2): the goal is where they are now
                self.goals[i] = hxy[i][None].copy()
            self.paths[i].append(xy[i].copy())

    def episode_done(self, env, i: int, scene_index: int, episode: int, stats: dict, final_xy: np.ndarray,
                     timed_out: bool = False) -> None:
        """Write env ``i``'s finished episode (``stats``: the env's per-env episode stats;
        ``timed_out``: it hit the step limit rather than taking its terminal action)."""
        path = np.array(self.paths[i] + [final_xy], np.float64)
        goals = self.goals[i]
        scene = env.scenes[scene_index]
        to_goal = float(np.linalg.norm(goals - final_xy, axis=1).min()) if len(goals) else None
        task = env.task_of(i)
        ended = "time-out" if timed_out else f"took {task.terminal_action}"
        spl = round(float(stats["spl"][i]), 4) if task.navigates else None
        record = {"home": scene.scene.name, "episode": int(episode), "skill": task.name, "goal": self.sought[i],
                  "success": bool(stats["success"][i]), "ended": ended,
                  "steps": int(stats["steps"][i]), "spl": spl,
                  "start_xy": [round(float(v), 3) for v in path[0]],
                  "final_xy": [round(float(v), 3) for v in final_xy],
                  "final_distance_to_goal_m": None if to_goal is None else round(to_goal, 3)}
        if self.draw_all or not record["success"]:
            record["picture"] = str(self._draw(scene, path, goals, self.person[i], record))
        with self.records.open("a") as f:
            f.write(json.dumps(record) + "\n")
        self.paths[i] = []

    def _draw(self, scene, path, goals, person: bool, record: dict) -> Path:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        free, origin, cell = scene.free, scene.origin, scene.cell_m
        h, w = free.shape
        fig, ax = plt.subplots(figsize=(7, 7 * h / max(w, 1) + 0.6))
        ax.imshow(free, origin="lower", cmap="gray", extent=(origin[0], origin[0] + w * cell,
                                                              origin[1], origin[1] + h * cell))
        if len(goals):
            if person:
                ax.plot(goals[:, 0], goals[:, 1], "*", color="tab:red", ms=16, label="person")
            else:
                ax.plot(goals[:, 0], goals[:, 1], ".", color="tab:blue", ms=3, label="viewpoints")
        ax.plot(path[:, 0], path[:, 1], "-", color="tab:purple", lw=1.2, label="base path")
        ax.plot(*path[0], "o", color="tab:green", ms=8, label="start")
        ax.plot(*path[-1], "X", color="tab:orange", ms=10, label="end")
        outcome = "succeeded" if record["success"] else "failed"
        ax.set_title(f"{record['home']} episode {record['episode']}, {record['skill']}: {record['goal']}\n"
                     f"{outcome} after {record['steps']} steps ({record['ended']}), "
                     f"{record['final_distance_to_goal_m']} m from the nearest goal", fontsize=9)
        ax.set_xlabel("x (m)")
        ax.set_ylabel("y (m)")
        # Below the map, not over it: a legend inside covered the end marker.
        ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.08), ncol=5, fontsize=8, frameon=False)
        fig.tight_layout()
        path_png = self.out_dir / f"{'ok' if record['success'] else 'fail'}_{record['home']}_{record['episode']:04d}.png"
        fig.savefig(path_png, dpi=80, bbox_inches="tight")
        plt.close(fig)
        return path_png


def describe_goal(env, i: int) -> str:
    """What env ``i``'s current skill seeks, in words (its channels' classes, or the person)."""
    task = env.task_of(i)
    names = env.tables.class_ids
    by_id = {v: k for k, v in names.items()}
    classes = {ch: by_id.get(int(env.episode.channel_class[i, env.channel_names.index(ch)]), "")
               for ch in task.channels}
    if task.name == "find_per" or bool(env.to_person[i]):
        return "the person" if task.name == "find_per" else "hand over to the person"
    if "goal_object" in classes and classes.get("start_receptacle"):
        return f"{classes['goal_object']} on a {classes['start_receptacle']}"
    if "goal_object" in classes:
        return f"{classes['goal_object']}"
    return f"a {classes.get('target_receptacle', '?')}"

