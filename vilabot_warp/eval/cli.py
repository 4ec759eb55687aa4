"""The evaluation commands: their arguments and printing; the runs live beside this module.

    vilabot skill-eval --skill find_per --policy heuristic --split test --episodes 110 --json

    vilabot eval --task V2.1 --seg gt --skills heuristic --split test --episodes-per-scene 100 --out runs/eval

``skill-eval`` runs ``vilabot_warp.eval.skill_eval``; ``eval`` runs ``vilabot_warp.eval.composed_eval``.
"""

from __future__ import annotations

import json

from vilabot_warp.errors import UserError


def register(subparsers) -> None:
    p = subparsers.add_parser("skill-eval", help="evaluate one skill (heuristic or a checkpoint) on the test homes",
                              description="Success rate, SPL and mean steps of one skill over a split's homes.")
    p.add_argument("--skill", required=True, help="find_per, find_obj, gaze_at_obj, pick_obj, find_tar, place_obj")
    p.add_argument("--policy", default="heuristic",
                   help="'heuristic' (the classical controller), 'do-nothing' (the terminal action at step 0: "
                        "the baseline), 'field-teacher' (Find skills and GazeAtObj: the DAgger teacher that reads the "
                        "learned policy's own memory) or an rsl-rl checkpoint (.pt or its folder)")
    p.add_argument("--split", default="test",
                   help="which homes (default: test, the 11 unseen homes; val: the 6 train homes the training "
                        "scripts leave out by default, to choose a checkpoint on; holdout: 12 homes of no split, "
                        "that the segmenter never saw either, to choose a --seg pred setting on)")
    p.add_argument("--episodes", type=int, default=110, help="episodes in all, spread over the homes (default 110)")
    p.add_argument("--num-envs", type=int, default=None, help="robots stepped at once (default: one per home)")
    p.add_argument("--seg", default="gt", metavar="{gt,pred}",
                   help="segmentation: gt (ray-cast labels, default) or pred (the learned segmenter of "
                        "checkpoints/perception/)")
    p.add_argument("--segmenter", default=None, metavar="DIR",
                   help="with --seg pred: a segmenter checkpoint folder instead of checkpoints/perception/")
    p.add_argument("--scenes", default=None, help="a directory of .usda homes instead of generated ones")
    p.add_argument("--max-steps", type=int, default=None, help="episode time-out, steps (default: the env's 500)")
    p.add_argument("--seed", type=int, default=0, help="episode seed (default 0)")
    p.add_argument("--caster-backend", default="auto", help="ray-cast backend: auto (default), warp or taichi")
    p.add_argument("--no-home-cache", action="store_true", help="build the homes again instead of reusing them")
    p.add_argument("--json", action="store_true", help="print the result as one JSON object")
    p.add_argument("--trace", default=None, metavar="DIR",
                   help="write DIR/episodes.jsonl (one line an episode) and a top-down PNG of each failed episode")
    p.set_defaults(func=run_skill_eval_cli)
    register_eval(subparsers)


def register_eval(subparsers) -> None:
    p = subparsers.add_parser(
        "eval", help="the composed evaluation: Table I on V1.1, V1.2, V2.1, V2.2 (resumable)",
        description="Find the person, hear a request, plan, and carry the plan out skill by skill, in homes "
                    "the skills never saw; writes DIR/episodes.jsonl (resumable), DIR/table.{md,csv,json}, "
                    "Fig. 1 pictures and videos.")
    p.add_argument("--task", default="V1.1", help="V1.1, V1.2, V2.1, V2.2, a comma list, or all (default V1.1)")
    p.add_argument("--seg", default="gt", metavar="{gt,pred}",
                   help="segmentation: gt (default) or pred (the learned segmenter of checkpoints/perception/)")
    p.add_argument("--segmenter", default=None, metavar="DIR",
                   help="with --seg pred: a segmenter checkpoint folder instead of checkpoints/perception/")
    p.add_argument("--skills", default="heuristic",
                   help="heuristic (default), rl (the shipped checkpoints where they exist), or "
                        "skill=heuristic|rl|PATH,... per skill")
    p.add_argument("--split", default="test",
                   help="which homes (default: test, the 11 unseen homes; val: the 6 train homes the training "
                        "scripts leave out by default, to choose a checkpoint on)")
    p.add_argument("--scenes", default=None, help="a directory of .usda homes instead of generated ones")
    p.add_argument("--episodes-per-scene", type=int, default=100, help="episodes per home and task (default 100)")
    p.add_argument("--seed", type=int, default=0, help="episode seed (default 0)")
    p.add_argument("--workers", type=int, default=1, help="processes (or Ray tasks at once) (default 1)")
    p.add_argument("--ray-address", default=None,
                   help="run the episodes as tasks on this Ray cluster ('local' starts one here; needs ray)")
    p.add_argument("--envs-per-home", type=int, default=1, help="robots per home in a worker's batch (default 1)")
    p.add_argument("--planner", default="offline", choices=("offline", "llm"), help="offline (default) or llm")
    p.add_argument("--llm-url", help="with --planner llm: an OpenAI-compatible server, e.g. http://127.0.0.1:8080/v1")
    p.add_argument("--llm-model", help="with --planner llm: the model name the server expects")
    p.add_argument("--fallback", action="store_true", help="plan offline when the LLM server is unreachable")
    p.add_argument("--caster-backend", default="auto", help="ray-cast backend: auto (default), warp or taichi")
    p.add_argument("--video", type=int, default=0, metavar="N", help="write the first N episodes as MP4")
    p.add_argument("--figures", type=int, default=3, metavar="N", help="Fig. 1 pictures of the first N (default 3)")
    p.add_argument("--out", required=True, metavar="DIR", help="where the run lives (a rerun resumes it)")
    p.set_defaults(func=run_eval_cli)


def _check_llm(args) -> bool:
    """True when the LLM server answers; False (said on stderr) when it does not and --fallback is set."""
    import socket
    import sys
    from urllib.parse import urlparse

    if not (args.llm_url and args.llm_model):
        raise UserError("--planner llm needs --llm-url and --llm-model")
    url = urlparse(args.llm_url)
    if url.scheme not in ("http", "https") or not url.hostname:
        raise UserError(f"--llm-url {args.llm_url!r} must be an http(s) URL")
    try:
        with socket.create_connection((url.hostname, url.port or (443 if url.scheme == "https" else 80)), timeout=3):
            return True
    except OSError as error:
        if not args.fallback:
            raise UserError(f"the LLM server at {args.llm_url} is unreachable ({error.strerror or error}); "
                            "start it, or add --fallback to plan offline") from error
        print(f"vilabot eval: the LLM server at {args.llm_url} is unreachable; planning offline (--fallback)",
              file=sys.stderr)
        return False


def run_eval_cli(args) -> int:
    from vilabot_warp.eval.composed_eval import EvalSettings, parse_skills, parse_tasks, run_eval
    from vilabot_warp.eval.homes import split_scenes
    from vilabot_warp.paths import check_output_dir

    out = check_output_dir(args.out)  # before anything loads: a bad folder fails at once
    tasks = parse_tasks(args.task)
    if args.seg not in ("gt", "pred"):
        raise UserError(f"--seg must be gt or pred, got {args.seg!r}")
    if args.seg == "pred":
        from vilabot_warp.perception.segmenter import check_checkpoint

        check_checkpoint(args.segmenter)
    for name in ("episodes_per_scene", "workers", "envs_per_home"):
        if getattr(args, name) < 1:
            raise UserError(f"--{name.replace('_', '-')} must be >= 1, got {getattr(args, name)}")
    if args.video < 0 or args.figures < 0:
        raise UserError("--video and --figures take a count >= 0")
    from vilabot_warp.sensors.caster import BACKENDS

    if args.caster_backend not in BACKENDS:
        raise UserError(f"unknown ray-cast backend {args.caster_backend!r}; choose one of {', '.join(BACKENDS)}")
    if args.ray_address:
        try:
            import ray  # noqa: F401
        except ImportError as error:
            raise UserError("--ray-address needs Ray: pip install 'ray[default]' (an optional extra)") from error
    use_llm = args.planner == "llm" and _check_llm(args)
    policies = parse_skills(args.skills)
    names, home_seed = split_scenes(args.split, args.scenes)
    settings = EvalSettings(tasks=tasks, seg=args.seg, segmenter=args.segmenter, policies=policies, scenes=names,
                            home_seed=home_seed,
                            scenes_dir=args.scenes, episodes_per_scene=args.episodes_per_scene, seed=args.seed,
                            caster_backend=args.caster_backend, envs_per_home=args.envs_per_home)
    planner = _build_planner(args, use_llm)
    rows = run_eval(settings, out, planner, workers=args.workers, ray_address=args.ray_address, video=args.video,
                    figures=args.figures, extra_config={"planner": "llm" if use_llm else "offline",
                                                        "llm_model": args.llm_model if use_llm else None})
    print((out / "table.md").read_text(), end="")
    return 0 if rows else 1


def _build_planner(args, use_llm: bool):
    from vilabot_warp.planner.dataset_builder import load_non_tasks, load_split
    from vilabot_warp.planner.offline import OfflinePlanner

    offline = OfflinePlanner(load_split("train"), non_tasks=load_non_tasks("train"))
    if not use_llm:
        return offline
    from vilabot_warp.planner.llm import LLMConfig, LLMPlanner

    return LLMPlanner(LLMConfig(url=args.llm_url, model=args.llm_model), offline, fallback=args.fallback)


def run_skill_eval_cli(args) -> int:
    from vilabot_warp.eval.homes import split_scenes
    from vilabot_warp.eval.skill_eval import check_request, skill_eval

    if args.episodes < 1:
        raise UserError(f"--episodes must be >= 1, got {args.episodes}")
    if args.num_envs is not None and args.num_envs < 1:
        raise UserError(f"--num-envs must be >= 1, got {args.num_envs}")
    if args.max_steps is not None and args.max_steps < 1:
        raise UserError(f"--max-steps must be >= 1, got {args.max_steps}")
    check_request(args.skill, args.policy, args.seg, args.caster_backend, args.segmenter)
    names, home_seed = split_scenes(args.split, args.scenes)
    result = skill_eval(skill=args.skill, policy=args.policy, scenes=names, episodes=args.episodes,
                        num_envs=args.num_envs, segmentation=args.seg, scenes_dir=args.scenes,
                        max_steps=args.max_steps, seed=args.seed, home_seed=home_seed,
                        caster_backend=args.caster_backend, trace_dir=args.trace,
                        use_home_cache=not args.no_home_cache, segmenter=args.segmenter)
    if args.json:
        print(json.dumps(result))
    else:
        for k, v in result.items():
            print(f"{k:>14}: {v}")
    return 0
