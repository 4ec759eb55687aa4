"""Train the low-rank adapter (``adapter``, round 10 of issue 14; the planner does not use it)
from the train split, the catalogue and the shipped WordNet data only; never a DEV or test file
(``--report`` then reads DEV, never test, to measure it).

    python -m vilabot_warp.planner.train_adapter [--out data/planner_adapter/adapter.npy] [--report]

Pairs (request embedding -> the names that serve it):

- every implicit train request (``data/queries/train.jsonl``, type implicit, as the planner embeds
  it: delexicalised) -> the catalogue objects that fit its need (the record's ``objects``);
- every functional description of a catalogue object (``object_uses``: "cut or slice food") ->
  that object;
- ``--wordnet-pairs`` requests built from a dictionary noun's definition ("I need a device for
  cutting cans open") -> that noun (one of the negatives below).

Each catalogue object is a target twice: by its name's embedding (what the planner compares a
listed name by) and by its WordNet definition's (``glosses.description``, else its uses); so are
up to ``--kinds-per-thing`` of its dictionary kinds (``catalogue_kinds``: a bath towel is a
towel), positives wherever the object is. The negatives are the other targets and
``--negatives`` dictionary nouns (artifacts and foods, first senses, seeded sample; none nearly
a catalogue name), so the map does not pull every request towards catalogue-like names. Loss:
softmax cross-entropy over all targets, the positives' probabilities summed, at temperature
``--temperature``; full batch, Adam, fixed steps, ``torch.manual_seed(seed)`` and one thread:
the same command writes the same file (about 70 s on 2 busy cores with the embeddings cached).
Prints one JSON line (pairs, targets, loss before/after, seconds); with ``--report`` a second
one (``direct_top1``).
"""

from __future__ import annotations

import argparse
import gzip
import json
import time

import numpy as np

from vilabot_warp.planner.adapter import ADAPTER_FILE, Adapter


def training_pairs(train: list[dict], planner) -> tuple[np.ndarray, list[tuple[str, ...]]]:
    """(query vectors (N, 384), the catalogue names serving each) from the train split and the
    catalogue's uses."""
    from vilabot_warp.planner.object_uses import use_phrases

    vectors, positives = [], []
    for ex, vector in zip(planner.examples, planner.example_vectors):
        if ex["type"] == "implicit" and ex.get("objects"):
            vectors.append(vector)
            positives.append(tuple(ex["objects"]))
    uses = use_phrases()
    for (name, _), vector in zip(uses, planner.use_vectors):
        vectors.append(vector)
        positives.append((name,))
    return np.stack(vectors), positives


def negative_nouns(count: int, seed: int, catalogue_vectors: np.ndarray, embed) -> list[str]:
    """``count`` dictionary nouns (artifacts and foods, first senses, one or two words), seeded,
    none whose name is nearly a catalogue name (cosine >= 0.8: a false negative)."""
    from vilabot_warp.planner.glosses import GLOSS_FILE

    rows = []
    with gzip.open(GLOSS_FILE, "rt", encoding="utf-8") as f:
        for line in f:
            lemma, _, _, first, kind, _ = line.rstrip("\n").split("\t")
            if first == "1" and kind in ("artifact", "food") and lemma.replace(" ", "").isalpha() \
                    and len(lemma.split()) <= 2:
                rows.append(lemma)
    rng = np.random.default_rng(seed)
    chosen = [rows[i] for i in sorted(rng.choice(len(rows), size=min(len(rows), 2 * count), replace=False))]
    vectors = embed(chosen)
    far = (vectors @ catalogue_vectors.T).max(axis=1) < 0.8
    return [n for n, keep in zip(chosen, far) if keep][:count]


def catalogue_kinds(names: list[str], seed: int, per_thing: int, name_vectors: np.ndarray, embed,
                    least: float = 0.4) -> list[tuple[str, str]]:
    """(dictionary noun, catalogue object) pairs: nouns that WordNet makes kinds of a catalogue
    object (a bath towel is a towel), so that names beyond the catalogue's are targets of the
    requests their catalogue thing serves. Only where the dictionary's entry is the object
    itself (not "box" for juice_box), first senses, one or two words, like the object in
    meaning (cosine >= ``least`` between the two names: "allophone" is no kind of telephone),
    at most ``per_thing`` per object, seeded."""
    from vilabot_warp.planner.glosses import _table, lookup
    from vilabot_warp.planner.vocabulary import name_words, singular_words

    table = _table()
    rng = np.random.default_rng(seed)
    found = []
    for k, name in enumerate(names):
        entry = lookup(name)
        if entry is None or entry[0] not in (name_words(name), singular_words(name)):
            continue
        kinds = sorted(lemma for lemma, (_, _, _, first, ancestors) in table.items()
                       if first and entry[0] in ancestors.split(", ") and lemma.replace(" ", "").isalpha()
                       and len(lemma.split()) <= 2)
        if not kinds:
            continue
        like = embed(kinds) @ name_vectors[k]
        kinds = [h for h, c in zip(kinds, like) if c >= least]
        kinds = [kinds[i] for i in sorted(rng.permutation(len(kinds))[:per_thing])]
        found += [(h, name) for h in kinds]
    return found


def train(seed: int = 0, rank: int = 32, steps: int = 100, negatives: int = 1500, temperature: float = 0.1,
          lr: float = 0.01, weight_decay: float = 1e-3, wordnet_pairs: int = 1500, kinds_per_thing: int = 20,
          verbose: bool = False, planner=None) -> tuple[Adapter, dict]:
    """The adapter and a summary of its training (see the module docstring); ``planner``: an
    ``OfflinePlanner`` of the train split to take the embedded requests from (None: built)."""
    import torch

    from vilabot_warp.planner.dataset_builder import load_non_tasks, load_split
    from vilabot_warp.planner.glosses import description
    from vilabot_warp.planner.object_uses import OBJECT_USES
    from vilabot_warp.planner.offline import OfflinePlanner
    from vilabot_warp.planner.vocabulary import singular_words
    from vilabot_warp.text.embedding import embed_cached

    start = time.perf_counter()
    train_split = load_split("train")
    if planner is None:
        planner = OfflinePlanner(train_split, non_tasks=load_non_tasks("train"))
    queries, positives = training_pairs(train_split, planner)
    names = list(planner.object_names)
    name_vectors = embed_cached([singular_words(n) for n in names])
    glossed = [description(n) or f"{singular_words(n)}: {', '.join(OBJECT_USES.get(n, ()))}" for n in names]
    gloss_vectors = embed_cached(glossed)
    nouns = negative_nouns(negatives, seed, name_vectors, embed_cached)
    noun_glosses = [description(n) or n for n in nouns]
    targets = np.concatenate([name_vectors, gloss_vectors, embed_cached(nouns), embed_cached(noun_glosses)])
    index = {n: i for i, n in enumerate(names)}
    mask = np.zeros((len(queries), len(targets)), bool)
    for i, serving in enumerate(positives):
        for n in serving:
            mask[i, index[n]] = mask[i, len(names) + index[n]] = True
    kinds = catalogue_kinds(names, seed, kinds_per_thing, name_vectors, embed_cached) if kinds_per_thing else []
    if kinds:
        # A kind of a catalogue thing serves what it serves: its name and definition are
        # positives wherever the thing is.
        base = len(targets)
        kind_names = [h for h, _ in kinds]
        targets = np.concatenate([targets, embed_cached(kind_names),
                                  embed_cached([description(h) or h for h in kind_names])])
        wide = np.zeros((len(queries), len(targets)), bool)
        wide[:, :base] = mask
        for j, (_, thing) in enumerate(kinds):
            wide[:, base + j] = wide[:, base + len(kinds) + j] = mask[:, index[thing]]
        mask = wide
    if wordnet_pairs:
        # Requests built from a definition ("I need a device for cutting cans open") -> that
        # noun, among the negatives: names beyond the catalogue's 58 are targets too.
        from vilabot_warp.planner.glosses import _table

        chosen = nouns[:wordnet_pairs]
        built = [f"I need {_table()[n][0].split(';')[0]}" for n in chosen]
        extra = np.zeros((len(chosen), len(targets)), bool)
        base = 2 * len(names)
        for i, n in enumerate(chosen):
            extra[i, base + i] = True
            extra[i, base + len(nouns) + i] = True
        queries = np.concatenate([queries, embed_cached(built)])
        mask = np.concatenate([mask, extra])

    torch.manual_seed(seed)
    before_threads = torch.get_num_threads()
    torch.set_num_threads(1)
    try:
        q = torch.tensor(queries)
        t = torch.tensor(targets)
        m = torch.tensor(mask)
        u = torch.nn.Parameter(0.01 * torch.randn(q.shape[1], rank))
        v = torch.nn.Parameter(torch.zeros(q.shape[1], rank))
        optimiser = torch.optim.Adam([u, v], lr=lr, weight_decay=weight_decay)

        def loss_of():
            adapted = q + (q @ u) @ v.T
            adapted = adapted / adapted.norm(dim=1, keepdim=True).clamp_min(1e-12)
            logits = adapted @ t.T / temperature
            return (torch.logsumexp(logits, 1) - torch.logsumexp(logits.masked_fill(~m, -1e9), 1)).mean()

        with torch.no_grad():
            first = float(loss_of())
        for step in range(steps):
            optimiser.zero_grad()
            loss = loss_of()
            loss.backward()
            optimiser.step()
            if verbose and step % 50 == 0:
                print(json.dumps({"step": step, "loss": round(float(loss.detach()), 4)}))
        with torch.no_grad():
            last = float(loss_of())
        adapter = Adapter(u.detach().numpy().copy(), v.detach().numpy().copy())
    finally:
        torch.set_num_threads(before_threads)
    return adapter, {"pairs": len(queries), "targets": len(targets), "negative_nouns": len(nouns), "kinds": len(kinds), "rank": rank,
                     "steps": steps, "seed": seed, "loss_before": round(first, 4), "loss_after": round(last, 4),
                     "seconds": round(time.perf_counter() - start, 1)}


def direct_top1(adapter: Adapter, planner=None) -> dict[str, list[int]]:
    """DEV only: per DEV set (the fresh sets "a"-"g" and the DEV split's implicit records, "dev"),
    [requests, the fitting name picked by the plain cosine, by the adapted one]: the home name
    (by its words, or ``gloss_direct`` x its definition) nearest to the request or a clause of
    it, as the planner's direct cosine. The nothing-fits probes are left out."""
    from vilabot_warp.planner import fresh_probes
    from vilabot_warp.planner.dataset_builder import load_non_tasks, load_split
    from vilabot_warp.planner.offline import OfflinePlanner
    from vilabot_warp.planner.open_vocab_dataset import load_open_split
    from vilabot_warp.planner.vocabulary import canonical_name
    from vilabot_warp.text.embedding import embed_texts

    if planner is None:
        planner = OfflinePlanner(load_split("train"), non_tasks=load_non_tasks("train"))
    sets = {k: getattr(fresh_probes, "FRESH_PROBES" + ("" if k == "a" else f"_{k.upper()}")) for k in "abcdefg"}
    items = [(k, q, objs, good, fresh_probes.RECEPTACLES) for k, rows in sets.items()
             for kind, q, objs, good in rows if kind != "nothing_fits"]
    items += [("dev", r["query"], r["home"]["objects"], r["objects"], r["home"]["receptacles"])
              for r in load_open_split("dev") if r["type"] == "implicit"]
    out: dict[str, list[int]] = {}
    for k, query, objects, good, receptacles in items:
        home = planner.home(list(objects), list(receptacles))
        a = planner.analyse(query, home)
        vectors = embed_texts(list(dict.fromkeys([a.text] + a.clauses())))
        goods = {canonical_name(g) for g in good}
        row = out.setdefault(k, [0, 0, 0])
        row[0] += 1
        for column, v in ((1, vectors), (2, adapter(vectors))):
            direct = np.maximum((home.object_vectors @ v.T).max(axis=1),
                                planner.config.gloss_direct * (home.object_gloss_vectors @ v.T).max(axis=1))
            row[column] += home.objects[int(np.argmax(direct))] in goods
    return out


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default=str(ADAPTER_FILE))
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--rank", type=int, default=32)
    parser.add_argument("--steps", type=int, default=100)
    parser.add_argument("--negatives", type=int, default=1500)
    parser.add_argument("--temperature", type=float, default=0.1)
    parser.add_argument("--weight-decay", type=float, default=1e-3)
    parser.add_argument("--wordnet-pairs", type=int, default=1500)
    parser.add_argument("--kinds-per-thing", type=int, default=20)
    parser.add_argument("--verbose", action="store_true")
    parser.add_argument("--report", action="store_true",
                        help="also print the DEV sets' fitting names picked by the plain and the adapted cosine")
    args = parser.parse_args(argv)
    adapter, summary = train(args.seed, args.rank, args.steps, args.negatives, args.temperature,
                             weight_decay=args.weight_decay, wordnet_pairs=args.wordnet_pairs,
                             kinds_per_thing=args.kinds_per_thing,
                             verbose=args.verbose)
    path = adapter.save(args.out)
    print(json.dumps({**summary, "out": str(path), "bytes": path.stat().st_size}))
    if args.report:
        report = direct_top1(adapter)
        print(json.dumps({"dev_direct_top1": report,
                          "total": [sum(r[i] for r in report.values()) for i in range(3)]}))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
