"""A learned low-rank adapter on the frozen MiniLM embeddings (issue 14, round 10).

Nine rounds of hand-written rules for implicit requests ("I have a splitting headache", no object
named) lifted the DEV probe sets they were found from and never the blind ones. The adapter is a
learned piece instead: a map ``q -> normalise(q + (q @ U) @ V.T)`` (``U``, ``V``: (384, rank)) of a
request's embedding, trained (``train_adapter``) so that an implicit train request lands near
the embeddings of the names (and WordNet definitions) of the catalogue things, and of their
dictionary kinds, that serve it, and away from the others and from other dictionary nouns.

Measured on DEV only, and NOT used by the planner (round 10's outcome): alone, the adapted
cosine picks the fitting name more often than the plain one (``train_adapter --report``: 265
against 255 of 308 DEV implicit requests, sets A-G and the DEV split's implicit records), but
wired into ``OfflinePlanner`` (its cosine blended into a name's direct score, weights 0.25-1.0;
or as a re-ranker of the whole home or of the names within 0.05-0.2 of the best) every setting
lost some DEV figure (the nothing-fits refusals of the held-out DEV records, a DEV attribute
probe, fresh C and F needs: "dying of thirst" -> the hot water bottle), and on the blind sets E,
F, G the settings gained one or two (an E need, an E or F nothing-fits refusal) where they lost
an F need or a G refusal (alone, it picks no more fitting names there either: E 29, F 27, G 22
of 32, 32, 24, as the plain cosine). So the planner is unchanged; this module and
``train_adapter`` stay to reproduce the attempt and for the next one.

The file is one ``.npy`` array of shape (2, 384, rank), float32: ``U`` then ``V``.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from vilabot_warp.text.embedding import EMBEDDING_DIM

#: The shipped adapter (``python -m vilabot_warp.planner.train_adapter`` writes it).
ADAPTER_FILE = Path(__file__).resolve().parents[2] / "data" / "planner_adapter" / "adapter.npy"


class AdapterError(ValueError):
    """An adapter file that exists but is not an adapter (wrong shape, type or values)."""


class Adapter:
    """The low-rank map of request embeddings (see the module docstring)."""

    def __init__(self, u: np.ndarray, v: np.ndarray):
        if u.shape != v.shape or u.ndim != 2 or u.shape[0] != EMBEDDING_DIM:
            raise AdapterError(f"adapter factors must both be ({EMBEDDING_DIM}, rank), got {u.shape} and {v.shape}")
        if not (np.isfinite(u).all() and np.isfinite(v).all()):
            raise AdapterError("adapter factors hold non-finite values")
        self.u = np.ascontiguousarray(u, dtype=np.float32)
        self.v = np.ascontiguousarray(v, dtype=np.float32)

    @property
    def rank(self) -> int:
        return self.u.shape[1]

    def __call__(self, vectors: np.ndarray) -> np.ndarray:
        """(N, 384) unit-norm adapted vectors of (N, 384) embeddings."""
        vectors = np.asarray(vectors, dtype=np.float32)
        out = vectors + (vectors @ self.u) @ self.v.T
        return out / np.linalg.norm(out, axis=-1, keepdims=True).clip(1e-12)

    def save(self, path: Path | str) -> Path:
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        np.save(path, np.stack([self.u, self.v]).astype(np.float32))
        return path


def load_adapter(path: Path | str | None = None) -> Adapter | None:
    """The adapter saved at ``path`` (default ``ADAPTER_FILE``); None where there is no file (the
    planner then plans without it, as before round 10); ``AdapterError`` for a file that is no
    adapter."""
    path = Path(path) if path is not None else ADAPTER_FILE
    if not path.exists():
        return None
    try:
        array = np.load(path, allow_pickle=False)
    except (ValueError, OSError) as error:
        raise AdapterError(f"{path} is not a planner adapter (.npy of shape (2, {EMBEDDING_DIM}, rank)): {error}") \
            from error
    if array.ndim != 3 or array.shape[0] != 2 or array.shape[1] != EMBEDDING_DIM or array.dtype.kind != "f":
        raise AdapterError(f"{path} is not a planner adapter: expected a float array of shape "
                           f"(2, {EMBEDDING_DIM}, rank), got {array.dtype} {array.shape}")
    return Adapter(array[0], array[1])
