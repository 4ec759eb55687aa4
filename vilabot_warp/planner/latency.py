"""Planning latency after load with a large home vocabulary.

    python -m vilabot_warp.planner.latency [--names 100] [--queries 120]

One home lists ``--names`` object names: the catalogue's 58 objects, then the names of the
open-vocabulary DEV vocabulary, then numbered extra names ("thing_7") until there are enough, and
every catalogue receptacle beside the dev ones. The planner loads (not timed), then plans the
requests of the dev open-vocabulary split and as many train requests (all four query types) in
that home; each plan is timed, the first one too (it embeds the home's names). Prints one JSON
object: mean, median, p90 and max ms a plan, the first plan's, and the mean of the others.
"""

from __future__ import annotations

import argparse
import json
import time

import numpy as np


def big_home(num_names: int) -> tuple[list[str], list[str]]:
    from vilabot_warp.planner.open_vocab_vocabulary import DEV_RECEPTACLES, DEV_THINGS
    from vilabot_warp.scene.catalog import OBJECTS, RECEPTACLES

    names = [o.name for o in OBJECTS] + [t.name for t in DEV_THINGS]
    names += [f"thing_{k}" for k in range(max(0, num_names - len(names)))]
    return names[:num_names], [r.name for r in RECEPTACLES] + list(DEV_RECEPTACLES)


def main(argv: list[str] | None = None) -> int:
    from vilabot_warp.planner.dataset_builder import load_non_tasks, load_split
    from vilabot_warp.planner.offline import OfflinePlanner
    from vilabot_warp.planner.open_vocab_dataset import load_open_split
    from vilabot_warp.planner.plan import PlanRefusal

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--names", type=int, default=100)
    parser.add_argument("--queries", type=int, default=120)
    args = parser.parse_args(argv)
    train = load_split("train")
    planner = OfflinePlanner(train, non_tasks=load_non_tasks("train"))
    objects, receptacles = big_home(args.names)
    queries = [r["query"] for r in load_open_split("dev")][: args.queries // 2]
    queries += [r["query"] for r in train[:: max(1, len(train) // (args.queries - len(queries)))]]
    queries = queries[: args.queries]
    seconds = []
    for query in queries:
        start = time.perf_counter()
        try:
            planner.plan(query, objects, receptacles)
        except PlanRefusal:
            pass
        seconds.append(time.perf_counter() - start)
    ms = 1000.0 * np.array(seconds)
    print(json.dumps({"names": len(objects), "receptacles": len(receptacles), "plans": len(ms),
                      "first_ms": round(float(ms[0]), 1), "mean_ms": round(float(ms.mean()), 1),
                      # The first plan in a home also embeds its names (and their definitions).
                      "mean_after_first_ms": round(float(ms[1:].mean()), 1) if len(ms) > 1 else None,
                      "median_ms": round(float(np.median(ms)), 1), "p90_ms": round(float(np.percentile(ms, 90)), 1),
                      "max_ms": round(float(ms.max()), 1)}))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
