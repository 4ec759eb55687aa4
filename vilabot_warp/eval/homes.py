"""The homes an evaluation runs in: a split's names, and the homes built once and reused.

Generating the 11 test homes takes 20-40 s on two cores; an evaluation reuses the homes it built
before from a cache keyed by content: the home's name, the split seed, and a hash of the
generator's source files, so a change to the generator never serves a stale home. The cached
object is the ``SceneGeometry`` the generator returned, pickled, so a cached home is bit for bit
the generated one.
"""

from __future__ import annotations

import os
import pickle
import sys
from pathlib import Path

from tqdm import tqdm

from vilabot_warp.errors import UserError

# cache_dir: where built homes are kept (VILABOT_CACHE; --no-home-cache skips it)
from vilabot_warp.paths import cache_dir, package_source_hash

#: The last this many train homes form the ``val`` split: the training scripts leave them out of
#: their default homes (``training_homes``), so a checkpoint can be chosen on homes it never saw
#: without looking at the test homes.
VALIDATION_HOMES = 6

#: The ``holdout`` split: this many homes that no split names (``holdout_000`` ...), generated from
#: the splits' seed. Neither the skills nor the segmenter train on them, nor are they the test
#: homes, so a ``--seg pred`` setting can be chosen on them: the ``val`` homes are train homes
#: the segmenter saw, where it knows each instance's material, and they overrate it (FindObj
#: with pred failed by time-outs there, by wrong stops in unseen homes; README "Perception").
HOLDOUT_HOMES = 12


def training_homes(count: int) -> tuple[str, ...]:
    """The first ``count`` train homes outside the ``val`` split (at least 1): the training
    scripts' default homes, one per env."""
    train, _ = split_scenes("train")
    fit = train[:-VALIDATION_HOMES] if len(train) > VALIDATION_HOMES else train
    return tuple(fit[: max(1, min(count, len(fit)))])


def split_scenes(split: str, scenes_dir: str | None = None) -> tuple[tuple[str, ...], int | None]:
    """The home names of ``split`` and the seed they are generated from.

    ``val`` is the last ``VALIDATION_HOMES`` train homes (generated as they are in ``train``);
    ``holdout`` is ``HOLDOUT_HOMES`` homes of no split (``holdout_000`` ...), from the same seed.

    With ``--scenes DIR`` (``.usda`` homes): the stems of the files whose name starts with the
    split (all files when none does), seed None (loaded, not generated). Otherwise the authoring
    pipeline's splits (``scenes_usd/splits.json``, or its built-in names) and its seed, so the
    homes generated in memory are the ones ``vilabot scenes build`` writes.
    """
    if scenes_dir is not None:
        d = Path(scenes_dir)
        if not d.is_dir():
            raise UserError(f"--scenes {scenes_dir}: no such directory")
        stems = sorted(p.stem for p in d.glob("*.usda"))
        if not stems:
            raise UserError(f"--scenes {scenes_dir}: no .usda homes in it")
        chosen = [s for s in stems if s.startswith(split)]
        return tuple(chosen or stems), None
    from vilabot_warp.scene.authoring_cli import DEFAULT_SEED, read_splits

    splits = read_splits(None)
    if split == "val" and "val" not in splits:
        names, seed = split_scenes("train")
        return names[-VALIDATION_HOMES:], seed
    if split == "holdout" and "holdout" not in splits:
        named = {n for v in splits.values() if isinstance(v, list) for n in v}
        names = tuple(f"holdout_{k:03d}" for k in range(HOLDOUT_HOMES))
        if named & set(names):
            raise UserError(f"the splits file names {sorted(named & set(names))[0]}, a holdout home")
        return names, int(splits.get("seed", DEFAULT_SEED))
    if split not in splits or not isinstance(splits[split], list):
        names = [k for k, v in splits.items() if isinstance(v, list)] + ["val", "holdout"]
        raise UserError(f"unknown split {split!r}; choose one of {', '.join(names)}")
    return tuple(splits[split]), int(splits.get("seed", DEFAULT_SEED))


def _generator_hash() -> str:
    """sha256 of the scene package's source files (what a generated home depends on)."""
    import vilabot_warp.scene as scene_pkg

    return package_source_hash(scene_pkg)[:16]


def generated_homes(names, seed: int, use_cache: bool = True, progress: bool = True) -> list:
    """The ``SceneGeometry`` of each home ``names`` generated from ``seed`` (cached by content)."""
    from vilabot_warp.scene.generator import generate_home

    key = _generator_hash() if use_cache else ""
    homes = []
    bar = tqdm(names, desc="building homes", unit="home", file=sys.stderr, leave=False, disable=not progress)
    for name in bar:
        path = cache_dir() / f"{name}-{seed}-{key}.pkl"
        if use_cache and path.is_file():
            try:
                homes.append(pickle.loads(path.read_bytes()))
                continue
            except (pickle.UnpicklingError, EOFError, AttributeError, ImportError):
                pass  # a damaged or outdated entry: build it again
        home = generate_home(name, seed)
        if use_cache:
            try:
                path.parent.mkdir(parents=True, exist_ok=True)
                tmp = path.with_suffix(f".tmp{os.getpid()}")
                tmp.write_bytes(pickle.dumps(home, protocol=pickle.HIGHEST_PROTOCOL))
                tmp.replace(path)  # atomic: a parallel run never reads half a file
            except OSError:
                pass  # a read-only home folder: no cache, same homes
        homes.append(home)
    return homes
