"""``vilabot scenes info SCENE`` (or ``scene info``): what the loader makes of a USD stage."""

from __future__ import annotations

import json
from pathlib import Path

from vilabot_warp.scene.catalog import OBJECT_BY_NAME, PERSON_CLASS, RECEPTACLE_BY_NAME
from vilabot_warp.scene.geometry import SceneGeometry


def add_info_parser(scenes_sub) -> None:
    """``vilabot scenes info`` (also ``vilabot scene info``): added by ``authoring_cli.register``."""
    info = scenes_sub.add_parser(
        "info",
        help="what the loader sees in any USD stage: triangles, instances, world boxes (Z-up metres)",
        description="Load a USD stage as the simulator does and report its instances.",
    )
    info.add_argument("scene", metavar="SCENE", help="a .usd/.usda/.usdc/.usdz file")
    info.add_argument("--taxonomy", default="class",
                      help="the semantic label taxonomy that names classes (default: class)")
    info.add_argument("--json", action="store_true", help="print JSON instead of a table")
    info.set_defaults(func=_info)


def scene_summary(geometry: SceneGeometry) -> dict:
    """Counts of people, catalogue receptacles and catalogue objects among the instances."""
    names = [i.class_name for i in geometry.instances]
    return {
        "people": sum(n == PERSON_CLASS for n in names),
        "receptacles": sum(n in RECEPTACLE_BY_NAME for n in names),
        "objects": sum(n in OBJECT_BY_NAME for n in names),
    }


def scene_info(geometry: SceneGeometry) -> dict:
    """The JSON document ``vilabot scene info --json`` prints."""
    return {
        "up_axis": "Z",
        "meters_per_unit": 1.0,
        "source_up_axis": geometry.up_axis,
        "source_meters_per_unit": geometry.meters_per_unit,
        "triangles": geometry.num_triangles,
        "summary": scene_summary(geometry),
        "instances": [
            {
                "id": i.id,
                "prim": i.prim,
                "class": i.class_name,
                "aabb_min": [round(float(v), 6) for v in i.aabb_min],
                "aabb_max": [round(float(v), 6) for v in i.aabb_max],
            }
            for i in geometry.instances
        ],
    }


def _info(args) -> int:
    from vilabot_warp.scene.usd_loader import load_stage  # pxr loads only for this command

    geometry = load_stage(Path(args.scene), taxonomy=args.taxonomy)
    info = scene_info(geometry)
    if args.json:
        print(json.dumps(info))
        return 0
    summary = info["summary"]
    print(f"{args.scene}: {info['triangles']} triangles, {len(info['instances'])} instances "
          f"({summary['people']} people, {summary['receptacles']} receptacles, "
          f"{summary['objects']} objects)")
    print(f"source: up axis {info['source_up_axis']}, {info['source_meters_per_unit']:g} m per unit;"
          " shown in Z-up metres")
    rows = [("id", "class", "aabb min (m)", "aabb max (m)", "prim")]
    for i in info["instances"]:
        rows.append((str(i["id"]), i["class"], _vec(i["aabb_min"]), _vec(i["aabb_max"]), i["prim"]))
    widths = [max(len(r[c]) for r in rows) for c in range(4)]
    for row in rows:
        print("  ".join(cell.ljust(w) for cell, w in zip(row[:4], widths)) + "  " + row[4])
    return 0


def _vec(values) -> str:
    return "(" + ", ".join(f"{v:7.3f}" for v in values) + ")"
