"""One worker's composed-run batch step: env steps/s and where its time goes.

    python kernels/bench_composed.py [--task V2.2] [--steps 300] [--warmup 50] [--episodes-per-scene 20]
        [--envs-per-home 1] [--json FILE]

It runs ``vilabot eval``'s worker loop (``ComposedRunner`` over the 11 test homes, the classical
skills, gt segmentation, one torch and one Taichi thread, as each ``--workers`` process does) for
``--warmup`` + ``--steps`` batch steps of the task's first episodes, and times the steps after the
warm-up, split into the ray cast (``RayCaster.render``, the bound: the step cannot be faster than
its cast), the skills' controllers (``act``) and the rest of the env step. The peer is that bound:
the share of the step the cast takes. ``vilabot eval --workers 2`` runs two such loops on the two
cores, so its env steps/s are about twice this figure.
"""

from __future__ import annotations

import argparse
import functools
import json
import platform
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from vilabot_warp.runtime import configure_process


class _Stop(Exception):
    """Raised from the wrapped env step once the measured steps are done."""


def bench(task: str, steps: int, warmup: int, episodes_per_scene: int, envs_per_home: int) -> dict:
    import torch

    from vilabot_warp.eval.cli import _build_planner
    from vilabot_warp.eval.composed_eval import EvalSettings, build_homes, draw_all, parse_skills, plan_all
    from vilabot_warp.eval.composed_runner import SKILLS, ComposedRunner
    from vilabot_warp.eval.homes import split_scenes
    from vilabot_warp.eval.skill_eval import make_policy
    from vilabot_warp.sensors.taichi_backend import init_taichi
    from vilabot_warp.skills.registry import make_env

    torch.set_num_threads(1)
    init_taichi("cpu", cpu_threads=1)
    names, home_seed = split_scenes("test", None)
    settings = EvalSettings(tasks=(task,), seg="gt", policies=parse_skills("heuristic"), scenes=names,
                            home_seed=home_seed, scenes_dir=None, episodes_per_scene=episodes_per_scene,
                            envs_per_home=envs_per_home)
    homes, _ = build_homes(settings, with_caster=False)
    episodes = draw_all(settings, homes)
    plans = plan_all(episodes, _build_planner(argparse.Namespace(planner="offline"), False))
    world, cfg = build_homes(settings)
    env = make_env(cfg, world=world, skills=SKILLS)
    policies = {name: make_policy(policy, env, name) for name, policy in settings.policies}

    spent = {"cast": 0.0, "skills": 0.0}
    count = {"steps": 0, "t0": 0.0}

    def timed(fn, key):
        @functools.wraps(fn)  # the runner reads act's signature (``active``) through __wrapped__
        def wrapper(*args, **kw):
            t = time.perf_counter()
            try:
                return fn(*args, **kw)
            finally:
                if count["steps"] >= warmup:
                    spent[key] += time.perf_counter() - t
        return wrapper

    caster = env.world.caster
    caster.render = timed(caster.render, "cast")
    policies = {name: (timed(act, "skills"), reset) for name, (act, reset) in policies.items()}
    step = env.step

    def counted_step(actions):
        if count["steps"] == warmup:
            count["t0"] = time.perf_counter()
            spent.update(cast=0.0, skills=0.0)
        out = step(actions)
        count["steps"] += 1
        if count["steps"] == warmup + steps:
            raise _Stop
        return out

    env.step = counted_step
    runner = ComposedRunner(env, policies, lambda ep: plans[ep.key], seed=settings.seed)
    try:
        runner.run(episodes, lambda record, trace: None)
    except _Stop:
        pass
    wall = time.perf_counter() - count["t0"]
    if count["steps"] < warmup + steps:
        raise SystemExit(f"bench_composed: the episodes ended after {count['steps']} batch steps; "
                         "raise --episodes-per-scene")
    return {
        "task": task, "num_envs": env.num_envs, "envs_per_home": envs_per_home, "batch_steps": steps,
        "ms_per_batch_step": 1000 * wall / steps, "env_steps_per_s": env.num_envs * steps / wall,
        "cast_share": spent["cast"] / wall, "skills_share": spent["skills"] / wall,
        "rest_share": 1.0 - (spent["cast"] + spent["skills"]) / wall,
    }


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--task", default="V2.2", choices=("V1.1", "V1.2", "V2.1", "V2.2"))
    p.add_argument("--steps", type=int, default=300)
    p.add_argument("--warmup", type=int, default=50)
    p.add_argument("--episodes-per-scene", type=int, default=20)
    p.add_argument("--envs-per-home", type=int, default=1)
    p.add_argument("--json", type=Path, help="also write the result here")
    args = p.parse_args()
    if min(args.steps, args.episodes_per_scene, args.envs_per_home) < 1 or args.warmup < 0:
        p.error("--steps, --episodes-per-scene and --envs-per-home must be >= 1, --warmup >= 0")
    configure_process()
    result = bench(args.task, args.steps, args.warmup, args.episodes_per_scene, args.envs_per_home)
    result.update(machine=platform.machine(), processor=platform.processor() or None,
                  when=time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime()))
    print(json.dumps(result, indent=2))
    if args.json:
        args.json.parent.mkdir(parents=True, exist_ok=True)
        args.json.write_text(json.dumps(result, indent=2) + "\n")


if __name__ == "__main__":
    main()
