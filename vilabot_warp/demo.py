"""``vilabot demo``: the main job on an embedded default, end to end on a CPU.

It loads the committed demo home (``scenes_usd/homes/demo_home.usda``) or any USD home given,
draws it from above, ray-casts the robot's head camera from the start region, turns a few
requests into plans grounded in what that home holds, and lets the robot find the person with
the classical FindPer skill (depth and segmentation only), drawing its path. Every figure it
prints is measured in this run.
"""

from __future__ import annotations

import json
import time
from pathlib import Path

import numpy as np

from vilabot_warp.errors import UserError
from vilabot_warp.paths import check_output_dir, check_usd_file

DEMO_HOME = Path(__file__).resolve().parents[1] / "scenes_usd" / "homes" / "demo_home.usda"
DEMO_QUERIES = (
    "I am feeling hungry, bring me something sweet",
    "Bring me an apple",
    "Move the book to the couch",
    "I want to read a book, can you bring me one?",
)


#: Episodes of the demo's composed run (a minute or two on two cores).
DEMO_EPISODES = 3


def register(subparsers) -> None:
    demo = subparsers.add_parser(
        "demo", help="the main job on the embedded demo home: draw it, see from the robot, plan requests, "
                     "find the person, a short composed run",
        description="Load a home (default: the committed demo home), draw it from above, ray-cast the "
                    "robot's head camera at the start, plan example requests with the offline planner, "
                    "let the robot find the person with the classical FindPer skill (its path is drawn), and "
                    "run a few V2.1 episodes end to end (a table and a Fig. 1 picture).")
    demo.add_argument("--scene", type=Path, default=DEMO_HOME, help="a USD home (default: the demo home)")
    demo.add_argument("--out", type=Path, default=Path("out/demo"),
                      help="folder for the pictures and summary.json (default out/demo; made if missing)")
    demo.add_argument("--query", action="append", default=None,
                      help="a request to plan (repeatable; default: four example requests)")
    demo.set_defaults(func=run_demo)


def _start_pose(scene, grid) -> tuple[np.ndarray, float]:
    """The free cell nearest the start region's centre, facing the home's centre."""
    region = scene.robot_start_region_w
    centre = region.mean(axis=0)
    free_cells = np.argwhere(grid.free)
    if len(free_cells) == 0:
        raise UserError(f"{scene.name}: no free space for the robot anywhere")
    xy = grid.cell_to_world(free_cells)
    best = xy[np.argmin(np.linalg.norm(xy - centre, axis=1))]
    lo, hi = scene.bounds_w()
    toward = (lo[:2] + hi[:2]) / 2 - best
    return best, float(np.arctan2(toward[1], toward[0]))


def run_demo(args) -> int:
    # The paths and queries first: bad input is answered before anything loads, and leaves no
    # output folder behind.
    scene_path = check_usd_file(args.scene, "--scene")
    out: Path = check_output_dir(args.out)
    for query in args.query or ():
        if not query.strip():
            raise UserError("--query is empty: say what the person asks for")
    summary: dict = {"scene": str(scene_path)}
    scene, grid, objects, receptacles = _stage_home(scene_path, out, summary)
    _stage_camera(scene, grid, out, summary)
    planner = _stage_plans(args.query or DEMO_QUERIES, objects, receptacles, summary)
    if summary["people"]:
        summary["find_per"] = _stage_find_per(args, out)
        summary["composed"] = _composed_run(args, out, planner)
    else:
        print("[4/5] FindPer: skipped, this home has no person")
        print("[5/5] composed run: skipped, this home has no person")
    (out / "summary.json").write_text(json.dumps(summary, indent=2) + "\n")
    print(f"summary: {out / 'summary.json'}")
    return 0


def _stage_home(scene_path: Path, out: Path, summary: dict):
    """Stage 1: load the home and draw it from above; (scene, grid, objects, receptacles)."""
    from vilabot_warp.scene.catalog import OBJECT_BY_NAME, RECEPTACLE_BY_NAME
    from vilabot_warp.scene.free_space import build_free_space
    from vilabot_warp.scene.topdown import draw_topdown
    from vilabot_warp.scene.usd_loader import load_stage

    t0 = time.perf_counter()
    scene = load_stage(scene_path)
    out.mkdir(parents=True, exist_ok=True)  # after the stage loads: a broken one leaves nothing
    grid = build_free_space(scene)
    summary["load_s"] = round(time.perf_counter() - t0, 3)
    classes = [inst.class_name for inst in scene.instances]
    objects = sorted({c for c in classes if c in OBJECT_BY_NAME})
    receptacles = sorted({c for c in classes if c in RECEPTACLE_BY_NAME})
    summary.update(triangles=scene.num_triangles, instances=scene.num_instances,
                   people=classes.count("person"), objects=objects, receptacles=receptacles)
    print(f"[1/5] {scene.name}: {scene.num_triangles} triangles, {scene.num_instances} instances, "
          f"{classes.count('person')} people, {len(objects)} object kinds, {len(receptacles)} receptacle kinds "
          f"(loaded in {summary['load_s']} s)")
    topdown = draw_topdown(scene, out / "home_topdown.png", grid=grid, title=f"{scene.name} from above")
    print(f"      top-down picture: {topdown}")
    return scene, grid, objects, receptacles


def _stage_camera(scene, grid, out: Path, summary: dict) -> None:
    """Stage 2: ray-cast the head camera at the start pose (depth | classes | RGB)."""
    from vilabot_warp.conventions import CAMERA_HEIGHT_M
    from vilabot_warp.sensors.caster import RayCaster
    from vilabot_warp.sensors.cli import save_panel
    from vilabot_warp.sensors.types import CameraIntrinsics, CameraPoses

    start_xy, start_yaw = _start_pose(scene, grid)
    intrinsics = CameraIntrinsics()
    caster = RayCaster([scene], intrinsics)
    poses = CameraPoses(eye_w=np.array([[start_xy[0], start_xy[1], CAMERA_HEIGHT_M]], np.float32),
                        yaw=np.array([start_yaw], np.float32), pitch=np.array([np.deg2rad(-15.0)], np.float32),
                        scene_index=np.zeros(1, np.int32))
    caster.render(poses, rgb=True)  # the first call compiles / warms the kernels
    t0 = time.perf_counter()
    images = caster.render(poses, rgb=True)
    render_ms = (time.perf_counter() - t0) * 1e3
    seen = sorted({caster.class_names[i] for i in np.unique(images.class_id[0]) if i > 1})
    save_panel(out / "head_camera.png", images.depth[0], images.class_id[0], images.rgb[0],
               caster.class_names, intrinsics.max_range_m)
    summary.update(start_pose=[float(start_xy[0]), float(start_xy[1]), float(np.rad2deg(start_yaw))],
                   render_backend=caster.backend, render_ms=round(render_ms, 2), classes_seen=seen)
    print(f"[2/5] head camera at ({start_xy[0]:.2f}, {start_xy[1]:.2f}) yaw {np.rad2deg(start_yaw):.0f} deg: "
          f"{intrinsics.width}x{intrinsics.height} in {render_ms:.1f} ms ({caster.backend}); sees {', '.join(seen)}")
    print(f"      depth | classes | rgb: {out / 'head_camera.png'}")


def _stage_plans(queries, objects, receptacles, summary: dict):
    """Stage 3: plan the requests against what this home has; the planner (stage 5 reuses it)."""
    from vilabot_warp.planner.dataset_builder import load_split
    from vilabot_warp.planner.offline import OfflinePlanner
    from vilabot_warp.planner.plan import PlanRefusal

    print("[3/5] planning requests in this home (offline planner, packaged MiniLM model)")
    planner = OfflinePlanner(load_split("train"))
    plans = []
    for query in queries:
        t0 = time.perf_counter()
        try:
            plan = planner.plan(query, objects, receptacles)
            steps, why = list(plan.steps), None
        except PlanRefusal as refusal:
            steps, why = [], str(refusal)
        ms = (time.perf_counter() - t0) * 1e3
        plans.append({"query": query, "steps": steps, "refused": why, "ms": round(ms, 1)})
        shown = " / ".join(steps) if steps else f"refused: {why}"
        print(f"      {query!r} -> {shown}  ({ms:.0f} ms)")
    summary["plans"] = plans
    return planner


def _stage_find_per(args, out: Path) -> dict:
    """Stage 4: the classical FindPer skill finds the person; its path is drawn."""
    from vilabot_warp.eval.skill_eval import skill_eval

    print("[4/5] FindPer: the robot finds the person (classical skill: map, frontiers, shortest paths)")
    t0 = time.perf_counter()
    result = skill_eval("find_per", "heuristic", (args.scene.stem,), episodes=1, num_envs=1,
                        scenes_dir=str(args.scene.parent), progress=False, trace_dir=out / "find_per",
                        trace_all=True)
    record = json.loads((out / "find_per" / "episodes.jsonl").read_text().splitlines()[0])
    record["wall_s"] = round(time.perf_counter() - t0, 2)
    outcome = "found them" if result["success_rate"] == 1.0 else "did not find them"
    print(f"      {outcome} in {record['steps']} steps, stopping {record['final_distance_to_goal_m']} m "
          f"from them ({record['wall_s']} s); path: {record['picture']}")
    return record


def _composed_run(args, out: Path, planner) -> dict:
    """Stage 5: a few V2.1 episodes end to end (FindPer, request, plan, FindObj ... hand-over)."""
    import shutil

    from vilabot_warp.eval.composed_eval import EvalSettings, parse_skills, run_eval

    print(f"[5/5] the whole robot: {DEMO_EPISODES} episodes of V2.1 (find the person, hear the request, plan, "
          "fetch, hand over; classical skills)")
    run_dir = out / "eval"
    shutil.rmtree(run_dir, ignore_errors=True)  # this run's figures, not a previous run's
    settings = EvalSettings(tasks=("V2.1",), seg="gt", policies=parse_skills("heuristic"), scenes=(args.scene.stem,),
                            home_seed=None, scenes_dir=str(args.scene.parent), episodes_per_scene=DEMO_EPISODES)
    t0 = time.perf_counter()
    (row,) = run_eval(settings, run_dir, planner, figures=1, progress=False)
    wall = time.perf_counter() - t0
    for line in (run_dir / "episodes.jsonl").read_text().splitlines():
        r = json.loads(line)
        passed = [k for k, v in r["success"].items() if v]
        print(f"      episode {r['episode']}: {r['query']!r} -> {' / '.join(r['plan'] or ['refused'])}; "
              f"{r['steps']} steps, {r['ended']} (passed: {', '.join(passed) or 'none'})")
    cells = ", ".join(f"{c} {row[c]['rate']:.0f}%" for c in ("FindPer", "FindObj", "PickObj", "FindTar", "Overall"))
    figures = sorted((run_dir / "figures").glob("*.png"))
    print(f"      {cells} ({wall:.0f} s); table: {run_dir / 'table.md'}"
          + (f"; picture: {figures[0]}" if figures else ""))
    return {"rows": row, "wall_s": round(wall, 1), "figure": str(figures[0]) if figures else None}
