"""``vilabot scenes build`` (the authoring pipeline) and ``vilabot scenes show`` (a top-down PNG).

``build`` writes the 49 homes (train 38, test 11) as ``DIR/<name>.usda`` and ``DIR/index.json``.
The names come from ``scenes_usd/splits.json`` (``--splits``; the built-in 38 + 11 names when
the file is absent); each home is seeded from (seed, name), so one home does not depend on which
others are built, on the worker count, or on the order they finish in.
"""

from __future__ import annotations

import json
import multiprocessing
from pathlib import Path

from vilabot_warp.errors import UserError
from vilabot_warp.paths import check_output_dir, check_output_file, check_usd_file

SPLIT_SIZES = {"train": 38, "test": 11}
DEFAULT_SEED = 0
#: The pipeline's inputs, next to the package in a source checkout.
DEFAULT_SPLITS = Path(__file__).resolve().parents[2] / "scenes_usd" / "splits.json"


def default_splits() -> dict:
    """{"seed": 0, "train": ["train_000", ...], "test": ["test_000", ...]}."""
    out: dict = {"seed": DEFAULT_SEED}
    for split, n in SPLIT_SIZES.items():
        out[split] = [f"{split}_{i:03d}" for i in range(n)]
    return out


def read_splits(path: Path | None) -> dict:
    if path is None:
        return default_splits() if not DEFAULT_SPLITS.exists() else read_splits(DEFAULT_SPLITS)
    try:
        data = json.loads(Path(path).read_text())
    except FileNotFoundError:
        raise UserError(f"splits file not found: {path}") from None
    except json.JSONDecodeError as e:
        raise UserError(f"splits file {path} is not JSON: {e}") from None
    if not isinstance(data, dict) or not all(isinstance(data.get(s), list) for s in SPLIT_SIZES):
        raise UserError(f"splits file {path} must hold lists 'train' and 'test' of home names")
    return data


def _build_one(job: tuple[str, str, int, str]) -> dict:
    # Imported here so `vilabot --help` stays fast and workers import only what they use.
    from vilabot_warp.scene.generator import generate_layout
    from vilabot_warp.scene.usd_writer import write_home

    name, split, seed, out_dir = job
    layout = generate_layout(name, seed)
    path = write_home(layout, Path(out_dir) / f"{name}.usda")
    classes = [i.class_name for i in layout.instances]
    return {
        "name": name,
        "split": split,
        "file": path.name,
        "triangles": layout.num_triangles,
        "instances": len(layout.instances),
        "people": layout.num_people,
        "rooms": len(layout.rooms),
        "receptacles": sum(1 for i in layout.instances if "viewpoints" in i.attributes),
        "objects": sum(1 for i in layout.instances if "on_receptacle" in i.attributes),
        "has_tv": "tv" in classes,
    }


def build(out: Path, split: str = "all", seed: int | None = None, splits_path: Path | None = None,
          workers: int = 2, progress: bool = True) -> dict:
    """Write the homes of ``split`` into ``out``; returns the index (also written as index.json)."""
    from tqdm import tqdm

    if split not in ("train", "test", "all"):
        raise UserError(f"unknown split {split!r}: use train, test or all")
    if workers < 1:
        raise UserError("--workers must be at least 1")
    splits = read_splits(splits_path)
    seed = int(splits.get("seed", DEFAULT_SEED)) if seed is None else int(seed)
    chosen = list(SPLIT_SIZES) if split == "all" else [split]
    jobs = [(name, s, seed, str(out)) for s in chosen for name in splits[s]]
    if len({j[0] for j in jobs}) != len(jobs):
        raise UserError("home names in the splits file must be unique")
    check_output_dir(out)
    out.mkdir(parents=True, exist_ok=True)
    rows = []
    bar = tqdm(total=len(jobs), desc="homes", unit="home", disable=not progress)
    if workers == 1:
        for job in jobs:
            rows.append(_build_one(job))
            bar.update()
    else:
        with multiprocessing.get_context("spawn").Pool(workers) as pool:
            for row in pool.imap_unordered(_build_one, jobs):
                rows.append(row)
                bar.update()
    bar.close()
    order = {j[0]: k for k, j in enumerate(jobs)}
    rows.sort(key=lambda r: order[r["name"]])
    index = {"seed": seed, "split": split, "homes": rows}
    (out / "index.json").write_text(json.dumps(index, indent=1) + "\n")
    return index


def _cmd_build(args) -> int:
    index = build(Path(args.out), args.split, args.seed, Path(args.splits) if args.splits else None, args.workers)
    homes = index["homes"]
    tris = [h["triangles"] for h in homes]
    print(f"wrote {len(homes)} homes to {args.out} (triangles {min(tris)}-{max(tris)}, "
          f"mean {sum(tris) / len(tris):.0f}); index: {Path(args.out) / 'index.json'}")
    return 0


#: The committed sample homes (``vilabot scenes samples``): name -> (seed, max rooms).
SAMPLE_HOMES = {"demo_home": (0, 5), "test_000": (DEFAULT_SEED, 8)}


def write_samples(out: Path) -> list[Path]:
    """Write the small committed homes: ``demo_home`` (4-5 rooms) and ``test_000`` (the same
    file ``scenes build`` writes for it)."""
    from vilabot_warp.scene.generator import HomeConfig, generate_layout
    from vilabot_warp.scene.usd_writer import write_home

    paths = []
    for name, (seed, max_rooms) in SAMPLE_HOMES.items():
        config = HomeConfig() if max_rooms == HomeConfig().max_rooms else HomeConfig(max_rooms=max_rooms)
        paths.append(write_home(generate_layout(name, seed, config), Path(out) / f"{name}.usda"))
    return paths


def _cmd_samples(args) -> int:
    for path in write_samples(check_output_dir(args.out)):
        print(f"wrote {path}")
    return 0


def _cmd_show(args) -> int:
    # Both paths first: a bad one is answered before the stage is loaded or anything is drawn.
    path = check_usd_file(args.scene)
    out = check_output_file(args.out, suffixes=(".png",))
    from vilabot_warp.scene.topdown import draw_topdown
    from vilabot_warp.scene.usd_loader import load_stage

    scene = load_stage(path)
    out = draw_topdown(scene, out)
    print(f"wrote {out}")
    return 0


def register(subparsers) -> None:
    from vilabot_warp.scene.cli import add_info_parser

    # One noun for every scene command; "scene" stays as an alias (`vilabot scene info` was first).
    parser = subparsers.add_parser(
        "scenes", aliases=["scene"], help="author procedural USD homes, draw one, inspect any USD stage",
        description="Author the procedural USD homes (build, samples), draw one from above (show), and "
                    "report what the loader sees in any USD stage (info). `vilabot scene ...` is the same.")
    sub = parser.add_subparsers(dest="scenes_command", metavar="SUBCOMMAND")
    b = sub.add_parser("build", help="write the train/test homes as .usda plus index.json",
                       description="Write the 49 homes (38 train, 11 test) of the splits file as DIR/<name>.usda "
                                   "and DIR/index.json; each home is seeded from (seed, name).")
    b.add_argument("--out", required=True, metavar="DIR", help="output folder (made if missing)")
    b.add_argument("--split", default="all", choices=("train", "test", "all"), help="which homes (default: all)")
    b.add_argument("--seed", type=int, default=None, help="home seed (default: the splits file's, 0)")
    b.add_argument("--splits", default=None, metavar="FILE", help=f"splits JSON (default: {DEFAULT_SPLITS})")
    b.add_argument("--workers", type=int, default=2, help="worker processes (default 2)")
    b.set_defaults(func=_cmd_build)
    m = sub.add_parser("samples", help="write the small committed sample homes (demo_home, test_000)")
    m.add_argument("--out", default="scenes_usd/homes", metavar="DIR",
                   help="output folder (default scenes_usd/homes)")
    m.set_defaults(func=_cmd_samples)
    s = sub.add_parser("show", help="draw a home from above as a PNG",
                       description="Draw a USD home from above: rooms, walls, furniture, objects, people, "
                                   "free space for the robot, receptacle viewpoints.")
    s.add_argument("scene", metavar="SCENE", help="a .usd/.usda/.usdc/.usdz stage")
    s.add_argument("--out", required=True, metavar="FILE.png", help="output PNG (its folder must exist)")
    s.set_defaults(func=_cmd_show)
    add_info_parser(sub)
    parser.set_defaults(func=lambda args: parser.print_help() or 2)
