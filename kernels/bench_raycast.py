"""Ray-cast benchmark: our backends against the casters a user would pick instead.

    python kernels/bench_raycast.py [--json FILE] [--quick] [--single-thread]

The same generated home (``generate_home("bench", 2)``: 20,798 triangles since the generator's
latest changes; tiled 3x and 14x), B cameras x 160x120 rays
(B = 1, 4, 16, 64), through each of our backends (Taichi BVH, Warp ``mesh_query_ray`` with the
batch over one thread per core, Warp in one launch) and the peers that import: Embree through
``embreex`` (one thread) and Open3D's ``RaycastingScene`` (Embree, all threads; it needs
Debian's ``libusb-1.0-0``). Every call is timed round robin with the others (best of 7 rounds),
so load from other work on a shared machine falls on all of them alike. Ours produce depth, class, instance and normal images from poses;
the peers are given the world rays ready-made (not timed) and return hit distance and triangle
id only, so the comparison favours them slightly.

Writes JSON and a PNG plot beside it, by default to the scratch folder ``out/bench/``; the
committed figures in ``kernels/results/`` change only when asked (``--json
kernels/results/bench_raycast.json``, which ``make bench`` does).
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from vilabot_warp.runtime import configure_process, cpu_model
from vilabot_warp.sensors.box_scene import synthetic_home, tile_scene
from vilabot_warp.sensors.camera import world_rays
from vilabot_warp.sensors.caster import RayCaster
from vilabot_warp.sensors.types import CameraIntrinsics, CameraPoses

RESULTS = Path(__file__).resolve().parent / "results"  # the committed figures
SCRATCH = ROOT / "out" / "bench"  # a plain run's (git ignores out/)
INTRINSICS = CameraIntrinsics(width=160, height=120)


def bench_home():
    """The base home (20,798 triangles today): a generated one when the generator is there, else the stand-in."""
    try:
        from vilabot_warp.scene.generator import generate_home
    except ImportError:
        return synthetic_home(0), "synthetic_home(0) (box stand-in)"
    return generate_home("bench", 2), 'generate_home("bench", 2)'


def free_spots(scene, n: int, seed: int) -> np.ndarray:
    """(n, 2) random x, y where the robot could stand (rejection-sampled on the free-space grid)."""
    rng = np.random.default_rng(seed)
    lo, hi = scene.bounds_w()
    try:
        from vilabot_warp.scene.free_space import build_free_space

        grid = build_free_space(scene)
        spots = np.zeros((0, 2))
        while spots.shape[0] < n:
            xy = rng.uniform(lo[:2], hi[:2], (4 * n, 2))
            spots = np.concatenate([spots, xy[grid.is_free_w(xy)]])
        return spots[:n]
    except ImportError:
        return rng.uniform(lo[:2] + 0.5, hi[:2] - 0.5, (n, 2))


def bench_poses(scene, b: int, seed: int = 0) -> CameraPoses:
    """B head cameras at 1.31 m on free floor, random yaw, tilted 0 to 30 degrees down."""
    rng = np.random.default_rng(seed)
    eye = np.c_[free_spots(scene, b, seed), np.full(b, 1.31)]
    return CameraPoses(eye_w=eye.astype(np.float32), yaw=rng.uniform(-np.pi, np.pi, b).astype(np.float32),
                       pitch=rng.uniform(-0.5, 0.0, b).astype(np.float32), scene_index=np.zeros(b, np.int32))


def timed_round_robin(fns: dict, rounds: int, clock=time.perf_counter) -> dict:
    """Best seconds per call of each callable, after one warm-up each.

    The callables take turns, round after round, so that other work on a shared machine slows
    them alike instead of whichever happened to run at a bad moment; each keeps its best round.
    """
    for fn in fns.values():
        fn()
    best = {name: np.inf for name in fns}
    for _ in range(rounds):
        for name, fn in fns.items():
            t0 = clock()
            fn()
            best[name] = min(best[name], clock() - t0)
    return best


def peers(scene):
    """name -> (cast(origins, dirs) callable); only those that import."""
    out = {}
    corners = scene.vertices_w[scene.triangles].astype(np.float32)
    try:
        from embreex import rtcore_scene
        from embreex.mesh_construction import TriangleMesh

        es = rtcore_scene.EmbreeScene()
        TriangleMesh(es, corners)
        out["embreex (1 thread)"] = lambda o, d: es.run(o, d, output=1)
    except ImportError:
        pass
    try:
        import open3d as o3d

        rs = o3d.t.geometry.RaycastingScene()
        rs.add_triangles(o3d.core.Tensor(scene.vertices_w.astype(np.float32)),
                         o3d.core.Tensor(scene.triangles.astype(np.uint32)))
        out["open3d RaycastingScene"] = lambda o, d: rs.cast_rays(
            o3d.core.Tensor(np.concatenate([o, d], axis=1)))
    except (ImportError, OSError):
        pass
    return out


def parse_args(argv=None) -> argparse.Namespace:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--json", type=Path, default=SCRATCH / "bench_raycast.json",
                        help="where the JSON goes, the PNG plot beside it (default: out/bench/, a scratch "
                             f"folder; {RESULTS.relative_to(ROOT)}/ holds the committed figures)")
    parser.add_argument("--quick", action="store_true", help="only the base home at B = 16, short timings")
    parser.add_argument("--backends", default="taichi,warp,warp-1launch",
                        help="our casters to time, comma-separated (default: taichi,warp,warp-1launch)")
    parser.add_argument("--single-thread", action="store_true",
                        help="one thread each (Taichi's pool capped at 1; Warp in one launch; embreex), "
                             "timed in process CPU seconds: a per-core figure that other load on a "
                             "shared machine disturbs less")
    parser.add_argument("--verbose", action="store_true", help="also show the libraries' banners and warnings")
    return parser.parse_args(argv)


def start_libraries(args: argparse.Namespace):
    """Set the process up for the run; returns the clock to time with."""
    configure_process(verbose=args.verbose)
    # Share compiled Warp kernels with the tests and earlier runs (read when Warp starts).
    os.environ.setdefault("WARP_CACHE_PATH", str(ROOT / ".warp_cache"))
    if not args.single_thread:
        return time.perf_counter
    from vilabot_warp.sensors.taichi_backend import init_taichi

    init_taichi("cpu", cpu_threads=1)
    # CPU seconds of this process: with one thread each, the work done, whatever else runs.
    return time.process_time


def backends_to_time(args: argparse.Namespace) -> list[str]:
    """Our casters from ``--backends``; one thread each drops "warp" (a thread per core)."""
    names = args.backends
    if args.single_thread:
        names = ",".join(b for b in names.split(",") if b != "warp")
    return names.split(",")


def build_ours(label: str, scene, backends: list[str]) -> dict:
    """name -> RayCaster on ``scene``, printing how long each took to build."""
    ours = {}
    for name in backends:
        t0 = time.perf_counter()
        if name == "warp-1launch":
            caster = RayCaster([scene], INTRINSICS, backend="warp")
            caster._impl.num_threads, caster._impl._pool = 1, None
        else:
            caster = RayCaster([scene], INTRINSICS, backend=name)
        print(f"{label}: {name} built in {time.perf_counter() - t0:.1f} s", flush=True)
        ours[name] = caster
    return ours


def time_batch(label: str, scene, spots_scene, b: int, ours: dict, peer: dict, rounds: int, clock) -> list[dict]:
    """One result row per caster for B = ``b`` cameras on ``scene``, posed in ``spots_scene``."""
    poses = bench_poses(spots_scene, b)
    rays = b * INTRINSICS.width * INTRINSICS.height
    o = np.repeat(poses.eye_w, INTRINSICS.width * INTRINSICS.height, axis=0).astype(np.float32)
    d = np.ascontiguousarray(world_rays(INTRINSICS, poses).reshape(-1, 3))
    fns = {n: (lambda c=c, p=poses: c.render(p)) for n, c in ours.items()}
    fns.update({n: (lambda f=f, o=o, d=d: f(o, d)) for n, f in peer.items()})
    rows = []
    for name, sec in timed_round_robin(fns, rounds, clock).items():
        row = {"backend": name, "kind": "ours" if name in ours else "peer", "triangles": scene.num_triangles,
               "batch": b, "mrays_per_s": rays / sec / 1e6, "fps": b / sec}
        rows.append(row)
        print(f"{label:6s} T={scene.num_triangles:7d} B={b:3d} {name:24s} "
              f"{row['mrays_per_s']:6.2f} Mrays/s {row['fps']:8.1f} frames/s", flush=True)
    return rows


def sweep(home, backends: list[str], quick: bool, single_thread: bool, clock) -> list[dict]:
    """Every caster on the home and its tiled copies, at each batch size: the result rows."""
    sizes = [(f"~{home.num_triangles // 1000}k", home)]
    if not quick:
        sizes += [("~100k", tile_scene(home, 3)), ("~400k", tile_scene(home, 7, 2))]
    batches = [16] if quick else [1, 4, 16, 64]
    rounds = 3 if quick else 7
    results = []
    for label, scene in sizes:
        ours = build_ours(label, scene, backends)
        peer = peers(scene)
        if single_thread:
            peer = {n: f for n, f in peer.items() if "1 thread" in n}
        for b in batches:
            # Cameras in the first copy of the home, so every size sees the same views.
            results += time_batch(label, scene, home, b, ours, peer, rounds, clock)
    return results


def make_report(results: list[dict], home, home_source: str, single_thread: bool, load_start: float) -> dict:
    """The JSON report: the rows, the headline ratio at the target, and what ran where."""
    target = [r for r in results if r["triangles"] == home.num_triangles and r["batch"] == 16]
    best_ours = max((r["mrays_per_s"] for r in target if r["kind"] == "ours"), default=float("nan"))
    best_peer = max((r["mrays_per_s"] for r in target if r["kind"] == "peer"), default=float("nan"))
    return {
        "results": results,
        "ratio_best_ours_vs_best_peer": best_ours / best_peer,
        "target": f"160x120, B=16, the {home.num_triangles}-triangle home",
        "timing": "process CPU seconds, one thread each" if single_thread else "wall clock",
        "home": home_source,
        "image": [INTRINSICS.width, INTRINSICS.height],
        "machine": {"platform": platform.platform(), "processor": cpu_model(), "cpu_count": os.cpu_count(),
                    "python": platform.python_version(),
                    # Other work on the machine during the run (1-minute load average, start and end).
                    "load_average": [round(load_start, 2), round(os.getloadavg()[0], 2)]},
    }


def write_results(report: dict, path: Path, triangles: int) -> None:
    """The JSON at ``path`` and the plot beside it, and the headline ratio printed."""
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(report, indent=1))
    print(f"ratio best ours / best peer at B=16 on {triangles} triangles: "
          f"{report['ratio_best_ours_vs_best_peer']:.2f}  -> {path}")
    plot(report, path.with_suffix(".png"))


def main(argv=None) -> int:
    args = parse_args(argv)
    clock = start_libraries(args)
    backends = backends_to_time(args)
    load_start = os.getloadavg()[0]
    home, home_source = bench_home()
    results = sweep(home, backends, args.quick, args.single_thread, clock)
    report = make_report(results, home, home_source, args.single_thread, load_start)
    write_results(report, args.json, home.num_triangles)
    return 0


def plot(report: dict, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    rows = report["results"]
    sizes = sorted({r["triangles"] for r in rows})
    fig, axes = plt.subplots(1, len(sizes), figsize=(4.5 * len(sizes), 3.6), squeeze=False, sharey=True)
    for ax, t in zip(axes[0], sizes):
        for name in dict.fromkeys(r["backend"] for r in rows):
            pts = sorted((r["batch"], r["mrays_per_s"]) for r in rows if r["backend"] == name and r["triangles"] == t)
            if pts:
                style = "-o" if any(r["kind"] == "ours" for r in rows if r["backend"] == name) else "--s"
                ax.plot(*zip(*pts), style, label=name)
        ax.set_xscale("log", base=2)
        ax.set_xlabel("cameras per call (160x120 each)")
        ax.set_title(f"{t:,} triangles")
        ax.grid(alpha=0.3)
    axes[0][0].set_ylabel("Mrays / s")
    axes[0][-1].legend(fontsize=8)
    fig.suptitle(f"Ray casting, {report['machine']['cpu_count']} CPU cores; "
                 f"best ours / best peer at B=16, {min(r['triangles'] for r in rows):,} triangles: "
                 f"{report['ratio_best_ours_vs_best_peer']:.2f}x", fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    print(f"plot -> {path}")


if __name__ == "__main__":
    sys.exit(main())
