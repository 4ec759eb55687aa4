"""Env steps per second with all sensors at 160x120, next to the bare ray-cast rate (the bound).

    python kernels/bench_env.py [--json FILE] [--num-envs 1 16 64] [--steps 20] [--scenes box_home] [--seg gt pred]

For each batch size: the bare ``RayCaster.render`` rate of the same cameras (frames/s), then the
env's full step rate (robot steps/s: actions, collisions, success tests, rewards, partial resets,
one render, observations) with random navigation actions, and the ratio (target >= 0.7 at 64).
``--seg pred`` adds the rows of the env with the learned segmenter (``checkpoints/perception/``):
its step also shades the RGB and runs the network on the whole batch.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from vilabot_warp.runtime import configure_process


def bench(num_envs: int, steps: int, scenes: tuple[str, ...], skill: str, world_cache: dict,
          repeats: int = 3, seg: str = "gt") -> dict:
    import numpy as np
    import torch

    from vilabot_warp.env.config import EnvConfig
    from vilabot_warp.env.world import build_world
    from vilabot_warp.sensors.types import CameraPoses
    from vilabot_warp.skills import make_env

    cfg = EnvConfig(num_envs=num_envs, scenes=scenes, skill=skill, max_episode_steps=200, segmentation=seg)
    if scenes not in world_cache:
        world_cache[scenes] = build_world(cfg)
    env = make_env(cfg, world=world_cache[scenes])
    s = env.state
    poses = CameraPoses(eye_w=np.concatenate([s.base_xy.numpy(), np.full((num_envs, 1), 1.31)], 1).astype(np.float32),
                        yaw=s.base_yaw.numpy().astype(np.float32), pitch=s.head_tilt.numpy().astype(np.float32),
                        scene_index=s.scene.numpy().astype(np.int32))
    caster = env.world.caster
    caster.render(poses)
    # Move-heavy random actions (no stop), so episodes run long as they do in training.
    g = torch.Generator().manual_seed(0)
    actions = torch.randint(1, env.num_actions, (repeats * steps + 1, num_envs), generator=g)
    env.step(actions[0])
    # Alternate the two measurements and keep each one's best: the machine is shared, and load
    # from elsewhere should not land on one side of the ratio only.
    cast_fps = env_fps = 0.0
    for r in range(repeats):
        t = time.perf_counter()
        for _ in range(steps):
            caster.render(poses)
        cast_fps = max(cast_fps, steps * num_envs / (time.perf_counter() - t))
        t = time.perf_counter()
        for k in range(steps):
            env.step(actions[1 + r * steps + k])
        env_fps = max(env_fps, steps * num_envs / (time.perf_counter() - t))
    return {"num_envs": num_envs, "seg": seg, "raycast_frames_per_s": round(cast_fps, 1),
            "env_steps_per_s": round(env_fps, 1), "fraction_of_bound": round(env_fps / cast_fps, 3)}


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--json", default=None,
                        help="also write the results there (make bench: kernels/results/env.json); default: print only")
    parser.add_argument("--num-envs", type=int, nargs="+", default=[1, 16, 64], help="batch sizes (default 1 16 64)")
    parser.add_argument("--steps", type=int, default=20, help="steps timed per repeat (default 20)")
    parser.add_argument("--repeats", type=int, default=3, help="repeats; each side keeps its best (default 3)")
    parser.add_argument("--scenes", nargs="+", default=["train_000", "train_001"],
                        help="generated homes (default train_000 train_001) or box_home")
    parser.add_argument("--skill", default="find_per", help="the skill task the env runs (default find_per)")
    parser.add_argument("--torch-threads", type=int, default=1,
                        help="torch intra-op threads (1: leave the cores to the ray caster; the env's torch "
                             "work is small tensors where thread hand-off costs more than it saves)")
    parser.add_argument("--seg", nargs="+", default=["gt"], choices=("gt", "pred"),
                        help="segmentation of the env rows (default gt; `--seg gt pred` gives both)")
    parser.add_argument("--verbose", action="store_true", help="also show the libraries' banners and warnings")
    args = parser.parse_args(argv)
    configure_process(verbose=args.verbose)
    # Share compiled Warp kernels with the tests and earlier runs (read when Warp starts).
    os.environ.setdefault("WARP_CACHE_PATH", str(ROOT / ".warp_cache"))
    import torch
    torch.set_num_threads(args.torch_threads)
    cache: dict = {}
    rows = []
    for n in args.num_envs:
        for seg in args.seg:
            row = bench(n, args.steps, tuple(args.scenes), args.skill, cache, args.repeats, seg)
            rows.append(row)
            print(f"num_envs {n:4d}, seg {seg:4s}: ray cast {row['raycast_frames_per_s']:8.1f} frames/s, env "
                  f"{row['env_steps_per_s']:8.1f} steps/s, {100 * row['fraction_of_bound']:.0f}% of the bound")
    result = {"image": "160x120", "torch_threads": args.torch_threads, "scenes": args.scenes, "skill": args.skill, "steps": args.steps, "repeats": args.repeats,
              "machine": f"{platform.machine()} {os.cpu_count()} cores", "results": rows}
    if args.json:
        os.makedirs(os.path.dirname(os.path.abspath(args.json)), exist_ok=True)
        with open(args.json, "w") as f:
            json.dump(result, f, indent=2)
    return 0


if __name__ == "__main__":
    sys.exit(main())
