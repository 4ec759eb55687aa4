"""``vilabot plan`` and ``vilabot plan-eval``.

    vilabot plan "I am feeling hungry, bring me something sweet" --objects cookie,apple,mug --receptacles counter
    vilabot plan "Move the knife to the counter" --scene scenes_usd/homes/home_000.usda --json
    vilabot plan "..." --backend llm --llm-url http://127.0.0.1:8080/v1 --llm-model qwen --fallback
    vilabot plan-eval --split test --json
"""

from __future__ import annotations

import json
from pathlib import Path

from vilabot_warp.errors import UserError
from vilabot_warp.scene.catalog import OBJECT_BY_NAME, OBJECTS, RECEPTACLE_BY_NAME, RECEPTACLES


def register(subparsers) -> None:
    plan = subparsers.add_parser("plan", help="turn a request into a validated plan of skills")
    plan.add_argument("query", help='the request, e.g. "Bring me an apple"')
    home = plan.add_argument_group("the home (default: every object and receptacle of the catalogue)")
    home.add_argument("--scene", type=Path, help="a USD home; its instance classes are O and R")
    home.add_argument("--objects", help="comma-separated catalogue object names present (O)")
    home.add_argument("--receptacles", help="comma-separated catalogue receptacle names present (R)")
    _backend_args(plan)
    plan.add_argument("--json", action="store_true", help='print {"query": ..., "steps": [...]}')
    plan.set_defaults(func=run_plan)

    ev = subparsers.add_parser("plan-eval", help="exact-plan and grounding accuracy on a dataset split")
    ev.add_argument("--split", default="test", choices=("train", "test"))
    ev.add_argument("--limit", type=int, default=None, help="only the first N records")
    _backend_args(ev)
    ev.add_argument("--json", action="store_true", help="print the summary as JSON")
    ev.set_defaults(func=run_plan_eval)


def _backend_args(parser) -> None:
    parser.add_argument("--backend", default="offline", choices=("offline", "llm"))
    parser.add_argument("--llm-url", help="OpenAI-compatible server, e.g. http://127.0.0.1:8080/v1")
    parser.add_argument("--llm-model", help="model name the server expects")
    parser.add_argument("--llm-timeout", type=float, default=30.0, help="seconds per reply (default 30)")
    parser.add_argument("--fallback", action="store_true", help="plan offline when the LLM fails")
    parser.add_argument("--data", type=Path, default=None, help="dataset folder (default data/queries)")


def _names(text: str, known: dict, what: str) -> tuple[str, ...]:
    names = tuple(n.strip() for n in text.split(",") if n.strip())
    unknown = [n for n in names if n not in known]
    if unknown:
        raise UserError(f"unknown {what} {', '.join(unknown)} (catalogue names in snake_case, e.g. "
                        f"{', '.join(list(known)[:4])})")
    if not names:
        raise UserError(f"--{what.split()[0]}s is empty")
    return names


def home_from_args(args) -> tuple[tuple[str, ...], tuple[str, ...]]:
    """(O, R) from --scene, or --objects/--receptacles, or the whole catalogue."""
    if args.scene is not None:
        if args.objects or args.receptacles:
            raise UserError("give either --scene or --objects/--receptacles, not both")
        from vilabot_warp.scene.usd_loader import load_stage

        geometry = load_stage(args.scene)
        classes = {i.class_name for i in geometry.instances}
        objects = tuple(o.name for o in OBJECTS if o.name in classes)
        receptacles = tuple(r.name for r in RECEPTACLES if r.name in classes)
        if not objects:
            raise UserError(f"{args.scene} has no catalogue objects to fetch")
        return objects, receptacles
    objects = _names(args.objects, OBJECT_BY_NAME, "object") if args.objects is not None \
        else tuple(o.name for o in OBJECTS)
    receptacles = _names(args.receptacles, RECEPTACLE_BY_NAME, "receptacle") if args.receptacles is not None \
        else tuple(r.name for r in RECEPTACLES)
    return objects, receptacles


def build_planner(args):
    """The offline planner over the train split, or the LLM planner using it for E."""
    from vilabot_warp.planner.dataset_builder import load_non_tasks, load_split
    from vilabot_warp.planner.offline import OfflinePlanner

    _quiet_model_loading()
    if args.backend == "llm" and not (args.llm_url and args.llm_model):
        raise UserError("--backend llm needs --llm-url and --llm-model")
    if args.llm_timeout <= 0:
        raise UserError(f"--llm-timeout must be positive, got {args.llm_timeout}")
    offline = OfflinePlanner(load_split("train", args.data), non_tasks=load_non_tasks("train", args.data))
    if args.backend == "offline":
        return offline
    from vilabot_warp.planner.llm import LLMConfig, LLMPlanner

    return LLMPlanner(LLMConfig(url=args.llm_url, model=args.llm_model, timeout_s=args.llm_timeout),
                      offline, fallback=args.fallback)


def _quiet_model_loading() -> None:
    """No "Loading weights" bar on stderr: a refusal must stay one line."""
    import os

    os.environ.setdefault("HF_HUB_DISABLE_PROGRESS_BARS", "1")
    try:
        import transformers

        transformers.utils.logging.disable_progress_bar()
    except ImportError:
        pass


def run_plan(args) -> int:
    if not args.query.strip():
        raise UserError("the request is empty: say what to bring or where to put it")
    objects, receptacles = home_from_args(args)
    plan = build_planner(args).plan(args.query, objects, receptacles)
    if args.json:
        print(json.dumps(plan.to_dict(args.query)))
    else:
        print("\n".join(f"{i}. {s}" for i, s in enumerate(plan.steps, start=1)))
    return 0


def run_plan_eval(args) -> int:
    from vilabot_warp.planner.dataset_builder import load_non_tasks, load_split
    from vilabot_warp.planner.evaluate import evaluate, evaluate_non_tasks, summarise

    records = load_split(args.split, args.data)
    if args.limit is not None:
        if args.limit < 1:
            raise UserError(f"--limit must be at least 1, got {args.limit}")
        records = records[: args.limit]
    planner = build_planner(args)
    outcomes = evaluate(planner, records, progress=True)
    summary = {"split": args.split, "backend": args.backend, **summarise(outcomes)}
    non_tasks = load_non_tasks(args.split, args.data)
    if non_tasks:
        summary["non_task_refused"] = evaluate_non_tasks(planner, non_tasks)
    if args.json:
        print(json.dumps(summary, indent=2))
    else:
        print(f"{'type':15s} {'count':>5s} {'exact plan':>10s} {'grounding':>10s} {'refused':>7s}")
        for name, s in list(summary["per_type"].items()) + [("overall", summary["overall"])]:
            print(f"{name:15s} {s['count']:5d} {100 * s['exact_plan']:9.1f}% "
                  f"{100 * s['object_grounding']:9.1f}% {s['refused']:7d}")
        if "non_task_refused" in summary:
            print(f"non-task requests refused: {100 * summary['non_task_refused']:.1f}%")
        print(f"{summary['plans_per_second']:.1f} plans/s, {summary['mean_ms_per_plan']:.1f} ms mean, "
              f"{summary['max_ms_per_plan']:.1f} ms max per plan")
    return 0
