"""Write a generated home as a ``.usda`` stage (Z-up, metres), readable by any USD tool.

Layout of the stage (prims are written in this order, which is the order instances load in):

    /World                          Xform, defaultPrim; home-level ``vilabot:*`` attributes
      /World/structure/floor_<room>, wall_NN, door_frame_NN, ceiling_<room>     Mesh
      /World/rooms/<room>/<class>_<k>   Mesh: furniture, then the objects resting on it
      /World/people/person_<k>      Xform labelled ``person``; one Mesh child per body part, so
                                    the parts inherit the label

Every labelled prim carries ``UsdSemantics.LabelsAPI`` in the taxonomy ``class`` (one label) and
a ``primvars:displayColor``. Custom attributes follow the schema in the team brief:
receptacles ``vilabot:viewpoints`` (float3[] x, y, yaw), objects ``vilabot:on_receptacle``,
people ``vilabot:activity``/``posture``/``room``, /World ``vilabot:human_anchors``,
``robot_start_region``, ``rooms``, ``room_bounds`` (plus ``doors`` float4[] x, y, room a,
room b, ``human_anchor_activities``, ``human_anchor_postures``, ``num_people``, ``seed``); floors,
ceilings, furniture and objects also carry ``vilabot:room``. Points are float32 world coordinates, so
loading the file gives back exactly the generator's ``SceneGeometry``.

The bytes depend only on the layout: prims in a fixed order, attributes authored in a fixed
order, float32 values (USD prints each with its shortest round-trip form).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from pxr import Sdf, Usd, UsdGeom, UsdSemantics, Vt

from vilabot_warp.scene.generator import HomeLayout, Part, PlacedInstance

TAXONOMY = "class"
NS = "vilabot:"


def _attr(prim: Usd.Prim, name: str, type_name, value) -> None:
    prim.CreateAttribute(NS + name, type_name, custom=True).Set(value)


def _label(prim: Usd.Prim, class_name: str) -> None:
    labels = UsdSemantics.LabelsAPI.Apply(prim, TAXONOMY)
    labels.CreateLabelsAttr().Set(Vt.TokenArray([class_name]))


def _define_mesh(stage: Usd.Stage, path: str, part: Part) -> Usd.Prim:
    mesh = UsdGeom.Mesh.Define(stage, path)
    points = np.ascontiguousarray(part.vertices, np.float32)
    mesh.CreatePointsAttr().Set(Vt.Vec3fArray.FromNumpy(points))
    mesh.CreateFaceVertexCountsAttr().Set(Vt.IntArray.FromNumpy(np.full(len(part.triangles), 3, np.int32)))
    mesh.CreateFaceVertexIndicesAttr().Set(
        Vt.IntArray.FromNumpy(np.ascontiguousarray(part.triangles, np.int32).reshape(-1)))
    mesh.CreateExtentAttr().Set(Vt.Vec3fArray.FromNumpy(np.stack([points.min(0), points.max(0)])))
    mesh.CreateSubdivisionSchemeAttr().Set(UsdGeom.Tokens.none)
    mesh.CreateDisplayColorAttr().Set(Vt.Vec3fArray.FromNumpy(np.asarray([part.color], np.float32)))
    return mesh.GetPrim()


def _set_instance_attributes(prim: Usd.Prim, attributes: dict) -> None:
    for key in sorted(attributes):
        value = attributes[key]
        if key == "viewpoints":
            rows = np.asarray(value, np.float32).reshape(-1, 3)
            _attr(prim, key, Sdf.ValueTypeNames.Float3Array, Vt.Vec3fArray.FromNumpy(rows))
        elif isinstance(value, str):
            _attr(prim, key, Sdf.ValueTypeNames.String, value)
        else:
            raise TypeError(f"no USD type for attribute {key!r} = {value!r}")


def _ensure_xforms(stage: Usd.Stage, path: str) -> None:
    """Define every missing ancestor of ``path`` as an Xform (parents first)."""
    sdf = Sdf.Path(path).GetParentPath()
    missing = []
    while sdf != Sdf.Path.absoluteRootPath and not stage.GetPrimAtPath(sdf):
        missing.append(sdf)
        sdf = sdf.GetParentPath()
    for p in reversed(missing):
        UsdGeom.Xform.Define(stage, p)


def _write_instance(stage: Usd.Stage, inst: PlacedInstance) -> None:
    _ensure_xforms(stage, inst.prim)
    if inst.grouped:
        prim = UsdGeom.Xform.Define(stage, inst.prim).GetPrim()
        for part in inst.parts:
            _define_mesh(stage, f"{inst.prim}/{part.name}", part)
    else:
        prim = _define_mesh(stage, inst.prim, inst.parts[0])
    _label(prim, inst.class_name)
    _set_instance_attributes(prim, inst.attributes)


def home_stage(layout: HomeLayout) -> Usd.Stage:
    """The home as an in-memory USD stage."""
    stage = Usd.Stage.CreateInMemory()
    stage.GetRootLayer().documentation = f"vilabot-warp procedural home {layout.name} (seed {layout.seed})"
    UsdGeom.SetStageUpAxis(stage, UsdGeom.Tokens.z)
    UsdGeom.SetStageMetersPerUnit(stage, 1.0)
    world = UsdGeom.Xform.Define(stage, "/World").GetPrim()
    stage.SetDefaultPrim(world)
    anchors = layout.human_anchors_array()
    _attr(world, "doors", Sdf.ValueTypeNames.Float4Array, Vt.Vec4fArray.FromNumpy(layout.doors_array()))
    _attr(world, "human_anchors", Sdf.ValueTypeNames.Float4Array, Vt.Vec4fArray.FromNumpy(anchors))
    _attr(world, "human_anchor_activities", Sdf.ValueTypeNames.StringArray,
          Vt.StringArray([a.activity for a in layout.human_anchors]))
    _attr(world, "human_anchor_postures", Sdf.ValueTypeNames.StringArray,
          Vt.StringArray([a.posture for a in layout.human_anchors]))
    _attr(world, "num_people", Sdf.ValueTypeNames.Int, int(layout.num_people))
    _attr(world, "robot_start_region", Sdf.ValueTypeNames.Float2Array,
          Vt.Vec2fArray.FromNumpy(np.asarray(layout.robot_start_region, np.float32).reshape(2, 2)))
    _attr(world, "room_bounds", Sdf.ValueTypeNames.Float4Array, Vt.Vec4fArray.FromNumpy(layout.room_bounds_array()))
    _attr(world, "rooms", Sdf.ValueTypeNames.StringArray, Vt.StringArray([r.name for r in layout.rooms]))
    _attr(world, "seed", Sdf.ValueTypeNames.Int64, int(layout.seed))
    for inst in layout.instances:
        _write_instance(stage, inst)
    return stage


def home_usda_text(layout: HomeLayout) -> str:
    stage = home_stage(layout)  # keep the stage alive: the layer is only weakly held
    return stage.GetRootLayer().ExportToString()


def write_home(layout: HomeLayout, path: str | Path) -> Path:
    """Write ``layout`` to ``path`` (.usda); returns the path."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(home_usda_text(layout))
    return path
