"""Fixture stages written with pxr the way other tools write USD (not the way our writer does).

Each ``write_*`` function writes one small stage into a folder and returns its path. The numbers
that the tests check are worked out by hand in tests/scene/test_usd_loader.py, next to the
asserts; the prim layout they rely on is described in each function's docstring.
"""

from __future__ import annotations

import math
from pathlib import Path

from pxr import Gf, Sdf, Usd, UsdGeom, UsdSemantics, Vt


def _new_stage(path: Path, up_axis: str, meters_per_unit: float) -> tuple[Usd.Stage, Usd.Prim]:
    stage = Usd.Stage.CreateNew(str(path))
    UsdGeom.SetStageUpAxis(stage, UsdGeom.Tokens.y if up_axis == "Y" else UsdGeom.Tokens.z)
    UsdGeom.SetStageMetersPerUnit(stage, meters_per_unit)
    world = UsdGeom.Xform.Define(stage, "/World").GetPrim()
    stage.SetDefaultPrim(world)
    return stage, world


def label(prim: Usd.Prim, name: str, taxonomy: str = "class") -> None:
    """A UsdSemantics LabelsAPI label (the current schema)."""
    UsdSemantics.LabelsAPI.Apply(prim, taxonomy).CreateLabelsAttr([name])


def old_isaac_label(prim: Usd.Prim, name: str, taxonomy: str = "class",
                    instance: str = "Semantics") -> None:
    """The older Isaac Sim semantics: a semanticType / semanticData attribute pair."""
    prim.CreateAttribute(f"semantic:{instance}:params:semanticType", Sdf.ValueTypeNames.String).Set(
        taxonomy)
    prim.CreateAttribute(f"semantic:{instance}:params:semanticData", Sdf.ValueTypeNames.String).Set(
        name)


def box_mesh(stage: Usd.Stage, path: str, lo, hi) -> UsdGeom.Mesh:
    """An axis-aligned box as a Mesh of 6 quads (outward, right-handed)."""
    (x0, y0, z0), (x1, y1, z1) = lo, hi
    points = [(x, y, z) for z in (z0, z1) for y in (y0, y1) for x in (x0, x1)]
    quads = [[0, 2, 3, 1], [4, 5, 7, 6], [0, 1, 5, 4], [2, 6, 7, 3], [0, 4, 6, 2], [1, 3, 7, 5]]
    mesh = UsdGeom.Mesh.Define(stage, path)
    mesh.CreatePointsAttr(points)
    mesh.CreateFaceVertexCountsAttr([4] * 6)
    mesh.CreateFaceVertexIndicesAttr([i for q in quads for i in q])
    return mesh


#: The pentagon of ``write_meshes``'s prism, counter-clockwise seen from +z: a 2 x 1 rectangle
#: with a triangle of base 2 and height 1 on top, area 2 + 1 = 3.
PENTAGON_XY = ((0.0, 0.0), (2.0, 0.0), (2.0, 1.0), (1.0, 2.0), (0.0, 1.0))


def write_foreign_home(folder: Path) -> Path:
    """A Y-up centimetre stage (metersPerUnit 0.01), as DCC tools export.

    /World
      Table      Xform, label "dining_table" (children inherit it), translate (100, 0, -200)
        Top      Cube size 2, translate (0, 75, 0), scale (60, 2, 40)
        Leg      Cylinder axis Y, radius 3, height 73, translate (55, 36.5, 35)
        Bowl     Sphere radius 5, own label "bowl", translate (-30, 82, 0)
      Apple      Sphere radius 4, old Isaac label "apple", translate (100, 81, -200)
      Cabinet    Cube size 2, label "cabinet": translate (0, 50, 0), rotateY 90, scale (10, 50, 20)
      Rug        Mesh quad, no label: (-50, 0, -50) .. (50, 0, 50) in the y = 0 plane
      Cone       Cone radius 10, height 40 (axis Y), label "traffic_cone", translate (-100, 20, 0)
      Pillar     Capsule radius 5, height 100 (axis Y), label "pillar", translate (300, 60, 0)
    """
    path = folder / "foreign_home.usda"
    stage, _ = _new_stage(path, "Y", 0.01)

    table = UsdGeom.Xform.Define(stage, "/World/Table")
    table.AddTranslateOp().Set(Gf.Vec3d(100, 0, -200))
    label(table.GetPrim(), "dining_table")
    top = UsdGeom.Cube.Define(stage, "/World/Table/Top")
    top.CreateSizeAttr(2.0)
    top.AddTranslateOp().Set(Gf.Vec3d(0, 75, 0))
    top.AddScaleOp().Set(Gf.Vec3f(60, 2, 40))
    leg = UsdGeom.Cylinder.Define(stage, "/World/Table/Leg")
    leg.CreateAxisAttr(UsdGeom.Tokens.y)
    leg.CreateRadiusAttr(3.0)
    leg.CreateHeightAttr(73.0)
    leg.AddTranslateOp().Set(Gf.Vec3d(55, 36.5, 35))
    bowl = UsdGeom.Sphere.Define(stage, "/World/Table/Bowl")
    bowl.CreateRadiusAttr(5.0)
    bowl.AddTranslateOp().Set(Gf.Vec3d(-30, 82, 0))
    label(bowl.GetPrim(), "bowl")

    apple = UsdGeom.Sphere.Define(stage, "/World/Apple")
    apple.CreateRadiusAttr(4.0)
    apple.AddTranslateOp().Set(Gf.Vec3d(100, 81, -200))
    old_isaac_label(apple.GetPrim(), "apple")

    cabinet = UsdGeom.Cube.Define(stage, "/World/Cabinet")
    cabinet.CreateSizeAttr(2.0)
    cabinet.AddTranslateOp().Set(Gf.Vec3d(0, 50, 0))
    cabinet.AddRotateYOp().Set(90.0)
    cabinet.AddScaleOp().Set(Gf.Vec3f(10, 50, 20))
    label(cabinet.GetPrim(), "cabinet")

    rug = UsdGeom.Mesh.Define(stage, "/World/Rug")
    # Counter-clockwise seen from +y (the Y-up "up"): normal +y.
    rug.CreatePointsAttr([(-50, 0, -50), (-50, 0, 50), (50, 0, 50), (50, 0, -50)])
    rug.CreateFaceVertexCountsAttr([4])
    rug.CreateFaceVertexIndicesAttr([0, 1, 2, 3])

    cone = UsdGeom.Cone.Define(stage, "/World/Cone")
    cone.CreateAxisAttr(UsdGeom.Tokens.y)
    cone.CreateRadiusAttr(10.0)
    cone.CreateHeightAttr(40.0)
    cone.AddTranslateOp().Set(Gf.Vec3d(-100, 20, 0))
    label(cone.GetPrim(), "traffic_cone")

    pillar = UsdGeom.Capsule.Define(stage, "/World/Pillar")
    pillar.CreateAxisAttr(UsdGeom.Tokens.y)
    pillar.CreateRadiusAttr(5.0)
    pillar.CreateHeightAttr(100.0)
    pillar.AddTranslateOp().Set(Gf.Vec3d(300, 60, 0))
    label(pillar.GetPrim(), "pillar")
    stage.Save()
    return path


def write_transform_ops(folder: Path) -> Path:
    """A Z-up metre stage exercising every xformOp kind, each on a Cube of size 2 scaled (1, 2, 3).

    /World
      Outer        Xform: translate (10, 0, 0), scale (2, 2, 2), label "nested"
        Inner      Xform: rotateXYZ (0, 0, 90)
          Box      Cube: translate (1, 0, 0), scale (1, 2, 3)
      XYZ          Cube: translate (0, 0, 10), rotateXYZ (90, 0, 90), scale (1, 2, 3), label "xyz"
      ZYX          Cube: translate (0, 10, 0), rotateZYX (90, 0, 90), scale (1, 2, 3), label "zyx"
      Orient       Cube: translate (10, 10, 0), orient (w, x, y, z) = (cos 45, 0, 0, sin 45),
                   scale (1, 2, 3), label "orient"
      Matrix       Cube: transform = uniform scale 2 then translate (0, 0, 5) (Gf row-vector
                   matrix), label "matrix"
      Mirror       Cube: scale (-1, 2, 3), translate (-10, 0, 0) first in the op order, label "mirror"
      Pivot        Cube: translate (0, -10, 0), translate:pivot (1, 0, 0), rotateZ 180,
                   !invert!translate:pivot, label "pivot"
    """
    path = folder / "transform_ops.usda"
    stage, _ = _new_stage(path, "Z", 1.0)

    def cube(prim_path: str, name: str | None) -> UsdGeom.Cube:
        c = UsdGeom.Cube.Define(stage, prim_path)
        c.CreateSizeAttr(2.0)
        if name:
            label(c.GetPrim(), name)
        return c

    outer = UsdGeom.Xform.Define(stage, "/World/Outer")
    outer.AddTranslateOp().Set(Gf.Vec3d(10, 0, 0))
    outer.AddScaleOp().Set(Gf.Vec3f(2, 2, 2))
    label(outer.GetPrim(), "nested")
    inner = UsdGeom.Xform.Define(stage, "/World/Outer/Inner")
    inner.AddRotateXYZOp().Set(Gf.Vec3f(0, 0, 90))
    box = cube("/World/Outer/Inner/Box", None)
    box.AddTranslateOp().Set(Gf.Vec3d(1, 0, 0))
    box.AddScaleOp().Set(Gf.Vec3f(1, 2, 3))

    xyz = cube("/World/XYZ", "xyz")
    xyz.AddTranslateOp().Set(Gf.Vec3d(0, 0, 10))
    xyz.AddRotateXYZOp().Set(Gf.Vec3f(90, 0, 90))
    xyz.AddScaleOp().Set(Gf.Vec3f(1, 2, 3))

    zyx = cube("/World/ZYX", "zyx")
    zyx.AddTranslateOp().Set(Gf.Vec3d(0, 10, 0))
    zyx.AddRotateZYXOp().Set(Gf.Vec3f(90, 0, 90))
    zyx.AddScaleOp().Set(Gf.Vec3f(1, 2, 3))

    orient = cube("/World/Orient", "orient")
    orient.AddTranslateOp().Set(Gf.Vec3d(10, 10, 0))
    half = math.sqrt(0.5)
    orient.AddOrientOp().Set(Gf.Quatf(half, 0.0, 0.0, half))
    orient.AddScaleOp().Set(Gf.Vec3f(1, 2, 3))

    matrix = cube("/World/Matrix", "matrix")
    m = Gf.Matrix4d(1.0).SetScale(2.0)
    m.SetTranslateOnly(Gf.Vec3d(0, 0, 5))
    matrix.AddTransformOp().Set(m)

    mirror = cube("/World/Mirror", "mirror")
    mirror.AddTranslateOp().Set(Gf.Vec3d(-10, 0, 0))
    mirror.AddScaleOp().Set(Gf.Vec3f(-1, 2, 3))

    pivot = cube("/World/Pivot", "pivot")
    pivot.AddTranslateOp().Set(Gf.Vec3d(0, -10, 0))
    pivot_op = pivot.AddTranslateOp(opSuffix="pivot")
    pivot_op.Set(Gf.Vec3d(1, 0, 0))
    pivot.AddRotateZOp().Set(180.0)
    pivot.AddTranslateOp(opSuffix="pivot", isInverseOp=True)
    stage.Save()
    return path


def write_meshes(folder: Path) -> Path:
    """A Z-up metre stage of polygon meshes.

    /World
      Prism     Mesh, label "prism": the pentagon PENTAGON_XY extruded z 0 .. 1: two pentagons
                and five quads (7 faces, counts 5, 5, 4, 4, 4, 4, 4)
      Flipped   Mesh, label "flipped", orientation leftHanded: a unit cube [3, 4]^3 whose quads
                are listed clockwise seen from outside (correct for leftHanded)
      Floor     Mesh, label "floor": one quad (-5, -4, 0) .. (6, 3, 0)
    """
    path = folder / "meshes.usda"
    stage, _ = _new_stage(path, "Z", 1.0)
    n = len(PENTAGON_XY)
    points = [(x, y, 0.0) for x, y in PENTAGON_XY] + [(x, y, 1.0) for x, y in PENTAGON_XY]
    faces = [list(reversed(range(n))), [n + i for i in range(n)]]  # bottom faces -z, top +z
    faces += [[i, (i + 1) % n, n + (i + 1) % n, n + i] for i in range(n)]  # sides face out
    prism = UsdGeom.Mesh.Define(stage, "/World/Prism")
    prism.CreatePointsAttr(points)
    prism.CreateFaceVertexCountsAttr([len(f) for f in faces])
    prism.CreateFaceVertexIndicesAttr([i for f in faces for i in f])
    label(prism.GetPrim(), "prism")

    flipped = box_mesh(stage, "/World/Flipped", (3, 3, 3), (4, 4, 4))
    indices = list(flipped.GetFaceVertexIndicesAttr().Get())
    quads = [indices[i:i + 4][::-1] for i in range(0, len(indices), 4)]
    flipped.GetFaceVertexIndicesAttr().Set([i for q in quads for i in q])
    flipped.CreateOrientationAttr(UsdGeom.Tokens.leftHanded)
    label(flipped.GetPrim(), "flipped")

    floor = UsdGeom.Mesh.Define(stage, "/World/Floor")
    floor.CreatePointsAttr([(-5, -4, 0), (6, -4, 0), (6, 3, 0), (-5, 3, 0)])
    floor.CreateFaceVertexCountsAttr([4])
    floor.CreateFaceVertexIndicesAttr([0, 1, 2, 3])
    label(floor.GetPrim(), "floor")
    stage.Save()
    return path


def write_instanced(folder: Path) -> Path:
    """A Z-up metre stage referencing an asset file three times, twice as instanceable prims.

    chair_asset.usda, defaultPrim /Chair (label "chair"):
      Seat      Cube size 2, translate (0, 0, 0.45), scale (0.25, 0.25, 0.05)
      Back      Cube size 2, translate (0, 0.2, 0.7), scale (0.25, 0.05, 0.2)
      Helper    Cube size 2, purpose guide (not geometry)
      Hidden    Cube size 2, invisible (not geometry)
    lamp_asset.usda, defaultPrim /Lamp (no label on the root):
      Shade     Sphere radius 0.2, translate (0, 0, 1.5), label "lamp" (a label inside the prototype)
      Stand     Cylinder radius 0.02, height 1.5, translate (0, 0, 0.75), unlabeled
    instanced_home.usda:
      /World/Chair_0   references chair_asset, instanceable, translate (1, 0, 0)
      /World/Chair_1   references chair_asset, instanceable, translate (3, 0, 0), rotateZ 90
      /World/Chair_2   references chair_asset, not instanceable, translate (0, 5, 0)
      /World/Lamp_0    references lamp_asset, instanceable, translate (-2, -2, 0)
      /World/Lamp_1    references lamp_asset, instanceable, translate (-4, -2, 0)
    """
    chair_path = folder / "chair_asset.usda"
    asset, chair = _new_stage(chair_path, "Z", 1.0)
    asset.RemovePrim("/World")
    chair = UsdGeom.Xform.Define(asset, "/Chair").GetPrim()
    asset.SetDefaultPrim(chair)
    label(chair, "chair")
    seat = UsdGeom.Cube.Define(asset, "/Chair/Seat")
    seat.CreateSizeAttr(2.0)
    seat.AddTranslateOp().Set(Gf.Vec3d(0, 0, 0.45))
    seat.AddScaleOp().Set(Gf.Vec3f(0.25, 0.25, 0.05))
    back = UsdGeom.Cube.Define(asset, "/Chair/Back")
    back.CreateSizeAttr(2.0)
    back.AddTranslateOp().Set(Gf.Vec3d(0, 0.2, 0.7))
    back.AddScaleOp().Set(Gf.Vec3f(0.25, 0.05, 0.2))
    helper = UsdGeom.Cube.Define(asset, "/Chair/Helper")
    helper.CreateSizeAttr(2.0)
    helper.CreatePurposeAttr(UsdGeom.Tokens.guide)
    hidden = UsdGeom.Cube.Define(asset, "/Chair/Hidden")
    hidden.CreateSizeAttr(2.0)
    hidden.CreateVisibilityAttr(UsdGeom.Tokens.invisible)
    asset.Save()

    lamp_path = folder / "lamp_asset.usda"
    asset, _ = _new_stage(lamp_path, "Z", 1.0)
    asset.RemovePrim("/World")
    lamp = UsdGeom.Xform.Define(asset, "/Lamp").GetPrim()
    asset.SetDefaultPrim(lamp)
    shade = UsdGeom.Sphere.Define(asset, "/Lamp/Shade")
    shade.CreateRadiusAttr(0.2)
    shade.AddTranslateOp().Set(Gf.Vec3d(0, 0, 1.5))
    label(shade.GetPrim(), "lamp")
    stand = UsdGeom.Cylinder.Define(asset, "/Lamp/Stand")
    stand.CreateRadiusAttr(0.02)
    stand.CreateHeightAttr(1.5)
    stand.AddTranslateOp().Set(Gf.Vec3d(0, 0, 0.75))
    asset.Save()

    path = folder / "instanced_home.usda"
    stage, _ = _new_stage(path, "Z", 1.0)
    placements = [
        ("/World/Chair_0", chair_path, True, (1, 0, 0), None),
        ("/World/Chair_1", chair_path, True, (3, 0, 0), 90.0),
        ("/World/Chair_2", chair_path, False, (0, 5, 0), None),
        ("/World/Lamp_0", lamp_path, True, (-2, -2, 0), None),
        ("/World/Lamp_1", lamp_path, True, (-4, -2, 0), None),
    ]
    for prim_path, asset_path, instanceable, translate, rotate_z in placements:
        xform = UsdGeom.Xform.Define(stage, prim_path)
        xform.GetPrim().GetReferences().AddReference(asset_path.name)  # relative, as tools write
        xform.AddTranslateOp().Set(Gf.Vec3d(*translate))
        if rotate_z is not None:
            xform.AddRotateZOp().Set(rotate_z)
        xform.GetPrim().SetInstanceable(instanceable)
    stage.Save()
    return path


def write_visibility(folder: Path) -> Path:
    """A Z-up metre stage of unit cubes (size 1) that are, or are not, geometry.

    /World
      Seen           Cube, label "seen"                                   geometry
      HiddenGroup    Xform, invisible
        Child        Cube, label "hidden_child"                           not (inherited)
      Guide          Cube, purpose guide, label "guide"                   not
      Proxy          Cube, purpose proxy, label "proxy"                   not
      GuideGroup     Xform, purpose guide
        Inherits     Cube, no purpose of its own, label "guide_child"     not (inherited)
        Render       Cube, purpose render, label "render_child"           geometry (its own)
      RenderCube     Cube, purpose render, translate (5, 0, 0)            geometry, unlabeled
    """
    path = folder / "visibility.usda"
    stage, _ = _new_stage(path, "Z", 1.0)

    def cube(prim_path: str, name: str | None, purpose: str | None = None) -> UsdGeom.Cube:
        c = UsdGeom.Cube.Define(stage, prim_path)
        c.CreateSizeAttr(1.0)
        if purpose:
            c.CreatePurposeAttr(purpose)
        if name:
            label(c.GetPrim(), name)
        return c

    cube("/World/Seen", "seen")
    hidden = UsdGeom.Xform.Define(stage, "/World/HiddenGroup")
    hidden.CreateVisibilityAttr(UsdGeom.Tokens.invisible)
    cube("/World/HiddenGroup/Child", "hidden_child")
    cube("/World/Guide", "guide", UsdGeom.Tokens.guide)
    cube("/World/Proxy", "proxy", UsdGeom.Tokens.proxy)
    group = UsdGeom.Xform.Define(stage, "/World/GuideGroup")
    group.CreatePurposeAttr(UsdGeom.Tokens.guide)
    cube("/World/GuideGroup/Inherits", "guide_child")
    cube("/World/GuideGroup/Render", "render_child", UsdGeom.Tokens.render)
    cube("/World/RenderCube", None, UsdGeom.Tokens.render).AddTranslateOp().Set(Gf.Vec3d(5, 0, 0))
    stage.Save()
    return path


def write_taxonomies(folder: Path) -> Path:
    """A Z-up metre stage labelled in two taxonomies.

    /World
      Couch    Cube size 1, labels class "couch" and coarse "furniture"
      Cup      Cube size 0.1, translate (2, 0, 0), labels class "cup" and coarse "tableware"
      Tv       Cube size 1, translate (0, 3, 0), old Isaac labels class "tv" and coarse "furniture"
    """
    path = folder / "taxonomies.usda"
    stage, _ = _new_stage(path, "Z", 1.0)
    couch = UsdGeom.Cube.Define(stage, "/World/Couch")
    couch.CreateSizeAttr(1.0)
    label(couch.GetPrim(), "couch")
    label(couch.GetPrim(), "furniture", taxonomy="coarse")
    cup = UsdGeom.Cube.Define(stage, "/World/Cup")
    cup.CreateSizeAttr(0.1)
    cup.AddTranslateOp().Set(Gf.Vec3d(2, 0, 0))
    label(cup.GetPrim(), "cup")
    label(cup.GetPrim(), "tableware", taxonomy="coarse")
    tv = UsdGeom.Cube.Define(stage, "/World/Tv")
    tv.CreateSizeAttr(1.0)
    tv.AddTranslateOp().Set(Gf.Vec3d(0, 3, 0))
    old_isaac_label(tv.GetPrim(), "tv", instance="Semantics")
    old_isaac_label(tv.GetPrim(), "furniture", taxonomy="coarse", instance="Semantics_1")
    stage.Save()
    return path


def write_metadata(folder: Path) -> Path:
    """A Z-up metre stage carrying the vilabot:* schema.

    /World                 vilabot:human_anchors [(1, 2, 0.5, 0), (3, 4, -1, 1)],
                           vilabot:robot_start_region [(-1, -1), (2, 1.5)],
                           vilabot:rooms ["kitchen", "living_room"]
      Counter    box Mesh (0, 0, 0) .. (1.8, 0.6, 0.9), label "counter",
                 vilabot:viewpoints [(0.9, 1.2, -1.5708), (2.5, 0.3, 3.1416)]
      Apple      Sphere radius 0.04 at (0.5, 0.3, 0.94), label "apple",
                 vilabot:on_receptacle "/World/Counter"
      Person     Capsule radius 0.2, height 1.3 at (3, 3, 0.85), label "person",
                 vilabot:activity "cooking", vilabot:posture "standing", vilabot:room "kitchen"
    """
    path = folder / "metadata.usda"
    stage, world = _new_stage(path, "Z", 1.0)
    world.CreateAttribute("vilabot:human_anchors", Sdf.ValueTypeNames.Float4Array).Set(
        Vt.Vec4fArray([Gf.Vec4f(1, 2, 0.5, 0), Gf.Vec4f(3, 4, -1, 1)]))
    world.CreateAttribute("vilabot:robot_start_region", Sdf.ValueTypeNames.Float2Array).Set(
        Vt.Vec2fArray([Gf.Vec2f(-1, -1), Gf.Vec2f(2, 1.5)]))
    world.CreateAttribute("vilabot:rooms", Sdf.ValueTypeNames.StringArray).Set(["kitchen", "living_room"])
    counter = box_mesh(stage, "/World/Counter", (0, 0, 0), (1.8, 0.6, 0.9))
    label(counter.GetPrim(), "counter")
    counter.GetPrim().CreateAttribute("vilabot:viewpoints", Sdf.ValueTypeNames.Float3Array).Set(
        Vt.Vec3fArray([Gf.Vec3f(0.9, 1.2, -1.5708), Gf.Vec3f(2.5, 0.3, 3.1416)]))
    apple = UsdGeom.Sphere.Define(stage, "/World/Apple")
    apple.CreateRadiusAttr(0.04)
    apple.AddTranslateOp().Set(Gf.Vec3d(0.5, 0.3, 0.94))
    label(apple.GetPrim(), "apple")
    apple.GetPrim().CreateAttribute("vilabot:on_receptacle", Sdf.ValueTypeNames.String).Set(
        "/World/Counter")
    person = UsdGeom.Capsule.Define(stage, "/World/Person")
    person.CreateRadiusAttr(0.2)
    person.CreateHeightAttr(1.3)
    person.AddTranslateOp().Set(Gf.Vec3d(3, 3, 0.85))
    label(person.GetPrim(), "person")
    for key, value in (("activity", "cooking"), ("posture", "standing"), ("room", "kitchen")):
        person.GetPrim().CreateAttribute(f"vilabot:{key}", Sdf.ValueTypeNames.String).Set(value)
    stage.Save()
    return path


def write_newer_gprims(folder: Path) -> Path:
    """A Z-up metre stage of the newer gprim schemas (USD 24+), each at the origin.

    /World
      Tapered   Cylinder_1 radiusBottom 1, radiusTop 0.5, height 2, label "tapered"
      Pill      Capsule_1 radiusBottom 0.5, radiusTop 0.25, height 2, axis X, label "pill"
      Sheet     Plane width 2, length 4, axis X, translate (5, 0, 0), label "sheet"
    """
    path = folder / "newer_gprims.usda"
    stage, _ = _new_stage(path, "Z", 1.0)
    tapered = UsdGeom.Cylinder_1.Define(stage, "/World/Tapered")
    tapered.CreateRadiusBottomAttr(1.0)
    tapered.CreateRadiusTopAttr(0.5)
    tapered.CreateHeightAttr(2.0)
    label(tapered.GetPrim(), "tapered")
    pill = UsdGeom.Capsule_1.Define(stage, "/World/Pill")
    pill.CreateRadiusBottomAttr(0.5)
    pill.CreateRadiusTopAttr(0.25)
    pill.CreateHeightAttr(2.0)
    pill.CreateAxisAttr(UsdGeom.Tokens.x)
    label(pill.GetPrim(), "pill")
    sheet = UsdGeom.Plane.Define(stage, "/World/Sheet")
    sheet.CreateWidthAttr(2.0)
    sheet.CreateLengthAttr(4.0)
    sheet.CreateAxisAttr(UsdGeom.Tokens.x)
    sheet.AddTranslateOp().Set(Gf.Vec3d(5, 0, 0))
    label(sheet.GetPrim(), "sheet")
    stage.Save()
    return path


def write_point_instancer(folder: Path) -> Path:
    """A Z-up metre stage with a PointInstancer (as scattering tools write them).

    /World
      Scatter        PointInstancer, translate (10, 0, 0)
        Prototypes   Scope (drawn only where the instancer places it)
          Crate      Cube size 2, scale (0.5, 0.5, 0.5), label "crate"
          Ball       Sphere radius 0.25, translate (0, 0, 0.25), no label
        protoIndices [0, 1, 0, 0]
        positions    [(0, 0, 0.5), (2, 0, 0), (4, 0, 0.5), (6, 0, 0.5)]
        orientations [identity, identity, 90 degrees about Z, identity]
        scales       [(1, 1, 1), (1, 1, 1), (2, 1, 1), (1, 1, 1)]
        invisibleIds [3]
      Rocks          PointInstancer, label "rock"; prototype Rock: Cube size 0.2, no label
        protoIndices [0, 0], positions [(0, 5, 0.1), (1, 5, 0.1)]
    """
    path = folder / "point_instancer.usda"
    stage, _ = _new_stage(path, "Z", 1.0)
    scatter = UsdGeom.PointInstancer.Define(stage, "/World/Scatter")
    scatter.AddTranslateOp().Set(Gf.Vec3d(10, 0, 0))
    UsdGeom.Scope.Define(stage, "/World/Scatter/Prototypes")
    crate = UsdGeom.Cube.Define(stage, "/World/Scatter/Prototypes/Crate")
    crate.CreateSizeAttr(2.0)
    crate.AddScaleOp().Set(Gf.Vec3f(0.5, 0.5, 0.5))
    label(crate.GetPrim(), "crate")
    ball = UsdGeom.Sphere.Define(stage, "/World/Scatter/Prototypes/Ball")
    ball.CreateRadiusAttr(0.25)
    ball.AddTranslateOp().Set(Gf.Vec3d(0, 0, 0.25))
    scatter.CreatePrototypesRel().SetTargets([crate.GetPath(), ball.GetPath()])
    scatter.CreateProtoIndicesAttr([0, 1, 0, 0])
    scatter.CreatePositionsAttr([(0, 0, 0.5), (2, 0, 0), (4, 0, 0.5), (6, 0, 0.5)])
    half = math.sqrt(0.5)
    scatter.CreateOrientationsAttr(Vt.QuathArray([
        Gf.Quath(1, 0, 0, 0), Gf.Quath(1, 0, 0, 0), Gf.Quath(half, 0, 0, half), Gf.Quath(1, 0, 0, 0)]))
    scatter.CreateScalesAttr([(1, 1, 1), (1, 1, 1), (2, 1, 1), (1, 1, 1)])
    scatter.InvisIds([3], Usd.TimeCode.Default())

    rocks = UsdGeom.PointInstancer.Define(stage, "/World/Rocks")
    label(rocks.GetPrim(), "rock")
    rock = UsdGeom.Cube.Define(stage, "/World/Rocks/Rock")
    rock.CreateSizeAttr(0.2)
    rocks.CreatePrototypesRel().SetTargets([rock.GetPath()])
    rocks.CreateProtoIndicesAttr([0, 0])
    rocks.CreatePositionsAttr([(0, 5, 0.1), (1, 5, 0.1)])
    stage.Save()
    return path


def write_many_boxes(folder: Path, num_prims: int = 2500) -> Path:
    """A Z-up metre stage of ``num_prims`` labelled box Meshes (12 triangles each) in a grid,
    each under its own Xform: 2500 prims give 30,000 triangles, about a home's worth.

    Written as text directly (the pxr authoring API would take seconds for this many prims).
    """
    path = folder / "many_boxes.usda"
    side = math.ceil(math.sqrt(num_prims))
    points = [(x, y, z) for z in (0, 0.5) for y in (0, 0.5) for x in (0, 0.5)]
    quads = [[0, 2, 3, 1], [4, 5, 7, 6], [0, 1, 5, 4], [2, 6, 7, 3], [0, 4, 6, 2], [1, 3, 7, 5]]
    geom = (
        '        def Mesh "Geom"\n        {\n'
        f"            int[] faceVertexCounts = {[4] * 6}\n"
        f"            int[] faceVertexIndices = {[i for q in quads for i in q]}\n"
        f"            point3f[] points = [{', '.join(str(p) for p in points)}]\n"
        "        }\n"
    )
    lines = ['#usda 1.0\n(\n    defaultPrim = "World"\n    metersPerUnit = 1\n    upAxis = "Z"\n)\n',
             'def Xform "World"\n{\n']
    for i in range(num_prims):
        lines.append(
            f'    def Xform "Item_{i}" (\n        prepend apiSchemas = ["SemanticsLabelsAPI:class"]\n    )\n'
            "    {\n"
            '        token[] semantics:labels:class = ["box"]\n'
            f"        double3 xformOp:translate = ({i % side}, {i // side}, 0)\n"
            '        uniform token[] xformOpOrder = ["xformOp:translate"]\n'
            + geom + "    }\n")
    lines.append("}\n")
    path.write_text("".join(lines))
    return path


def write_stage_text(folder: Path, name: str, text: str) -> Path:
    """A .usda file from literal text (for bad inputs a pxr API would refuse to write)."""
    path = folder / name
    path.write_text(text)
    return path


def write_outside_living_room(folder: Path) -> Path:
    """A living room as another tool would write it: Y-up centimetres (metersPerUnit 0.01), its
    own labels, no viewpoints, no on_receptacle, no human anchors. Sizes are cm (x, height y,
    depth z); in world Z-up metres x stays, depth z becomes -y.

    /World/LivingRoom
      Floor            Mesh quad y = 0 over x, z -300..300, label "Floor"
      Wall_N/S/E/W     Cubes 250 high, label "wall"
      Table            Xform label "table" at (100, 0, -50): Top 120 x 4 x 80 at height 73..77
                       and four legs
      Apple            Sphere r 4 at (100, 81, -50), label "apple" (on the table)
      Couch            Xform label "couch" at (0, 0, 220): Seat 200 x 45 x 80, Back 200 x 85 x 15
      RemoteControl    Cube 5 x 2 x 18 at (40, 46, 220), label "remote_control" (on the seat)
      Shelving         Xform label "horizontal shelving" at (-250, 0, -150): three boards 100 x
                       2 x 35 at heights 40, 80, 120 and two sides
      Chair_1, _2      Xform label "chair": Seat 45 x 46 x 45, Back 45 x 90 x 5
      Person           Capsule axis Y, r 20, height 130 at (-120, 85, 80), label "woman"
    """
    path = folder / "outside_living_room.usda"
    stage, _ = _new_stage(path, "Y", 0.01)

    def box(prim_path, size, centre, name=None):
        cube = UsdGeom.Cube.Define(stage, prim_path)
        cube.CreateSizeAttr(1.0)
        cube.AddTranslateOp().Set(Gf.Vec3d(*centre))
        cube.AddScaleOp().Set(Gf.Vec3f(*size))
        if name:
            label(cube.GetPrim(), name)
        return cube

    def group(prim_path, name, origin):
        xform = UsdGeom.Xform.Define(stage, prim_path)
        xform.AddTranslateOp().Set(Gf.Vec3d(*origin))
        label(xform.GetPrim(), name)

    room = "/World/LivingRoom"
    UsdGeom.Xform.Define(stage, room)
    floor = UsdGeom.Mesh.Define(stage, f"{room}/Floor")
    floor.CreatePointsAttr([(-300, 0, -300), (300, 0, -300), (300, 0, 300), (-300, 0, 300)])
    floor.CreateFaceVertexCountsAttr([4])
    floor.CreateFaceVertexIndicesAttr([0, 3, 2, 1])  # faces +y (up) in a right-handed Y-up stage
    label(floor.GetPrim(), "Floor")
    for name, size, centre in (("Wall_N", (600, 250, 10), (0, 125, -305)), ("Wall_S", (600, 250, 10), (0, 125, 305)),
                               ("Wall_E", (10, 250, 600), (305, 125, 0)), ("Wall_W", (10, 250, 600), (-305, 125, 0))):
        box(f"{room}/{name}", size, centre, "wall")
    group(f"{room}/Table", "table", (100, 0, -50))
    box(f"{room}/Table/Top", (120, 4, 80), (0, 75, 0))
    for k, (x, z) in enumerate(((-55, -35), (55, -35), (-55, 35), (55, 35))):
        box(f"{room}/Table/Leg_{k}", (4, 73, 4), (x, 36.5, z))
    apple = UsdGeom.Sphere.Define(stage, f"{room}/Apple")
    apple.CreateRadiusAttr(4.0)
    apple.AddTranslateOp().Set(Gf.Vec3d(100, 81, -50))
    label(apple.GetPrim(), "apple")
    group(f"{room}/Couch", "couch", (0, 0, 220))
    box(f"{room}/Couch/Seat", (200, 45, 80), (0, 22.5, -7.5))
    box(f"{room}/Couch/Back", (200, 85, 15), (0, 42.5, 40))
    box(f"{room}/RemoteControl", (5, 2, 18), (40, 46, 210), "remote_control")
    group(f"{room}/Shelving", "horizontal shelving", (-250, 0, -150))
    for k, height in enumerate((40, 80, 120)):
        box(f"{room}/Shelving/Board_{k}", (100, 2, 35), (0, height, 0))
    for k, x in enumerate((-51, 51)):
        box(f"{room}/Shelving/Side_{k}", (2, 130, 35), (x, 65, 0))
    for k, (x, z) in enumerate(((30, -120), (170, -120))):
        group(f"{room}/Chair_{k + 1}", "chair", (x, 0, z))
        box(f"{room}/Chair_{k + 1}/Seat", (45, 4, 45), (0, 44, 0))
        box(f"{room}/Chair_{k + 1}/Back", (45, 46, 4), (0, 69, -22))
        for j, (lx, lz) in enumerate(((-20, -20), (20, -20), (-20, 20), (20, 20))):
            box(f"{room}/Chair_{k + 1}/Leg_{j}", (3, 42, 3), (lx, 21, lz))
    person = UsdGeom.Capsule.Define(stage, f"{room}/Person")
    person.CreateAxisAttr(UsdGeom.Tokens.y)
    person.CreateRadiusAttr(20.0)
    person.CreateHeightAttr(130.0)
    person.AddTranslateOp().Set(Gf.Vec3d(-120, 85, 80))
    label(person.GetPrim(), "woman")
    stage.Save()
    return path
