"""Planner evaluation on a dataset split: exact-plan and object-grounding accuracy per query type.

Each record carries its own home (O, R): the goal, a receptacle it stands on and seeded
distractors, some sharing a tag with the goal. A plan is *exact* when it is the record's plan,
where for an implicit need any fitting object present in the home counts (the record lists the
catalogue's fitting set); *grounded* when its goal object is right, whatever the rest. A refusal
counts as wrong on both.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

from tqdm import tqdm

from vilabot_warp.planner.plan import Plan, PlanRefusal
from vilabot_warp.planner.vocabulary import canonical_name


@dataclass(frozen=True)
class PlanOutcome:
    id: str
    type: str
    exact: bool
    grounded: bool
    steps: tuple[str, ...] | None
    refusal: str | None
    seconds: float


def judge(record: dict, plan: Plan) -> tuple[bool, bool]:
    """(exact, grounded) of ``plan`` for ``record``."""
    fitting = {canonical_name(n) for n in record["objects"]} & {canonical_name(n) for n in record["home"]["objects"]}
    grounded = plan.object in fitting
    target = canonical_name(record["receptacle"]) if record["receptacle"] else None
    exact = grounded and plan.variant == record["variant"] and plan.receptacle == target
    return exact, grounded


def evaluate(planner, records: list[dict], progress: bool = True) -> list[PlanOutcome]:
    """Run ``planner.plan(query, O, R)`` on every record."""
    outcomes = []
    for record in tqdm(records, desc="plan-eval", unit="query", disable=not progress):
        home = record["home"]
        start = time.perf_counter()
        try:
            plan = planner.plan(record["query"], home["objects"], home["receptacles"])
            refusal = None
        except PlanRefusal as refused:
            plan, refusal = None, f"{refused.reason}: {refused}"
        seconds = time.perf_counter() - start
        exact, grounded = judge(record, plan) if plan else (False, False)
        outcomes.append(PlanOutcome(record["id"], record["type"], exact, grounded,
                                    plan.steps if plan else None, refusal, seconds))
    return outcomes


def evaluate_non_tasks(planner, records: list[dict]) -> float:
    """Share of non-task requests the planner refuses as not a task (any home: the whole
    catalogue, so there is always something it could make up)."""
    from vilabot_warp.scene.catalog import OBJECTS, RECEPTACLES

    objects, receptacles = [o.name for o in OBJECTS], [r.name for r in RECEPTACLES]
    refused = 0
    for record in records:
        try:
            planner.plan(record["query"], objects, receptacles)
        except PlanRefusal as refusal:
            refused += refusal.reason == "not_a_task"
    return refused / len(records)


def summarise(outcomes: list[PlanOutcome]) -> dict:
    """Accuracy per query type and overall, and timing."""
    by_type: dict[str, list[PlanOutcome]] = {}
    for o in outcomes:
        by_type.setdefault(o.type, []).append(o)

    def stats(group: list[PlanOutcome]) -> dict:
        n = len(group)
        return {"count": n, "exact_plan": sum(o.exact for o in group) / n,
                "object_grounding": sum(o.grounded for o in group) / n,
                "refused": sum(o.refusal is not None for o in group)}

    total = sum(o.seconds for o in outcomes)
    return {
        "per_type": {t: stats(g) for t, g in by_type.items()},
        "overall": stats(outcomes),
        "plans_per_second": len(outcomes) / total if total > 0 else float("inf"),
        "mean_ms_per_plan": 1000.0 * total / len(outcomes),
        "median_ms_per_plan": 1000.0 * sorted(o.seconds for o in outcomes)[len(outcomes) // 2],
        "max_ms_per_plan": 1000.0 * max(o.seconds for o in outcomes),
    }
