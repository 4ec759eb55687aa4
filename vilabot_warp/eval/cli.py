"""The evaluation commands: their arguments and printing; the runs live beside this module.

    vilabot skill-eval --skill find_per --policy heuristic --split test --episodes 110 --json

``skill-eval`` runs ``vilabot_warp.eval.skill_eval``.
"""

from __future__ import annotations

import json

from vilabot_warp.errors import UserError


def register(subparsers) -> None:
    p = subparsers.add_parser("skill-eval", help="evaluate one skill (heuristic or a checkpoint) on the test homes",
                              description="Success rate, SPL and mean steps of one skill over a split's homes.")
    p.add_argument("--skill", required=True, help="find_per, find_obj, gaze_at_obj, pick_obj, find_tar, place_obj")
    p.add_argument("--policy", default="heuristic",
                   help="'heuristic' (the classical controller) or an rsl-rl checkpoint (.pt or its folder)")
    p.add_argument("--split", default="test", help="which homes (default: test, the 11 unseen homes)")
    p.add_argument("--episodes", type=int, default=110, help="episodes in all, spread over the homes (default 110)")
    p.add_argument("--num-envs", type=int, default=None, help="robots stepped at once (default: one per home)")
    p.add_argument("--seg", "--segmentation", dest="seg", default="gt", metavar="{gt,pred}",
                   help="segmentation: gt (ray-cast labels, default) or pred (the learned segmenter)")
    p.add_argument("--scenes", default=None, help="a directory of .usda homes instead of generated ones")
    p.add_argument("--max-steps", type=int, default=None, help="episode time-out, steps (default: the env's 500)")
    p.add_argument("--seed", type=int, default=0, help="episode seed (default 0)")
    p.add_argument("--caster-backend", default="auto", help="ray-cast backend: auto (default), warp or taichi")
    p.add_argument("--no-home-cache", action="store_true", help="build the homes again instead of reusing them")
    p.add_argument("--json", action="store_true", help="print the result as one JSON object")
    p.add_argument("--trace", default=None, metavar="DIR",
                   help="write DIR/episodes.jsonl (one line an episode) and a top-down PNG of each failed episode")
    p.set_defaults(func=run_skill_eval_cli)


def run_skill_eval_cli(args) -> int:
    from vilabot_warp.eval.homes import split_scenes
    from vilabot_warp.eval.skill_eval import check_request, skill_eval

    if args.episodes < 1:
        raise UserError(f"--episodes must be >= 1, got {args.episodes}")
    if args.num_envs is not None and args.num_envs < 1:
        raise UserError(f"--num-envs must be >= 1, got {args.num_envs}")
    if args.max_steps is not None and args.max_steps < 1:
        raise UserError(f"--max-steps must be >= 1, got {args.max_steps}")
    check_request(args.skill, args.policy, args.seg, args.caster_backend)
    names, home_seed = split_scenes(args.split, args.scenes)
    result = skill_eval(skill=args.skill, policy=args.policy, scenes=names, episodes=args.episodes,
                        num_envs=args.num_envs, segmentation=args.seg, scenes_dir=args.scenes,
                        max_steps=args.max_steps, seed=args.seed, home_seed=home_seed,
                        caster_backend=args.caster_backend, trace_dir=args.trace,
                        use_home_cache=not args.no_home_cache)
    if args.json:
        print(json.dumps(result))
    else:
        for k, v in result.items():
            print(f"{k:>14}: {v}")
    return 0
