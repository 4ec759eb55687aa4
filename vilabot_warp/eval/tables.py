"""The paper's Table I from composed episodes: per task and segmentation, each column's success rate
with its 95% interval, and the paper's figure beside ours.

Columns: FindPer, FindObj, PickObj, FindTar, Overall (the whole plan), Partial. Our Partial is the
mean over the episodes of the fraction of the five columns an episode passed. (The paper defines
partial SR as "the average across all skills"; its own V1.1 row, 57.20, is not the mean of its five
columns, 48.38, so its exact definition cannot be recovered from the table.) Intervals: Wilson score
intervals for the rates, a normal interval of the mean for Partial.
"""

from __future__ import annotations

import csv
import json
import math
from pathlib import Path

COLUMNS = ("FindPer", "FindObj", "PickObj", "FindTar", "Overall", "Partial")
#: The paper's Table I, in %: (seg, task) -> the six columns.
PAPER = {
    ("gt", "V1.1"): (78.67, 49.77, 44.40, 37.39, 31.66, 57.20),
    ("gt", "V1.2"): (78.67, 44.22, 40.12, 33.66, 23.08, 43.95),
    ("gt", "V2.1"): (78.67, 49.77, 44.40, 33.75, 28.84, 47.08),
    ("gt", "V2.2"): (78.67, 44.22, 40.12, 30.66, 26.02, 43.93),
    ("pred", "V1.1"): (70.52, 19.75, 9.10, 6.91, 3.58, 21.97),
    ("pred", "V1.2"): (70.52, 15.83, 8.73, 6.82, 3.33, 21.04),
    ("pred", "V2.1"): (70.52, 19.75, 9.10, 7.18, 6.36, 22.58),
    ("pred", "V2.2"): (70.52, 15.83, 8.73, 6.67, 5.88, 21.52),
}
Z95 = 1.959964


def wilson(k: int, n: int) -> tuple[float, float]:
    """95% Wilson score interval of k successes in n trials, as fractions."""
    if n == 0:
        return (float("nan"), float("nan"))
    p = k / n
    d = 1 + Z95 ** 2 / n
    c = (p + Z95 ** 2 / (2 * n)) / d
    h = Z95 * math.sqrt(p * (1 - p) / n + Z95 ** 2 / (4 * n * n)) / d
    return (max(0.0, c - h), min(1.0, c + h))


def summarise(records: list[dict]) -> list[dict]:
    """One row per (seg, task): n, and per column the rate, its interval (in %) and the paper's."""
    groups: dict[tuple, list[dict]] = {}
    for r in records:
        groups.setdefault((r["seg"], r["task"]), []).append(r)
    rows = []
    for (seg, task), rs in sorted(groups.items()):
        n = len(rs)
        row = {"seg": seg, "task": task, "episodes": n, "skills": sorted({r.get("skills", "") for r in rs})}
        paper = PAPER.get((seg, task))
        for k, col in enumerate(COLUMNS[:-1]):
            hits = sum(bool(r["success"][col]) for r in rs)
            lo, hi = wilson(hits, n)
            row[col] = {"rate": round(100 * hits / n, 2), "ci95": [round(100 * lo, 2), round(100 * hi, 2)],
                        "paper": paper[k] if paper else None}
        partial = [sum(bool(r["success"][c]) for c in COLUMNS[:-1]) / 5 for r in rs]
        mean = sum(partial) / n
        sd = math.sqrt(sum((x - mean) ** 2 for x in partial) / (n - 1)) if n > 1 else 0.0
        half = Z95 * sd / math.sqrt(n)
        row["Partial"] = {"rate": round(100 * mean, 2), "ci95": [round(100 * max(0, mean - half), 2),
                                                              round(100 * min(1, mean + half), 2)],
                          "paper": paper[5] if paper else None}
        rows.append(row)
    return rows


def write_tables(rows: list[dict], out_dir: Path) -> None:
    """``table.md``, ``table.csv`` and ``table.json`` in ``out_dir``."""
    (out_dir / "table.json").write_text(json.dumps(rows, indent=2) + "\n")
    with (out_dir / "table.csv").open("w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["seg", "task", "episodes", "skills"] +
                   [f"{c}{s}" for c in COLUMNS for s in ("", "_lo", "_hi", "_paper")])
        for r in rows:
            cells = []
            for c in COLUMNS:
                cells += [r[c]["rate"], *r[c]["ci95"], r[c]["paper"]]
            w.writerow([r["seg"], r["task"], r["episodes"], ";".join(r["skills"])] + cells)
    lines = ["| seg | task | episodes | " + " | ".join(COLUMNS) + " |",
             "|---|---|---|" + "---|" * len(COLUMNS)]
    for r in rows:
        cells = []
        for c in COLUMNS:
            v = r[c]
            paper = "" if v["paper"] is None else f" (paper {v['paper']:.2f})"
            cells.append(f"{v['rate']:.1f} [{v['ci95'][0]:.1f}, {v['ci95'][1]:.1f}]{paper}")
        lines.append(f"| {r['seg']} | {r['task']} | {r['episodes']} | " + " | ".join(cells) + " |")
    lines += ["", "Rates in %, with 95% intervals in brackets and the paper's Table I figure beside. "
              "Skills: " + "; ".join(f"{r['seg']} {r['task']}: {', '.join(r['skills'])}" for r in rows)]
    (out_dir / "table.md").write_text("\n".join(lines) + "\n")
