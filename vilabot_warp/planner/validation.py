"""Held-out validation carved from the TRAIN split: how the offline planner's settings are chosen
without looking at the test split.

    python -m vilabot_warp.planner.validation            # the figures at the default settings
    python -m vilabot_warp.planner.validation --grid     # the weight/threshold grid behind them
    python -m vilabot_warp.planner.validation --open-grid  # the open-vocabulary settings, on DEV
    python -m vilabot_warp.planner.validation --dev      # every DEV figure (with the fresh probes)
    python -m vilabot_warp.planner.validation --fresh    # the fresh DEV probes, one line each

Each train record is planned as if E lacked the phrasing it was made from, like a test query:

- implicit records: leave-one-wording-and-template-out (every train example with the same need
  wording or the same template is hidden, and the wording itself), as a test query is new in
  both its need wording and the words around it ("Robot, ...", "..., if you don't mind");
- explicit records (every 3rd): leave-one-template-out (every example of its template hidden);
- non-task train requests: leave-one-out (the request hidden from the non-task examples).

Only train data is read (``validation_records`` takes the train split and the train non-tasks);
the test split stays untouched until the final figure.

The open-vocabulary settings (how a listed name that is no catalogue thing takes its score)
are chosen on the DEV open-vocabulary split's implicit records (``open_validation``): each is
planned with its train need wording hidden from E (as a test wording is new), and again in its
home without the things that fit, where it must be refused.
"""

from __future__ import annotations

import argparse
import dataclasses
import itertools
import json
import time

import numpy as np

from vilabot_warp.planner.evaluate import judge
from vilabot_warp.planner.offline import OfflineConfig, OfflinePlanner
from vilabot_warp.planner.plan import PlanRefusal

#: Every how-many-th explicit train record is validated (all implicit ones are).
EXPLICIT_STRIDE = 3


@dataclasses.dataclass(frozen=True)
class ValidationItem:
    """One held-out plan: the record (a train record, or a non-task ``{"query": ...}``) and
    the texts hidden from E while it is planned."""

    record: dict
    hidden: frozenset
    non_task: bool = False


def validation_records(train: list[dict], train_non_tasks: list[dict]) -> list[ValidationItem]:
    """The held-out items of the train split (see the module docstring)."""
    items = []
    explicit_index = 0
    for r in train:
        if r["type"] == "implicit":
            items.append(ValidationItem(r, frozenset({r["need_phrase"], r["template"]})))
        else:
            if explicit_index % EXPLICIT_STRIDE == 0:
                items.append(ValidationItem(r, frozenset({r["template"]})))
            explicit_index += 1
    items += [ValidationItem(n, frozenset({n["query"]}), non_task=True) for n in train_non_tasks]
    return items


def validate(planner: OfflinePlanner, items: list[ValidationItem]) -> dict:
    """Exact-plan share per query type, non-task refusal share, and ms per plan."""
    from vilabot_warp.scene.catalog import OBJECTS, RECEPTACLES

    everything = ([o.name for o in OBJECTS], [r.name for r in RECEPTACLES])
    exact: dict[str, list[bool]] = {}
    refused_chat, seconds = [], 0.0
    for item in items:
        r = item.record
        home = everything if item.non_task else (r["home"]["objects"], r["home"]["receptacles"])
        start = time.perf_counter()
        try:
            plan = planner.plan_held_out(r["query"], *home, item.hidden)
            reason = None
        except PlanRefusal as refusal:
            plan, reason = None, refusal.reason
        seconds += time.perf_counter() - start
        if item.non_task:
            refused_chat.append(reason == "not_a_task")
        else:
            exact.setdefault(r["type"], []).append(plan is not None and judge(r, plan)[0])
    per_type = {t: float(np.mean(v)) for t, v in exact.items()}
    return {"exact_plan": per_type, "counts": {t: len(v) for t, v in exact.items()},
            "non_task_refused": float(np.mean(refused_chat)) if refused_chat else None,
            "non_task_count": len(refused_chat), "ms_per_plan": 1000.0 * seconds / max(1, len(items))}


def memoise_embeddings(planner: OfflinePlanner) -> OfflinePlanner:
    """The planner with query embeddings memoised (a grid plans the same texts many times)."""
    memo: dict[str, np.ndarray] = {}
    plain = planner.embed

    def embed(texts: list[str]) -> np.ndarray:
        missing = [t for t in dict.fromkeys(texts) if t not in memo]
        if missing:
            memo.update(zip(missing, plain(missing)))
        return np.stack([memo[t] for t in texts])

    planner.embed = embed
    return planner


def with_config(planner: OfflinePlanner, **changes) -> OfflinePlanner:
    """The same planner (same embedded E) with some settings changed."""
    planner.config = dataclasses.replace(planner.config, **changes)
    return planner


#: The settings the grid tries (the defaults of ``OfflineConfig`` were picked from it).
GRID: dict[str, tuple[float, ...]] = {
    "use_weight": (0.0, 0.5, 1.0, 1.5, 2.0),
    "description_weight": (0.0, 0.5, 1.0),
    "need_chat_margin": (0.0, 0.05, 0.1),
}


def grid_search(planner: OfflinePlanner, items: list[ValidationItem], grid=GRID) -> list[dict]:
    """Validation figures for every combination of ``grid``; the planner is left at its
    starting settings."""
    start_config = planner.config
    memoise_embeddings(planner)
    rows = []
    keys = list(grid)
    try:
        for values in itertools.product(*(grid[k] for k in keys)):
            with_config(planner, **dict(zip(keys, values)))
            rows.append({**dict(zip(keys, values)), **validate(planner, items)})
    finally:
        planner.config = start_config
    return rows


def best_setting(rows: list[dict]) -> dict:
    """The grid row chosen: the best implicit exact plan (the one target the other settings do
    not move), then the most non-tasks refused, then the smaller weights."""
    return max(rows, key=lambda r: (round(r["exact_plan"]["implicit"], 6), round(r["non_task_refused"] or 0.0, 6),
                                    -sum(r.get(k, 0.0) for k in GRID)))


#: The open-vocabulary settings tried on DEV (``OfflineConfig``'s defaults were picked from it).
OPEN_GRID: dict[str, tuple[float, ...]] = {
    "num_anchors": (3, 10), "anchor_similarity": (0.3, 0.4), "anchor_penalty": (0.5, 1.0),
    "direct_weight": (1.0, 2.0, 3.0), "open_absent_margin": (0.2, 0.3),
}


def open_validation(planner: OfflinePlanner, dev: list[dict]) -> dict:
    """Held-out exact plan on DEV's implicit open-vocabulary records, and the share refused in
    the same homes without the things that fit."""
    from vilabot_warp.planner.dataset_builder import NEEDS, train_wordings
    from vilabot_warp.planner.vocabulary import canonical_name

    wordings = sorted({w for n in NEEDS for w in train_wordings(n)}, key=len, reverse=True)
    exact, refused = [], []
    for r in (r for r in dev if r["type"] == "implicit"):
        hidden = frozenset(w for w in wordings if w.lower() in r["query"].lower())
        fitting = {canonical_name(n) for n in r["objects"]}
        without = [n for n in r["home"]["objects"] if canonical_name(n) not in fitting]
        for objects, outcomes in ((r["home"]["objects"], exact), (without, refused)):
            try:
                plan = planner.plan_held_out(r["query"], objects, r["home"]["receptacles"], hidden)
            except PlanRefusal:
                plan = None
            outcomes.append(plan is not None and judge(r, plan)[0] if outcomes is exact else plan is None)
    return {"exact_plan": float(np.mean(exact)), "nothing_fits_refused": float(np.mean(refused)), "count": len(exact)}


def dev_probes(seed: int = 14) -> dict[str, list[tuple[str, list[str], list[str], frozenset, list[str]]]]:
    """Requests made from the DEV vocabulary, beyond its 120 records, each in a home of one
    thing that fits and five (seeded) that do not: (query, objects, receptacles, texts hidden
    from E, names that fit).

    - ``attribute``: every colour and trait of every DEV thing ("Get me something sour.");
    - ``purpose``: every DEV purpose ("Bring me something I can use to slice the loaf.");
    - ``need``: every need of every DEV thing, in one of its train wordings hidden from E;
    - ``nothing_fits``: the taste/temperature and purpose requests in homes of six things that
      do not fit (they must be refused).
    """
    from vilabot_warp.planner.dataset_builder import NEEDS, train_wordings
    from vilabot_warp.planner.open_vocab_vocabulary import DEV_RECEPTACLES, DEV_THINGS

    rng = np.random.default_rng(seed)
    probes: dict[str, list] = {"attribute": [], "purpose": [], "need": [], "nothing_fits": []}

    def home(fits):
        others = [t.name for t in DEV_THINGS if not fits(t)]
        chosen = [others[i] for i in rng.permutation(len(others))[:6]]
        recs = [DEV_RECEPTACLES[i] for i in rng.permutation(len(DEV_RECEPTACLES))[:4]]
        return chosen, recs

    for thing in DEV_THINGS:
        for value in ((thing.colour,) if thing.colour else ()) + thing.traits:
            def fits(t, v=value):
                return v == t.colour or v in t.traits
            others, recs = home(fits)
            good = [t.name for t in DEV_THINGS if fits(t)]
            probes["attribute"].append((f"Get me something {value}.", [thing.name] + others[:5], recs, frozenset(), good))
            if value != thing.colour:
                # Not for a colour: a home's made things may be any colour, and the vocabulary
                # gives few of them one, so "nothing fits" is unknown there.
                probes["nothing_fits"].append((f"Get me something {value}.", others, recs, frozenset(), []))
        if thing.purpose:
            def fits(t, p=thing.purpose):
                return t.purpose == p
            others, recs = home(fits)
            query = f"Bring me something I can use to {thing.purpose}."
            probes["purpose"].append((query, [thing.name] + others[:5], recs, frozenset(), [thing.name]))
            probes["nothing_fits"].append((query, others, recs, frozenset(), []))
        for need in thing.needs:
            spec = next(n for n in NEEDS if n.name == need)
            wordings = train_wordings(spec)
            wording = wordings[int(rng.integers(len(wordings)))]
            def fits(t, n=need):
                return n in t.needs
            others, recs = home(fits)
            good = [t.name for t in DEV_THINGS if fits(t)]
            probes["need"].append((f"{wording}, please.", [thing.name] + others[:5], recs, frozenset({wording}), good))
    return probes


def dev_figures(planner: OfflinePlanner, dev: list[dict]) -> dict:
    """Every DEV figure the open-vocabulary rules are judged by: the plain DEV split per type,
    its held-out implicit records and their nothing-fits variants (``open_validation``), and the
    ``dev_probes``: the share planned with a thing that fits (the refusals for nothing_fits)."""
    from vilabot_warp.planner.vocabulary import canonical_name

    plain: dict[str, list[bool]] = {}
    for r in dev:
        try:
            plan = planner.plan(r["query"], r["home"]["objects"], r["home"]["receptacles"])
        except PlanRefusal:
            plan = None
        plain.setdefault(r["type"], []).append(plan is not None and judge(r, plan)[0])
    out = {"plain": {t: round(float(np.mean(v)), 3) for t, v in plain.items()},
           "plain_overall": round(float(np.mean([x for v in plain.values() for x in v])), 3),
           **{f"held_out_{k}": round(v, 3) for k, v in open_validation(planner, dev).items() if k != "count"}}
    for kind, items in dev_probes().items():
        right = []
        for query, objects, receptacles, hidden, good in items:
            try:
                plan = planner.plan_held_out(query, objects, receptacles, hidden)
            except PlanRefusal:
                plan = None
            right.append(plan is None if kind == "nothing_fits"
                         else plan is not None and plan.object in {canonical_name(g) for g in good})
        out[f"probe_{kind}"] = f"{sum(right)}/{len(right)}"
    for which in FRESH_SETS:
        for kind, right in _count_by_kind(fresh_probe_results(planner, which)).items():
            out[f"fresh_{which}_{kind}"] = f"{sum(right)}/{len(right)}"
    return out


#: The fresh sets ``--fresh`` and ``dev_figures`` run; set I (round 11) is held out and run by
#: name only (``--fresh --sets i``), once before a round's changes and once after.
FRESH_SETS = ("a", "b", "c", "d", "e", "f", "g", "h")


def fresh_probe_results(planner: OfflinePlanner, which: str = "a") -> list[dict]:
    """Each of the fresh probes (``fresh_probes.FRESH_PROBES``, or with ``which`` "b", "c" or
    "d" ... "i" ``FRESH_PROBES_B``, ``_C`` ... ``_I``) planned with all of E (their wordings are in no split): its kind,
    request, home, what the planner did (the object, or the refusal) and whether that is right
    (an object that fits; a refusal for nothing_fits)."""
    from vilabot_warp.planner.fresh_probes import (
        FRESH_PROBES,
        FRESH_PROBES_B,
        FRESH_PROBES_C,
        FRESH_PROBES_D,
        FRESH_PROBES_E,
        FRESH_PROBES_F,
        FRESH_PROBES_G,
        FRESH_PROBES_H,
        FRESH_PROBES_I,
        RECEPTACLES,
    )
    from vilabot_warp.planner.vocabulary import canonical_name

    out = []
    for kind, query, objects, good in {"a": FRESH_PROBES, "b": FRESH_PROBES_B, "c": FRESH_PROBES_C,
                                       "d": FRESH_PROBES_D, "e": FRESH_PROBES_E,
                                       "f": FRESH_PROBES_F, "g": FRESH_PROBES_G,
                                       "h": FRESH_PROBES_H, "i": FRESH_PROBES_I}[which]:
        try:
            plan = planner.plan(query, list(objects), list(RECEPTACLES))
            did = plan.object
        except PlanRefusal as refusal:
            plan, did = None, f"refused ({refusal.reason})"
        right = plan is None if kind == "nothing_fits" else (
            plan is not None and plan.object in {canonical_name(g) for g in good})
        out.append({"kind": kind, "query": query, "objects": list(objects), "did": did, "right": right})
    return out


def _count_by_kind(results: list[dict]) -> dict[str, list[bool]]:
    counts: dict[str, list[bool]] = {}
    for r in results:
        counts.setdefault(r["kind"], []).append(r["right"])
    return counts


def open_grid_search(planner: OfflinePlanner, dev: list[dict], grid=OPEN_GRID) -> list[dict]:
    start_config = planner.config
    memoise_embeddings(planner)
    rows = []
    try:
        for values in itertools.product(*grid.values()):
            with_config(planner, **dict(zip(grid, values)))
            planner._homes.clear()  # the anchors depend on the settings
            rows.append({**dict(zip(grid, values)), **open_validation(planner, dev)})
    finally:
        planner.config = start_config
        planner._homes.clear()
    return rows


def main(argv: list[str] | None = None) -> int:
    from vilabot_warp.planner.dataset_builder import load_non_tasks, load_split

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--grid", action="store_true", help="try the settings grid, one JSON line each")
    parser.add_argument("--open-grid", action="store_true", help="the open-vocabulary grid on DEV, one JSON line each")
    parser.add_argument("--dev", action="store_true", help="every DEV figure at the default settings (dev_figures)")
    parser.add_argument("--fresh", action="store_true", help="the fresh DEV probes (fresh_probes), one JSON line each")
    parser.add_argument("--sets", default=",".join(FRESH_SETS),
                        help="with --fresh, which sets (default a-h; set i is held out, run it by name)")
    args = parser.parse_args(argv)
    sets = [w.strip().lower() for w in args.sets.split(",") if w.strip()]
    unknown = sorted(set(sets) - {*FRESH_SETS, "i"})
    if args.fresh and (unknown or not sets):
        parser.error(f"--sets: no fresh set {', '.join(unknown) or '(none named)'}; the sets are a-i")
    train, non_tasks = load_split("train"), load_non_tasks("train")
    planner = OfflinePlanner(train, OfflineConfig(), non_tasks=non_tasks)
    items = validation_records(train, non_tasks)
    if args.fresh:
        for which in sets:
            for row in fresh_probe_results(planner, which):
                print(json.dumps({"set": which, **row}))
    elif args.dev:
        from vilabot_warp.planner.open_vocab_dataset import load_open_split

        print(json.dumps(dev_figures(planner, load_open_split("dev"))))
    elif args.open_grid:
        from vilabot_warp.planner.open_vocab_dataset import load_open_split

        for row in open_grid_search(planner, load_open_split("dev")):
            print(json.dumps(row))
    elif args.grid:
        rows = grid_search(planner, items)
        for row in rows:
            print(json.dumps(row))
        print(json.dumps({"best": {k: best_setting(rows)[k] for k in GRID}}))
    else:
        print(json.dumps(validate(planner, items), indent=2))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
