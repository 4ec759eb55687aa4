"""``vilabot eval``: the paper's Table I, end to end, resumable, on one process, several, or Ray.

The driver checks every argument first (nothing is written before), builds the homes (cached),
draws the seeded episodes of each task, asks the planner for each request's plan, skips what
``DIR/episodes.jsonl`` already holds, runs the rest (``ComposedRunner``, in this process, in
``--workers`` processes, or as Ray tasks), and ends with the canonical ``episodes.jsonl``, the
tables, the Fig. 1 pictures and the videos.
"""

from __future__ import annotations

import dataclasses
import json
import sys
import time
from dataclasses import dataclass
from pathlib import Path

from vilabot_warp.errors import UserError
from vilabot_warp.eval.composed_episodes import TASKS
from vilabot_warp.eval.composed_runner import MAX_STEPS, SKILLS

#: Where ``--skills rl`` looks for each skill's shipped policy.
CHECKPOINTS = Path(__file__).resolve().parents[2] / "checkpoints"


@dataclass(frozen=True)
class EvalSettings:
    """Everything a worker needs to rebuild the run (plain values, so it pickles to any process).

    Attributes:
        tasks: the tasks to run; seg: "gt" or "pred"; policies: skill -> "heuristic" or a checkpoint path.
        scenes: home names; home_seed: their generator seed (None: loaded from ``scenes_dir``).
        episodes_per_scene, seed: how many episodes per home and task, and their seed.
        caster_backend: the ray caster; envs_per_home: robots per home in a worker's batch.
        segmenter: with seg "pred", the segmenter's checkpoint folder (None: checkpoints/perception/).
    """

    tasks: tuple[str, ...]
    seg: str
    policies: tuple[tuple[str, str], ...]
    scenes: tuple[str, ...]
    home_seed: int | None
    scenes_dir: str | None
    episodes_per_scene: int
    seed: int = 0
    caster_backend: str = "auto"
    envs_per_home: int = 1
    segmenter: str | None = None

    @property
    def skills_label(self) -> str:
        return ",".join(f"{k}={'heuristic' if v == 'heuristic' else 'rl'}" for k, v in self.policies)


def parse_skills(spec: str) -> tuple[tuple[str, str], ...]:
    """``heuristic``, ``rl`` or ``name=heuristic|rl|PATH,...`` -> ((skill, policy), ...) for all six."""
    from vilabot_warp.eval.checkpoints import read_checkpoint

    chosen = dict.fromkeys(SKILLS, "heuristic")
    if spec in ("heuristic", "rl"):
        chosen = dict.fromkeys(SKILLS, spec)
    else:
        for part in filter(None, (p.strip() for p in spec.split(","))):
            name, _, value = part.partition("=")
            if name not in SKILLS or not value:
                raise UserError(f"--skills: {part!r} is not skill=heuristic|rl|PATH (skills: {', '.join(SKILLS)})")
            chosen[name] = value
    out = []
    for name, value in chosen.items():
        if value == "rl":
            folder = CHECKPOINTS / name
            value = str(folder) if folder.is_dir() else "heuristic"  # rl where a policy ships
        if value != "heuristic":
            read_checkpoint(value, name)  # a wrong path or another skill's policy: one line, now
        out.append((name, value))
    return tuple(out)


def parse_tasks(task: str) -> tuple[str, ...]:
    if task == "all":
        return tuple(TASKS)
    tasks = tuple(t.strip() for t in task.split(","))
    for t in tasks:
        if t not in TASKS:
            raise UserError(f"unknown task {t!r}; choose one of {', '.join(TASKS)} or all")
    return tasks


def build_homes(settings: EvalSettings, progress: bool = False, with_caster: bool = True):
    """The world (homes, grids, caster unless ``with_caster`` is off) of the run's homes, and the
    env config it was built for."""
    from vilabot_warp.env.config import EnvConfig
    from vilabot_warp.env.world import build_world

    kw = {"scenes_dir": settings.scenes_dir} if settings.scenes_dir else {}
    cfg = EnvConfig(num_envs=len(settings.scenes) * settings.envs_per_home, scenes=settings.scenes,
                    skill="find_per", segmentation=settings.seg, segmenter_path=settings.segmenter,
                    max_episode_steps=MAX_STEPS, seed=settings.seed, caster_backend=settings.caster_backend,
                    auto_reset=False, **kw)
    homes = None
    if settings.home_seed is not None:
        from vilabot_warp.eval.homes import generated_homes

        homes = generated_homes(settings.scenes, settings.home_seed, progress=progress)
    return build_world(cfg, scenes=homes, with_caster=with_caster), cfg


def run_episodes(settings: EvalSettings, episodes, plans: dict, trace_keys, emit, cursors=None) -> None:
    """Run ``episodes`` and call ``emit(record, trace)`` as each ends. ``cursors``: one per home
    these episodes visit, shared by workers that were all given the same episodes and take them
    from one queue per home (``HomeQueues``); None: run every one of ``episodes`` here."""
    from vilabot_warp.eval.composed_runner import ComposedRunner
    from vilabot_warp.eval.skill_eval import make_policy
    from vilabot_warp.skills.registry import make_env

    # Only the homes this share visits: an env of a home with nothing to run would idle and render.
    used = sorted({ep.home for ep in episodes})
    local = {h: k for k, h in enumerate(used)}
    settings = dataclasses.replace(settings, scenes=tuple(settings.scenes[h] for h in used))
    episodes = [dataclasses.replace(ep, home=local[ep.home]) for ep in episodes]
    world, cfg = build_homes(settings)
    env = make_env(cfg, world=world, skills=SKILLS)
    policies = {name: make_policy(policy, env, name) for name, policy in settings.policies}
    runner = ComposedRunner(env, policies, lambda ep: plans[ep.key], seed=settings.seed, trace_keys=trace_keys)

    def done(record, trace):
        emit({**record, "seg": settings.seg, "skills": settings.skills_label}, trace)

    runner.run(episodes, done, cursors)


def draw_all(settings: EvalSettings, world) -> list:
    """Every episode of the run, in canonical order (task, home, episode)."""
    from vilabot_warp.env.scene_index import SceneIndex
    from vilabot_warp.eval.composed_episodes import draw_episode
    from vilabot_warp.planner.dataset_builder import load_split

    records = load_split("test")
    scenes = [SceneIndex(s, g, k) for k, (s, g) in enumerate(zip(world.scenes, world.grids))]
    return [draw_episode(scenes[h], h, task, e, records, settings.seed)
            for task in settings.tasks for h in range(len(scenes)) for e in range(settings.episodes_per_scene)]


def plan_all(episodes, planner) -> dict:
    """episode key -> (Plan or None, refusal reason or None): the planner's answer to each request."""
    from vilabot_warp.planner.plan import PlanRefusal

    plans = {}
    cache: dict[tuple, tuple] = {}
    for ep in episodes:
        k = (ep.query, ep.objects, ep.receptacles)
        if k not in cache:
            try:
                cache[k] = (planner.plan(ep.query, ep.objects, ep.receptacles), None)
            except PlanRefusal as refusal:
                cache[k] = (None, refusal.reason)
            except UserError as error:  # an invalid plan is never executed
                cache[k] = (None, f"invalid: {error}")
        plans[ep.key] = cache[k]
    return plans


#: Settings a rerun on the same DIR may change: how it runs, what it pictures, and how far it goes
#: (more episodes per home, more tasks extend the run; an episode's line does not depend on them).
RUN_ONLY = ("workers", "ray_address", "video", "figures", "episodes_per_scene", "tasks")


def write_config(out: Path, config: dict) -> None:
    """Write the resolved config; a DIR holding a run with other settings is refused (untouched).

    A rerun that only extends the run (more episodes per home, more tasks) or runs it differently
    (workers, Ray, pictures) goes on in the same DIR; the config then says the latest settings.
    """
    path = out / "config.json"
    config = json.loads(json.dumps(config))  # tuples as lists, as the file holds them
    if path.is_file():
        old = json.loads(path.read_text())
        same = {k: v for k, v in old.items() if k not in RUN_ONLY}
        new = {k: v for k, v in config.items() if k not in RUN_ONLY}
        if same != new:
            diff = sorted(k for k in set(same) | set(new) if same.get(k) != new.get(k))
            raise UserError(f"{out} holds a run with other settings ({', '.join(diff)}); use another --out")
    path.write_text(json.dumps(config, indent=2) + "\n")


def describe(settings: EvalSettings, pending: int, total: int, workers: int) -> str:
    return (f"vilabot eval: {pending} of {total} episodes to run ({', '.join(settings.tasks)}, seg {settings.seg}, "
            f"{len(settings.scenes)} homes x {settings.episodes_per_scene}, {workers} worker(s))")


def code_hash() -> str:
    """sha256 of the sources an episode's outcome depends on: a resumed run must not mix the lines
    of two versions of the robot (pictures, tables and the CLI do not count)."""
    import hashlib

    root = Path(__file__).resolve().parents[1]
    skip = {"figures.py", "video.py", "tables.py", "cli.py", "parallel.py", "trace.py"}
    h = hashlib.sha256()
    for sub in ("scene", "sensors", "robot", "env", "skills", "planner", "text", "perception", "eval"):
        for path in sorted((root / sub).rglob("*.py")):
            if path.name not in skip:
                h.update(path.relative_to(root).as_posix().encode())
                h.update(path.read_bytes())
    for path in sorted((root.parent / "data" / "queries").glob("*.jsonl")):  # the requests and examples
        h.update(path.read_bytes())
    return h.hexdigest()[:16]


def settings_dict(settings: EvalSettings, **extra) -> dict:
    return {**dataclasses.asdict(settings), **extra, "max_steps": MAX_STEPS, "code": code_hash()}


def timed(fn, *args, **kw):
    t0 = time.perf_counter()
    out = fn(*args, **kw)
    return out, time.perf_counter() - t0


def log(msg: str) -> None:
    print(msg, file=sys.stderr, flush=True)


def run_eval(settings: EvalSettings, out: Path, planner, workers: int = 1, ray_address: str | None = None,
             video: int = 0, figures: int = 3, progress: bool = True, extra_config: dict | None = None) -> list[dict]:
    """The whole run into ``out`` (see the module docstring); the table rows."""
    from tqdm import tqdm

    from vilabot_warp.eval import parallel
    from vilabot_warp.eval.results import RecordWriter, canonicalise, read_records, record_key
    from vilabot_warp.eval.tables import summarise, write_tables

    # The driver only draws episodes and pictures from the homes; the workers build their own casters.
    world, _ = build_homes(settings, progress=progress, with_caster=False)
    episodes = draw_all(settings, world)
    plans, plan_s = timed(plan_all, episodes, planner)
    out.mkdir(parents=True, exist_ok=True)
    write_config(out, settings_dict(settings, **(extra_config or {})))
    path = out / "episodes.jsonl"
    done = {record_key(r) for r in read_records(path)}
    pending = [ep for ep in episodes if (ep.task, settings.seg, ep.scene, ep.episode) not in done]
    picture = {ep.key for ep in episodes[: max(video, figures)]} if (video or figures) else set()
    trace_dir = out / "traces"
    trace_dir.mkdir(exist_ok=True)
    # A pictured episode already done but whose trace is missing is not re-run: its picture is skipped.
    trace_keys = {k for k in picture if not (trace_dir / f"{k[2]}_{k[0]}_{k[1]:04d}.npz").exists()}
    if progress:
        log(describe(settings, len(pending), len(episodes), workers) + f"; planned in {plan_s:.1f} s")
    writer = RecordWriter(path)
    bar = tqdm(total=len(episodes), initial=len(episodes) - len(pending), unit="ep", desc="vilabot eval",
               file=sys.stderr, disable=not progress, smoothing=0.05)
    t0 = time.perf_counter()

    def emit(record, _trace_path):
        writer.append(record)
        bar.update(1)

    try:
        if ray_address:
            parallel.run_ray(settings, pending, plans, trace_keys, trace_dir, emit, ray_address, workers)
        elif workers > 1:
            parallel.run_processes(settings, pending, plans, trace_keys, trace_dir, emit, workers)
        elif pending:
            parallel.run_local(settings, pending, plans, trace_keys, trace_dir, emit)
    finally:
        writer.close()
        bar.close()
    wall = time.perf_counter() - t0
    records = canonicalise(path)
    rows = summarise(records)
    write_tables(rows, out)
    if pending and progress:
        log(f"vilabot eval: {len(pending)} episodes in {wall:.0f} s ({len(pending) / max(wall, 1e-9):.3f} episodes/s "
            f"with {workers} worker(s))")
    draw_pictures(settings, world, out, trace_dir, episodes, video, figures, progress)
    return rows


def draw_pictures(settings, world, out: Path, trace_dir: Path, episodes, video: int, figures: int, progress: bool):
    """Fig. 1 pictures of the first ``figures`` episodes and MP4s of the first ``video`` (from traces)."""
    if not (video or figures):
        return
    from vilabot_warp.env.scene_index import SceneIndex
    from vilabot_warp.env.world import intrinsics_of
    from vilabot_warp.eval.episode_trace import EpisodeTrace
    from vilabot_warp.eval.figures import draw_episode_figure
    from vilabot_warp.eval.video import write_episode_video
    from vilabot_warp.sensors.caster import RayCaster

    _, cfg = build_homes(dataclasses.replace(settings, scenes=settings.scenes[:1]), with_caster=False)
    casters: dict[int, RayCaster] = {}
    for k, ep in enumerate(episodes[: max(video, figures)]):
        path = trace_dir / f"{ep.task}_{ep.scene}_{ep.episode:04d}.npz"
        if not path.exists():
            continue
        trace = EpisodeTrace.load(path)
        scene = SceneIndex(world.scenes[ep.home], world.grids[ep.home], 0)
        if ep.home not in casters:
            casters[ep.home] = RayCaster((scene.scene,), intrinsics_of(cfg), backend=settings.caster_backend, max_dynamic=4)
        stem = f"{ep.task}_{ep.scene}_{ep.episode:04d}"
        if k < figures:
            draw_episode_figure(trace, scene, casters[ep.home], out / "figures" / f"{stem}.png")
        if k < video:
            write_episode_video(trace, scene, casters[ep.home], out / "videos" / f"{stem}.mp4")
    if progress:
        log(f"vilabot eval: pictures in {out / 'figures'}" + (f", videos in {out / 'videos'}" if video else ""))
