"""Reading the query dataset's files (``data/queries/<split>.jsonl``, ``non_tasks_<split>.jsonl``)."""

from __future__ import annotations

import json
from pathlib import Path

from vilabot_warp.planner.query_templates import SPLITS


def load_split(split: str, root: Path | str | None = None) -> list[dict]:
    """Records of ``split`` from ``root`` (default: the repository's ``data/queries``)."""
    from vilabot_warp.errors import UserError

    if split not in SPLITS:
        raise UserError(f"unknown split {split!r} (expected train or test)")
    root = Path(root) if root is not None else default_dataset_dir()
    path = root / f"{split}.jsonl"
    if not path.exists():
        raise UserError(f"{path} not found: build it with python -m vilabot_warp.planner.dataset_builder --out {root}")
    with open(path, encoding="utf-8") as f:
        return [json.loads(line) for line in f if line.strip()]


def load_non_tasks(split: str, root: Path | str | None = None) -> list[dict]:
    """The non-task requests of ``split`` (empty when the file is missing)."""
    root = Path(root) if root is not None else default_dataset_dir()
    path = root / f"non_tasks_{split}.jsonl"
    if not path.exists():
        return []
    with open(path, encoding="utf-8") as f:
        return [json.loads(line) for line in f if line.strip()]


def default_dataset_dir() -> Path:
    return Path(__file__).resolve().parents[2] / "data" / "queries"
