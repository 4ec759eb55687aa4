"""``vilabot skill-eval``: success rate, SPL and episode length of one skill on the test homes.

    vilabot skill-eval --skill find_per --policy heuristic --split test --episodes 110 --json

Episodes are spread evenly over the split's homes (11 test homes: episode k runs in home
k mod 11, seeded from (home, episode) by the env). ``--policy heuristic`` runs the classical
controller (``vilabot_warp.skills.classical.controllers``); a PATH runs an rsl-rl checkpoint.
"""

from __future__ import annotations

import inspect
import json
import sys
import time
from pathlib import Path

import numpy as np
import torch
from tqdm import tqdm

from vilabot_warp.errors import UserError


def split_scenes(split: str, scenes_dir: str | None = None) -> tuple[tuple[str, ...], int | None]:
    """The home names of ``split`` and the seed they are generated from.

    With ``--scenes DIR`` (``.usda`` homes): the stems of the files whose name starts with the
    split (all files when none does), seed None (loaded, not generated). Otherwise the authoring
    pipeline's splits (``scenes_usd/splits.json``, or its built-in names) and its seed, so the
    homes generated in memory are the ones ``vilabot scenes build`` writes.
    """
    if scenes_dir is not None:
        d = Path(scenes_dir)
        if not d.is_dir():
            raise UserError(f"--scenes {scenes_dir}: no such directory")
        stems = sorted(p.stem for p in d.glob("*.usda"))
        if not stems:
            raise UserError(f"--scenes {scenes_dir}: no .usda homes in it")
        chosen = [s for s in stems if s.startswith(split)]
        return tuple(chosen or stems), None
    from vilabot_warp.scene.authoring_cli import DEFAULT_SEED, read_splits

    splits = read_splits(None)
    if split not in splits or not isinstance(splits[split], list):
        names = [k for k, v in splits.items() if isinstance(v, list)]
        raise UserError(f"unknown split {split!r}; choose one of {', '.join(names)}")
    return tuple(splits[split]), int(splits.get("seed", DEFAULT_SEED))


def register(subparsers) -> None:
    p = subparsers.add_parser("skill-eval", help="evaluate one skill (heuristic or a checkpoint) on the test homes")
    p.add_argument("--skill", required=True, help="find_per, find_obj, gaze_at_obj, pick_obj, find_tar, place_obj")
    p.add_argument("--policy", default="heuristic", help="'heuristic' or the path of an rsl-rl checkpoint")
    p.add_argument("--split", default="test", help="which homes (default: test, the 11 unseen homes)")
    p.add_argument("--episodes", type=int, default=110, help="episodes in all, spread over the homes")
    p.add_argument("--num-envs", type=int, default=None, help="robots stepped at once (default: one per home)")
    p.add_argument("--segmentation", choices=("gt", "predicted"), default="gt")
    p.add_argument("--scenes", default=None, help="a directory of .usda homes instead of generated ones")
    p.add_argument("--max-steps", type=int, default=None, help="episode time-out, steps (default: the env's)")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--caster-backend", default="auto", help="ray-cast backend: auto, warp or taichi")
    p.add_argument("--json", action="store_true", help="print the result as one JSON object")
    p.add_argument("--trace", default=None, metavar="DIR",
                   help="write DIR/episodes.jsonl (one line an episode) and a top-down PNG of each failed episode")
    p.set_defaults(func=run_skill_eval_cli)


def run_skill_eval_cli(args) -> int:
    if args.episodes < 1:
        raise UserError(f"--episodes must be >= 1, got {args.episodes}")
    if args.num_envs is not None and args.num_envs < 1:
        raise UserError(f"--num-envs must be >= 1, got {args.num_envs}")
    names, home_seed = split_scenes(args.split, args.scenes)
    result = skill_eval(skill=args.skill, policy=args.policy, scenes=names, episodes=args.episodes,
                        num_envs=args.num_envs, segmentation=args.segmentation, scenes_dir=args.scenes,
                        max_steps=args.max_steps, seed=args.seed, home_seed=home_seed,
                        caster_backend=args.caster_backend, trace_dir=args.trace)
    if args.json:
        print(json.dumps(result))
    else:
        for k, v in result.items():
            print(f"{k:>14}: {v}")
    return 0


def _make_env(skill, scenes, num_envs, segmentation, scenes_dir, max_steps, seed, home_seed=None,
              caster_backend="auto"):
    try:
        from vilabot_warp.skills import make_env
        from vilabot_warp.env.config import EnvConfig
        from vilabot_warp.skills.registry import SKILLS
    except ImportError as error:
        raise UserError(f"the batched env is not available ({error})") from error
    if skill not in SKILLS:
        raise UserError(f"unknown skill {skill!r}; choose one of {', '.join(sorted(SKILLS))}")
    kw = {"num_envs": num_envs, "scenes": tuple(scenes), "skill": skill, "segmentation": segmentation,
          "seed": seed, "caster_backend": caster_backend}
    if scenes_dir is not None:
        kw["scenes_dir"] = scenes_dir
    if max_steps is not None:
        kw["max_episode_steps"] = max_steps
    cfg = EnvConfig(**kw)
    world = None
    if scenes_dir is None and home_seed is not None:
        from vilabot_warp.env.world import build_world
        from vilabot_warp.scene.generator import generate_home

        homes = [generate_home(name, home_seed) for name in tqdm(scenes, desc="generating homes", unit="home",
                                                                 file=sys.stderr, leave=False)]
        world = build_world(cfg, scenes=homes)
    return make_env(cfg, world=world)


def _checkpoint_config(policy: str, skill: str) -> dict:
    """The rsl-rl train config of checkpoint ``policy`` (``config.json`` beside it), checked."""
    path = Path(policy)
    if not path.is_file():
        raise UserError(f"no such checkpoint: {policy} (or say --policy heuristic)")
    conf_path = path.parent / "config.json"
    if not conf_path.is_file():
        raise UserError(f"{policy}: no config.json beside the checkpoint (train/rsl_train.py writes one)")
    try:
        conf = json.loads(conf_path.read_text())
        train_cfg, trained_skill = conf["train"], conf["env"]["skill"]
    except (ValueError, KeyError, TypeError) as error:
        raise UserError(f"{conf_path}: not a train/rsl_train.py config ({error})") from error
    if trained_skill != skill:
        raise UserError(f"{policy} was trained for skill {trained_skill!r}, not {skill!r}")
    return train_cfg


def _make_policy(policy: str, env):
    """(act(obs) -> actions, reset(env_ids)) for 'heuristic' or a checkpoint path."""
    if policy == "heuristic":
        from vilabot_warp.env.world import intrinsics_of
        from vilabot_warp.skills.classical.controllers import make_controller

        ctrl = make_controller(env.cfg.skill, env.num_envs, env.channel_names, env.action_names,
                               intrinsics_of(env.cfg), terminal_action=env.task.terminal_action)
        return ctrl.act, ctrl.reset
    _checkpoint_config(policy, env.cfg.skill)
    from vilabot_warp.skills.policy import load_policy

    try:
        act = load_policy(policy, env)
    except (RuntimeError, KeyError, OSError) as error:  # torch/pickle trouble: one line, which file
        raise UserError(f"cannot load checkpoint {policy}: {type(error).__name__}: {error}") from error

    def reset(env_ids):
        return None

    return act, reset


def skill_eval(skill: str, policy: str, scenes, episodes: int, num_envs=None, segmentation="gt",
               scenes_dir=None, max_steps=None, seed=0, home_seed=None, caster_backend="auto",
               progress=True, trace_dir=None, trace_all=False) -> dict:
    """Run ``episodes`` episodes of ``skill`` spread over ``scenes``; the summary dict.

    ``home_seed`` given: the homes are generated in memory from (name, home_seed); else the env
    loads or makes them by name. Env ``i`` lives in home ``i mod len(scenes)``; each env runs its share of episodes (env i gets
    the episodes k = i, i + K, ...), so home h runs episodes h, h + H, ... whatever K is when K is a
    multiple of the number of homes (the default, K = number of homes). ``trace_dir``: write
    ``episodes.jsonl`` and a picture of every failed episode (every one with ``trace_all``) there
    (``skills.trace``).
    """
    if policy != "heuristic":
        _checkpoint_config(policy, skill)  # fail fast, before the homes are built
    k = num_envs or min(len(scenes), episodes) or 1
    tracer = None
    if trace_dir is not None:  # before the homes are built: a bad folder fails fast
        from vilabot_warp.skills.trace import EpisodeTracer

        tracer = EpisodeTracer(trace_dir, k, draw_all=trace_all)
    env = _make_env(skill, scenes, k, segmentation, scenes_dir, max_steps, seed, home_seed, caster_backend)
    act, reset = _make_policy(policy, env)
    quota = np.array([len(range(i, episodes, k)) for i in range(k)], np.int64)
    finished = np.zeros(k, np.int64)
    successes, spls, lengths = [], [], []
    reset(torch.arange(k))
    obs = env.get_observations()
    # The heuristic controllers can skip the envs that have run their share of episodes.
    takes_active = "active" in inspect.signature(act).parameters
    t0 = time.time()
    bar = tqdm(total=episodes, desc=f"skill-eval {skill}", unit="ep", disable=not progress, file=sys.stderr)
    with torch.inference_mode():
        while (finished < quota).any():
            actions = act(obs, finished < quota) if takes_active else act(obs)
            if tracer is not None:
                tracer.before_step(env)
                scene_of, episode_of = env.state.scene.tolist(), env.state.episode.tolist()
            obs, _, dones, extras = env.step(actions)
            stats = extras["episode_stats"]
            ids = torch.nonzero(dones).flatten().tolist()
            for i in ids:
                if finished[i] < quota[i]:
                    if tracer is not None:
                        tracer.episode_done(env, i, scene_of[i], episode_of[i], stats,
                                            extras["final_base_xy"][i].cpu().numpy())
                    successes.append(bool(stats["success"][i]))
                    spls.append(float(stats["spl"][i]))
                    lengths.append(int(stats["steps"][i]))
                    finished[i] += 1
                    bar.update(1)
                elif tracer is not None:
                    tracer.paths[i] = []  # past its share: not recorded
            if ids:
                reset(torch.as_tensor(ids))
    bar.close()
    if progress:
        print(f"skill-eval: {len(successes)} episodes in {time.time() - t0:.1f} s", file=sys.stderr)
    return {
        "skill": skill,
        "policy": policy,
        "episodes": len(successes),
        "success_rate": round(float(np.mean(successes)), 4),
        "spl": round(float(np.mean(spls)), 4) if env.task.navigates else None,
        "mean_steps": round(float(np.mean(lengths)), 2),
    }
