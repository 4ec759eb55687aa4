"""``vilabot plan`` and ``vilabot plan-eval``.

    vilabot plan "I am feeling hungry, bring me something sweet" --objects cookie,apple,mug --receptacles counter
    vilabot plan "Bring me an apple" --objects apple,candy_bar,remote_control,scissors --receptacles counter,couch
    vilabot plan "Move the knife to the counter" --scene scenes_usd/homes/home_000.usda --json
    vilabot plan "..." --backend llm --llm-url http://127.0.0.1:8080/v1 --llm-model qwen --fallback
    vilabot plan-eval --split test --json
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

from vilabot_warp.errors import UserError
from vilabot_warp.scene.catalog import OBJECT_BY_NAME, OBJECTS, PERSON_CLASS, RECEPTACLE_BY_NAME, RECEPTACLES


def register(subparsers) -> None:
    plan = subparsers.add_parser("plan", help="turn a request into a validated plan of skills")
    plan.add_argument("query", help='the request, e.g. "Bring me an apple"')
    home = plan.add_argument_group("the home (default: every object and receptacle of the catalogue)")
    home.add_argument("--scene", type=Path, help="a USD home; its labelled objects and receptacles are O and R")
    home.add_argument("--objects", help="comma-separated names of the objects present (O), any names: "
                                        "snake_case or free text, e.g. apple,candy_bar,Coffee Mug")
    home.add_argument("--receptacles", help="comma-separated names of the receptacles present (R), any names")
    _backend_args(plan)
    plan.add_argument("--json", action="store_true", help='print {"query": ..., "steps": [...]}')
    plan.set_defaults(func=run_plan)

    ev = subparsers.add_parser("plan-eval", help="exact-plan and grounding accuracy on a dataset split",
                               description="Exact-plan and grounding accuracy per query type. --split test also "
                                           "reports the open-vocabulary test split (homes whose names are not "
                                           "catalogue names) as its own row.")
    ev.add_argument("--split", default="test", choices=("train", "test"))
    ev.add_argument("--limit", type=int, default=None, help="only the first N records")
    _backend_args(ev)
    ev.add_argument("--json", action="store_true", help="print the summary as JSON")
    ev.set_defaults(func=run_plan_eval)


def _backend_args(parser) -> None:
    parser.add_argument("--backend", default="offline", choices=("offline", "llm"),
                        help="offline (default: no model server needed) or llm (an OpenAI-compatible server: "
                             "needs --llm-url and --llm-model)")
    parser.add_argument("--llm-url", help="with --backend llm (required): the OpenAI-compatible server, "
                                          "e.g. http://127.0.0.1:8080/v1")
    parser.add_argument("--llm-model", help="with --backend llm (required): the model name the server expects")
    parser.add_argument("--llm-timeout", type=float, default=30.0, help="seconds per reply (default 30)")
    parser.add_argument("--fallback", action="store_true",
                        help="plan offline when the LLM fails (said on stderr, one line)")
    parser.add_argument("--data", type=Path, default=None, help="dataset folder (default data/queries)")


def _names(text: str, what: str) -> tuple[str, ...]:
    """The names of a comma-separated list, as given (any names; checked by ``vocabulary``)."""
    from vilabot_warp.planner.vocabulary import canonical_names

    names = tuple(n.strip() for n in text.split(","))
    if not any(names):
        raise UserError(f"--{what}s is empty: list the {what}s of the home, e.g. --{what}s "
                        + ("apple,candy_bar,remote_control" if what == "object" else "counter,couch"))
    return canonical_names([n for n in names if n], what)


def home_from_args(args) -> tuple[tuple[str, ...], tuple[str, ...]]:
    """(O, R) from --scene, or --objects/--receptacles, or the whole catalogue."""
    if args.scene is not None:
        if args.objects or args.receptacles:
            raise UserError("give either --scene or --objects/--receptacles, not both")
        from vilabot_warp.scene.usd_loader import load_stage

        objects, receptacles = scene_vocabulary(load_stage(args.scene))
        if not objects:
            raise UserError(f"{args.scene} has no objects to fetch (no labelled thing that is small and rests "
                            "on a surface)")
        return objects, receptacles
    objects = _names(args.objects, "object") if args.objects is not None else tuple(o.name for o in OBJECTS)
    receptacles = _names(args.receptacles, "receptacle") if args.receptacles is not None \
        else tuple(r.name for r in RECEPTACLES)
    from vilabot_warp.planner.vocabulary import home_vocabulary

    vocabulary = home_vocabulary(objects, receptacles)
    return vocabulary.objects, vocabulary.receptacles


def scene_vocabulary(geometry) -> tuple[tuple[str, ...], tuple[str, ...]]:
    """(O, R) of a loaded home, in the home's own words: each instance that is an object or a
    receptacle (a catalogue class, or a role the loader gave it) under the label the home gave
    it (``attributes["label"]`` where the loader mapped it to a catalogue class)."""
    from vilabot_warp.planner.vocabulary import canonical_name

    objects, receptacles = [], []
    for inst in geometry.instances:
        role = inst.attributes.get("role") or ("object" if inst.class_name in OBJECT_BY_NAME else "receptacle"
                                               if inst.class_name in RECEPTACLE_BY_NAME else None)
        name = canonical_name(str(inst.attributes.get("label") or inst.class_name))
        if not name or inst.class_name == PERSON_CLASS:
            continue
        if role == "object" and name not in objects:
            objects.append(name)
        elif role == "receptacle" and name not in receptacles:
            receptacles.append(name)
    return tuple(objects), tuple(receptacles)


def check_backend_args(args) -> None:
    """Bad backend flags are one line, before anything loads."""
    if args.backend == "llm":
        missing = [flag for flag, value in (("--llm-url", args.llm_url), ("--llm-model", args.llm_model))
                   if not value]
        if missing:
            raise UserError(f"--backend llm needs {' and '.join(missing)} (the OpenAI-compatible server's URL "
                            "and the model name it expects)")
        from vilabot_warp.planner.llm import completions_url

        completions_url(args.llm_url)
    if args.llm_timeout <= 0:
        raise UserError(f"--llm-timeout must be positive, got {args.llm_timeout}")


def build_planner(args, notify=None):
    """The offline planner over the train split, or the LLM planner using it for E. A dead LLM
    server is a one-line error before the run, or, with --fallback, the offline planner with
    one line on stderr saying so."""
    from vilabot_warp.planner.dataset_builder import load_non_tasks, load_split
    from vilabot_warp.planner.offline import OfflinePlanner

    check_backend_args(args)
    llm_config = None
    if args.backend == "llm":
        from vilabot_warp.planner.llm import LLMConfig, check_endpoint

        llm_config = LLMConfig(url=args.llm_url, model=args.llm_model, timeout_s=args.llm_timeout)
        try:
            check_endpoint(llm_config)
        except UserError as error:
            if not args.fallback:
                raise
            _note(args, f"{error}; planning offline instead (--fallback)")
            llm_config = None
    offline = OfflinePlanner(load_split("train", args.data), non_tasks=load_non_tasks("train", args.data))
    if llm_config is None:
        return offline
    from vilabot_warp.planner.llm import LLMPlanner

    return LLMPlanner(llm_config, offline, fallback=args.fallback, notify=notify)


def _note(args, message: str) -> None:
    print(f"vilabot {args.command}: note: {message}", file=sys.stderr)


def run_plan(args) -> int:
    from vilabot_warp.planner.language import check_request
    from vilabot_warp.planner.plan import PlanRefusal

    try:
        check_request(args.query)
    except PlanRefusal as refusal:
        raise UserError(str(refusal)) from None
    check_backend_args(args)
    objects, receptacles = home_from_args(args)
    plan = build_planner(args, notify=lambda message: _note(args, message)).plan(args.query, objects, receptacles)
    if args.json:
        print(json.dumps(plan.to_dict(args.query)))
    else:
        print("\n".join(f"{i}. {s}" for i, s in enumerate(plan.steps, start=1)))
    return 0


def run_plan_eval(args) -> int:
    from vilabot_warp.planner.dataset_builder import load_non_tasks, load_split
    from vilabot_warp.planner.evaluate import evaluate, evaluate_non_tasks, summarise
    from vilabot_warp.planner.open_vocab_dataset import load_open_split

    check_backend_args(args)
    if args.limit is not None and args.limit < 1:
        raise UserError(f"--limit must be at least 1, got {args.limit}")
    records = load_split(args.split, args.data)[: args.limit]
    open_records = load_open_split(args.split, args.data)[: args.limit]
    fallbacks = []
    planner = build_planner(args, notify=fallbacks.append)
    progress = sys.stderr.isatty()  # a bar for a person watching, nothing in a log
    outcomes = evaluate(planner, records, progress=progress)
    from vilabot_warp.planner.llm import LLMPlanner

    backend = "llm" if isinstance(planner, LLMPlanner) else "offline"
    summary = {"split": args.split, "backend": backend, **summarise(outcomes)}
    if open_records:
        open_summary = summarise(evaluate(planner, open_records, progress=progress))
        summary["open_vocab"] = {"per_type": open_summary["per_type"], "overall": open_summary["overall"],
                                 "mean_ms_per_plan": open_summary["mean_ms_per_plan"]}
    non_tasks = load_non_tasks(args.split, args.data)
    if non_tasks:
        summary["non_task_refused"] = evaluate_non_tasks(planner, non_tasks)
    if fallbacks:
        _note(args, f"the language model gave no valid plan for {len(fallbacks)} requests; those were planned "
                    "offline (--fallback)")
    if args.json:
        print(json.dumps(summary, indent=2))
    else:
        _print_summary(summary)
    return 0


def _print_summary(summary: dict) -> None:
    print(f"{'type':15s} {'count':>5s} {'exact plan':>10s} {'grounding':>10s} {'refused':>7s}")
    rows = list(summary["per_type"].items()) + [("overall", summary["overall"])]
    if "open_vocab" in summary:
        rows.append(("open vocabulary", summary["open_vocab"]["overall"]))
    for name, s in rows:
        print(f"{name:15s} {s['count']:5d} {100 * s['exact_plan']:9.1f}% "
              f"{100 * s['object_grounding']:9.1f}% {s['refused']:7d}")
    if "non_task_refused" in summary:
        print(f"non-task requests refused: {100 * summary['non_task_refused']:.1f}%")
    print(f"{summary['plans_per_second']:.1f} plans/s, {summary['mean_ms_per_plan']:.1f} ms mean, "
          f"{summary['max_ms_per_plan']:.1f} ms max per plan")
