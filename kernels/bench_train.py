"""Training throughput: env steps/s with rsl-rl PPO learning, next to the env alone, at 64 envs.

    python kernels/bench_train.py [--json FILE] [--num-envs 64] [--repeats 4] [--variants ...]

Each variant is a (render size, train config, torch threads) triple, run as ``train/rsl_train.py``
runs it: ``HomeRunner.learn`` (rsl-rl's rollout, GAE and PPO update) one iteration at a time,
``--steps-per-env`` steps per env each, timed on the wall clock; its ``alg.update`` is timed too,
so the learning share is known. ``env@WxH`` rows step the env alone with random actions drawn uniformly (the terminal action too, as an untrained policy: as many episode resets),
as many steps as an iteration. Every variant runs once per round, round robin, for
``--repeats`` rounds after one warm-up round, and keeps its best round and its median: the
machine may be shared, and load from elsewhere should fall on every row alike, so compare rows
of one run with each other (``load_average`` says how busy the machine was).

Variants (``VARIANTS``): ``default`` is ``TrainConfig.for_skill`` at the training size with
``--torch-threads``; ``landed`` is ``TrainConfig.landed`` (the config before the throughput work)
at 160x120; the others change one setting of ``default`` (``channels-first``: the actor's CNN in
the default memory layout, as before 2026-12-18).
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import os
import platform
import statistics
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from train.config import TRAIN_IMAGE_HEIGHT, TRAIN_IMAGE_WIDTH, PPOConfig, TrainConfig
from vilabot_warp.runtime import configure_process, cpu_model

TRAIN_IMAGE = f"{TRAIN_IMAGE_WIDTH}x{TRAIN_IMAGE_HEIGHT}"


def _default(n, goal, steps, hw):
    return TrainConfig.for_skill(n, goal, steps, 10**6, hw)


def _epochs(epochs, minis):
    def make(n, goal, steps, hw):
        c = _default(n, goal, steps, hw)
        return dataclasses.replace(c, algorithm=PPOConfig(num_learning_epochs=epochs, num_mini_batches=minis))
    return make


def _channels_first(n, goal, steps, hw):
    c = _default(n, goal, steps, hw)
    return dataclasses.replace(c, actor=dataclasses.replace(c.actor, channels_last=False))


def _cnn_critic(n, goal, steps, hw):
    from train.config import CriticConfig

    c = _default(n, goal, steps, hw)
    return dataclasses.replace(c, critic=CriticConfig(),
                               obs_groups={"actor": c.obs_groups["actor"], "critic": list(c.obs_groups["actor"])})


#: name -> (image "WxH" or None for the training size, config factory, torch threads or None for --torch-threads)
VARIANTS = {
    "default": (None, _default, None),
    "landed": ("160x120", lambda n, goal, steps, hw: TrainConfig.landed(n, goal, steps, 10**6), None),
    "default@80x60": ("80x60", _default, None),
    "default@160x120": ("160x120", _default, None),
    "default-2threads": (None, _default, 2),
    "channels-first": (None, _channels_first, None),
    "cnn-critic": (None, _cnn_critic, None),
    "4x4-updates": (None, _epochs(4, 4), None),
}
DEFAULT_VARIANTS = ("default", "channels-first", "landed", "default@80x60", "default-2threads", "cnn-critic",
                    "4x4-updates")


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--json", default=None, help="also write the results there (kernels/results/train.json)")
    parser.add_argument("--num-envs", type=int, default=64, help="envs stepped at once (default 64)")
    parser.add_argument("--steps-per-env", type=int, default=32, help="rollout length of an iteration (default 32)")
    parser.add_argument("--repeats", type=int, default=4, help="timed rounds after the warm-up round (default 4)")
    parser.add_argument("--variants", nargs="+", default=list(DEFAULT_VARIANTS), choices=sorted(VARIANTS),
                        help=f"with-learning rows (default {' '.join(DEFAULT_VARIANTS)})")
    parser.add_argument("--env-images", nargs="+", default=[TRAIN_IMAGE, "160x120"], metavar="WxH",
                        help=f"env-only rows (default {TRAIN_IMAGE} 160x120)")
    parser.add_argument("--scenes", nargs="+", default=["train_000", "train_001"],
                        help="generated homes (default train_000 train_001) or box_home")
    parser.add_argument("--skill", default="find_per", help="the skill task the env runs (default find_per)")
    parser.add_argument("--torch-threads", type=int, default=1, help="torch threads of the default rows (default 1)")
    parser.add_argument("--verbose", action="store_true", help="also show the libraries' banners and warnings")
    args = parser.parse_args(argv)
    configure_process(verbose=args.verbose)
    os.environ.setdefault("WARP_CACHE_PATH", str(ROOT / ".warp_cache"))
    import torch

    from train.rsl_train import parse_image
    from train.runner import HomeRunner
    from vilabot_warp.env.config import EnvConfig
    from vilabot_warp.env.vec_env import HomeVecEnv
    from vilabot_warp.env.world import build_world
    from vilabot_warp.runtime import stdout_banners_hidden
    from vilabot_warp.skills import make_env

    worlds: dict = {}
    load_before = os.getloadavg()

    def env_for(image: str):
        w, h = parse_image(image)
        cfg = EnvConfig(num_envs=args.num_envs, scenes=tuple(args.scenes), skill=args.skill, image_width=w,
                        image_height=h, max_episode_steps=200)
        if image not in worlds:
            worlds[image] = build_world(cfg)
        return make_env(cfg, world=worlds[image])

    steps = args.num_envs * args.steps_per_env
    rows = {}  # name -> dict with a "run" callable: one timed iteration -> (seconds, learn seconds)
    for image in args.env_images:
        env = env_for(image)
        g = torch.Generator().manual_seed(0)

        def run(env=env, g=g):
            # Uniform over every action, the terminal one too, as the untrained policy acts: its
            # episodes end (and reset, which costs) as often as in the first iterations of training.
            actions = torch.randint(0, env.num_actions, (args.steps_per_env, env.num_envs), generator=g)
            t = time.perf_counter()
            for a in actions:
                env.step(a)
            return time.perf_counter() - t, 0.0

        rows[f"env@{image}"] = {"kind": "env only", "image": image, "torch_threads": args.torch_threads, "run": run}
    for name in args.variants:
        image, factory, threads = VARIANTS[name]
        image = image or TRAIN_IMAGE
        w, h = parse_image(image)
        vec = HomeVecEnv(env_for(image))
        cfg = factory(vec.num_categories, "goal" in vec.get_observations().keys(), args.steps_per_env, (h, w))  # noqa: SIM118
        with stdout_banners_hidden():
            runner = HomeRunner(vec, cfg.runner_dict(), log_dir=None, device="cpu")
        spent = {"learn": 0.0}
        update = runner.alg.update

        def timed_update(update=update, spent=spent):
            t = time.perf_counter()
            out = update()
            spent["learn"] = time.perf_counter() - t
            return out

        runner.alg.update = timed_update
        nthreads = threads or args.torch_threads

        def run(runner=runner, spent=spent, nthreads=nthreads):
            torch.set_num_threads(nthreads)
            t = time.perf_counter()
            runner.learn(num_learning_iterations=1)
            wall = time.perf_counter() - t
            torch.set_num_threads(args.torch_threads)
            return wall, spent["learn"]

        a = cfg.algorithm
        rows[name] = {"kind": "with learning", "image": image, "torch_threads": nthreads,
                      "critic": cfg.critic.class_name.split(":")[-1], "epochs": a.num_learning_epochs,
                      "mini_batches": a.num_mini_batches, "cnn_channels": list(cfg.actor.cnn_cfg.output_channels),
                      "run": run}
    torch.set_num_threads(args.torch_threads)
    times = {name: [] for name in rows}
    for r in range(args.repeats + 1):
        for name, row in rows.items():
            wall, learn = row["run"]()
            if r:  # round 0 warms up (compiles, allocates, fills caches)
                times[name].append((wall, learn))
    load_after = os.getloadavg()
    results = []
    for name, row in rows.items():
        best = min(times[name])
        med = statistics.median(w for w, _ in times[name])
        out = {k: v for k, v in row.items() if k != "run"}
        out.update(name=name, steps_per_s_best=round(steps / best[0], 1), steps_per_s_median=round(steps / med, 1),
                   iteration_s_best=round(best[0], 3), learn_s_of_best=round(best[1], 3))
        results.append(out)
        learn = f", learn {best[1]:.2f} s" if row["kind"] == "with learning" else ""
        print(f"{name:18s} {row['kind']:13s} {row['image']:>8s} threads {out['torch_threads']}: "
              f"{out['steps_per_s_best']:7.0f} steps/s best, {out['steps_per_s_median']:7.0f} median "
              f"(iteration {best[0]:.2f} s{learn})", flush=True)
    result = {"num_envs": args.num_envs, "steps_per_env": args.steps_per_env, "scenes": args.scenes,
              "skill": args.skill, "repeats": args.repeats, "machine": f"{platform.machine()} {os.cpu_count()} cores",
              "cpu": cpu_model(),
              "when_utc": time.strftime("%Y-%m-%d %H:%M", time.gmtime()),
              "load_average_1min_before_after": [round(load_before[0], 2), round(load_after[0], 2)],
              "results": results}
    if args.json:
        os.makedirs(os.path.dirname(os.path.abspath(args.json)), exist_ok=True)
        with open(args.json, "w") as f:
            json.dump(result, f, indent=2)
    return 0


if __name__ == "__main__":
    sys.exit(main())
