"""The composed run's results: ``episodes.jsonl`` appended line by line, read back on resume, and
put in canonical order when the run ends.

Each finished episode is one line written with a single ``write`` on a file opened for appending,
then flushed and fsynced, so a run killed at any moment (``kill -9``) keeps every line it wrote. A
kill in the middle of a write can leave a last line without its newline: the reader drops it (that
episode simply runs again) and the next append starts on a fresh line. At the end of a run the
file is rewritten (to a temporary file, then renamed over it) sorted by (task, seg, scene,
episode), so two runs of one command give the same bytes whatever the worker count or the order
episodes finished in.
"""

from __future__ import annotations

import json
import os
from pathlib import Path

#: The fields of a line, in the order they are written.
FIELDS = ("task", "seg", "scene", "episode", "skills", "query", "query_type", "request_id", "plan", "plan_ok",
          "person_walks", "steps", "collisions", "stage_steps", "ended", "success")


def record_key(record: dict) -> tuple:
    return (record["task"], record["seg"], record["scene"], int(record["episode"]))


def encode(record: dict) -> str:
    """One line: the fields in a fixed order, keys sorted inside nested objects."""
    ordered = {k: record[k] for k in FIELDS if k in record}
    return json.dumps(ordered, sort_keys=False, separators=(", ", ": ")) + "\n"


def read_records(path: Path) -> list[dict]:
    """The complete lines of ``path`` (none if it does not exist); a torn last line is dropped."""
    if not path.is_file():
        return []
    data = path.read_bytes()
    lines = data.split(b"\n")
    complete = lines[:-1]  # the piece after the last newline is empty, or a torn write
    out = []
    for line in complete:
        if line.strip():
            try:
                out.append(json.loads(line))
            except ValueError:
                continue  # a line torn and then followed by another write: run that episode again
    return out


def repair_tail(path: Path) -> None:
    """Cut a torn last line (no newline) so that the next append starts a line of its own."""
    if not path.is_file():
        return
    data = path.read_bytes()
    if data and not data.endswith(b"\n"):
        with path.open("r+b") as f:
            f.truncate(data.rfind(b"\n") + 1)


class RecordWriter:
    """Appends one episode a line to ``path``, durable before ``append`` returns."""

    def __init__(self, path: Path):
        repair_tail(path)
        self.fd = os.open(path, os.O_WRONLY | os.O_APPEND | os.O_CREAT, 0o644)

    def append(self, record: dict) -> None:
        os.write(self.fd, encode(record).encode())
        os.fsync(self.fd)

    def close(self) -> None:
        os.close(self.fd)


def canonicalise(path: Path) -> list[dict]:
    """Rewrite ``path`` sorted by ``record_key``, one line per episode (the first kept); the records."""
    seen, records = set(), []
    for r in read_records(path):
        if record_key(r) not in seen:
            seen.add(record_key(r))
            records.append(r)
    records.sort(key=record_key)
    tmp = path.with_suffix(".jsonl.tmp")
    tmp.write_text("".join(encode(r) for r in records))
    os.replace(tmp, path)
    return records
