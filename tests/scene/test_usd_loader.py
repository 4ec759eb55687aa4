"""The USD loader on stages written the way other tools write them.

Every expected bounding box is worked out by hand in the comments next to it, from the prim
layout in usd_fixtures.py. Round gprims are tessellated with vertices on the quarter turns, so
their unrotated boxes are exact.
"""

from __future__ import annotations

import json

import numpy as np
import pytest
from pxr import Gf, Usd, UsdGeom
from usd_fixtures import (
    write_foreign_home,
    write_instanced,
    write_many_boxes,
    write_meshes,
    write_metadata,
    write_newer_gprims,
    write_point_instancer,
    write_stage_text,
    write_taxonomies,
    write_transform_ops,
    write_visibility,
)

from vilabot_warp.cli import main
from vilabot_warp.conventions import UNLABELED_CLASS_ID
from vilabot_warp.scene.catalog import CLASS_ID, CLASS_NAMES
from vilabot_warp.scene.usd_gprims import SEGMENTS
from vilabot_warp.scene.usd_loader import fan_triangulate, load_stage

S = SEGMENTS
#: Triangles of the tessellated gprims (S steps around the axis):
#: a profile of K points (2 poles + K - 2 rings) gives 2 fans of S plus (K - 3) bands of 2 S.
SPHERE_TRIS = 2 * S + (S // 2 - 2) * 2 * S  # S/2 + 1 profile points
CYLINDER_TRIS = 2 * S + 1 * 2 * S  # 4 profile points: bottom pole, 2 rims, top pole
CONE_TRIS = 2 * S  # 3 profile points: pole, rim, apex
CAPSULE_TRIS = 2 * S + (2 * (S // 4 + 1) - 3) * 2 * S  # two quarter arcs of S/4 + 1 points
BOX_TRIS = 12


def by_prim(geometry):
    return {i.prim: i for i in geometry.instances}


def assert_box(instance, lo, hi, atol=1e-5):
    np.testing.assert_allclose(instance.aabb_min, lo, atol=atol, err_msg=instance.prim)
    np.testing.assert_allclose(instance.aabb_max, hi, atol=atol, err_msg=instance.prim)


def signed_volume(geometry, instance_id):
    """Sum of v0 . (v1 x v2) / 6 over an instance's triangles: the enclosed volume, positive
    when every triangle is counter-clockwise seen from outside."""
    v = geometry.vertices_w[geometry.triangles[geometry.face_instance == instance_id]].astype(np.float64)
    return float(np.einsum("ij,ij->i", v[:, 0], np.cross(v[:, 1], v[:, 2])).sum() / 6.0)


# ------------------------------------------------------------------------- frames and units


def test_y_up_centimetre_stage_lands_in_z_up_metres(tmp_path):
    g = load_stage(write_foreign_home(tmp_path))
    assert (g.up_axis, g.meters_per_unit) == ("Y", 0.01)
    inst = by_prim(g)
    # Every box below: first in the file's Y-up centimetres, then (x, y, z) -> (x, -z, y) x 0.01.
    # Table = Top + Leg, one instance (the label is on the parent Xform).
    #   Top: cube [-1, 1]^3 scaled (60, 2, 40) -> x +-60, y +-2, z +-40; + (0, 75, 0) -> y 73..77;
    #        + table (100, 0, -200) -> x 40..160, y 73..77, z -240..-160.
    #   Leg: cylinder axis y, r 3, h 73 at (55, 36.5, 35) -> x 52..58, y 0..73, z 32..38;
    #        + table -> x 152..158, y 0..73, z -168..-162.
    #   union: x 40..160, y 0..77, z -240..-160 -> X 0.4..1.6, Y 1.6..2.4, Z 0..0.77.
    assert_box(inst["/World/Table"], [0.4, 1.6, 0.0], [1.6, 2.4, 0.77])
    # Bowl (own label, nearer than the table's): r 5 at (-30, 82, 0) + (100, 0, -200)
    #   -> x 65..75, y 77..87, z -205..-195 -> X 0.65..0.75, Y 1.95..2.05, Z 0.77..0.87.
    assert_box(inst["/World/Table/Bowl"], [0.65, 1.95, 0.77], [0.75, 2.05, 0.87])
    # Apple: r 4 at (100, 81, -200) -> x 96..104, y 77..85, z -204..-196
    #   -> X 0.96..1.04, Y 1.96..2.04, Z 0.77..0.85.
    assert_box(inst["/World/Apple"], [0.96, 1.96, 0.77], [1.04, 2.04, 0.85])
    # Cabinet: scale (10, 50, 20) -> x +-10, y +-50, z +-20; rotateY 90 swaps x and z extents
    #   -> x +-20, z +-10; + (0, 50, 0) -> y 0..100 -> X -0.2..0.2, Y -0.1..0.1, Z 0..1.
    assert_box(inst["/World/Cabinet"], [-0.2, -0.1, 0.0], [0.2, 0.1, 1.0])
    # Cone: axis y, r 10, h 40 at (-100, 20, 0) -> x -110..-90, y 0..40, z -10..10
    #   -> X -1.1..-0.9, Y -0.1..0.1, Z 0..0.4.
    assert_box(inst["/World/Cone"], [-1.1, -0.1, 0.0], [-0.9, 0.1, 0.4])
    # Pillar: capsule axis y, r 5, cylinder part 100 at (300, 60, 0): y 60 - 50 - 5 .. 60 + 50 + 5
    #   = 5..115, x 295..305, z -5..5 -> X 2.95..3.05, Y -0.05..0.05, Z 0.05..1.15.
    assert_box(inst["/World/Pillar"], [2.95, -0.05, 0.05], [3.05, 0.05, 1.15])


def test_y_up_conversion_is_a_rotation_not_a_mirror(tmp_path):
    g = load_stage(write_foreign_home(tmp_path))
    # The rug faces +y in the Y-up file; after the conversion it must face +Z (a mirror would
    # turn it to -Z), and it lies in the Z = 0 plane over X, Y -0.5..0.5 (x, z +-50 cm).
    rug = g.face_class == UNLABELED_CLASS_ID
    assert rug.sum() == 2
    v = g.vertices_w[g.triangles[rug]].astype(np.float64)
    normals = np.cross(v[:, 1] - v[:, 0], v[:, 2] - v[:, 0])
    assert (normals[:, 2] > 0).all() and np.allclose(normals[:, :2], 0)
    np.testing.assert_allclose(v.reshape(-1, 3).min(axis=0), [-0.5, -0.5, 0.0], atol=1e-6)
    np.testing.assert_allclose(v.reshape(-1, 3).max(axis=0), [0.5, 0.5, 0.0], atol=1e-6)
    # The cone's apex (+height/2 along its axis, y in the file) is up: one vertex at Z = 0.4,
    # above the centre of the base (X -1.0, Y 0).
    cone = g.vertices_w[np.unique(g.triangles[g.face_instance == by_prim(g)["/World/Cone"].id])]
    top = cone[cone[:, 2] > 0.4 - 1e-6]
    np.testing.assert_allclose(top, [[-1.0, 0.0, 0.4]], atol=1e-6)


def test_triangle_counts_and_classes(tmp_path):
    g = load_stage(write_foreign_home(tmp_path))
    # Top 12 + Leg (cylinder) + Bowl, Apple (spheres) + Cabinet 12 + Rug quad 2 + Cone + Pillar.
    expected = BOX_TRIS + CYLINDER_TRIS + 2 * SPHERE_TRIS + BOX_TRIS + 2 + CONE_TRIS + CAPSULE_TRIS
    assert g.num_triangles == expected == len(g.face_class) == len(g.face_instance)
    inst = by_prim(g)
    # Instance ids follow the traversal: Table, its child Bowl, Apple, Cabinet, Cone, Pillar.
    assert [i.prim for i in g.instances] == [
        "/World/Table", "/World/Table/Bowl", "/World/Apple", "/World/Cabinet", "/World/Cone",
        "/World/Pillar"]
    assert [i.id for i in g.instances] == [1, 2, 3, 4, 5, 6]
    table = inst["/World/Table"]
    assert (g.face_instance == table.id).sum() == BOX_TRIS + CYLINDER_TRIS
    assert (g.face_instance == inst["/World/Table/Bowl"].id).sum() == SPHERE_TRIS
    # Catalogue classes keep the catalogue's ids; the two unknown labels are appended in the
    # order first seen.
    assert g.class_names[: len(CLASS_NAMES)] == CLASS_NAMES
    assert g.class_names[len(CLASS_NAMES):] == ("traffic_cone", "pillar")
    assert table.class_id == CLASS_ID["dining_table"] and table.class_name == "dining_table"
    assert inst["/World/Apple"].class_id == CLASS_ID["apple"]  # old Isaac semantic attributes
    assert inst["/World/Cone"].class_id == len(CLASS_NAMES)
    assert inst["/World/Pillar"].class_id == len(CLASS_NAMES) + 1
    for i in g.instances:
        faces = g.face_instance == i.id
        assert (g.face_class[faces] == i.class_id).all()
    # The rug has no label anywhere above it: class unlabeled, instance 0.
    unlabeled = g.face_instance == 0
    assert unlabeled.sum() == 2 and (g.face_class[unlabeled] == UNLABELED_CLASS_ID).all()
    # No floor class: robots start anywhere over the whole scene's footprint: X from the cone's
    # -1.1 to the pillar's 3.05, Y from the rug's -0.5 to the table's 2.4.
    np.testing.assert_allclose(g.robot_start_region_w, [[-1.1, -0.5], [3.05, 2.4]], atol=1e-6)
    assert g.vertices_w.dtype == np.float32 and g.triangles.dtype == np.int32


def test_every_xform_op_kind(tmp_path):
    g = load_stage(write_transform_ops(tmp_path))
    inst = by_prim(g)
    # Each Cube is size 2 ([-1, 1]^3); ops apply to points last-to-first (scale, then rotate,
    # then translate).
    # Nested: Box scale (1, 2, 3) -> [-1,1]x[-2,2]x[-3,3], + (1, 0, 0) -> x 0..2;
    #   Inner rotateZ 90: (x, y, z) -> (-y, x, z) -> x -2..2, y 0..2, z -3..3;
    #   Outer scale 2 -> x -4..4, y 0..4, z -6..6, + (10, 0, 0) -> x 6..14.
    assert_box(inst["/World/Outer"], [6, 0, -6], [14, 4, 6])
    # rotateXYZ (90, 0, 90): X first, (x, y, z) -> (x, -z, y); then Z, (x, y, z) -> (-y, x, z);
    #   together (x, y, z) -> (z, x, y): half sizes (1, 2, 3) -> (3, 1, 2), centre (0, 0, 10).
    assert_box(inst["/World/XYZ"], [-3, -1, 8], [3, 1, 12])
    # rotateZYX (90, 0, 90): Z first, (x, y, z) -> (-y, x, z); then X -> (-y, -z, x):
    #   half sizes -> (2, 3, 1), centre (0, 10, 0).
    assert_box(inst["/World/ZYX"], [-2, 7, -1], [2, 13, 1])
    # orient (cos 45, 0, 0, sin 45) is 90 degrees about Z: half sizes (1, 2, 3) -> (2, 1, 3),
    #   centre (10, 10, 0).
    assert_box(inst["/World/Orient"], [8, 9, -3], [12, 11, 3])
    # transform: uniform scale 2 -> [-2, 2]^3, translate (0, 0, 5) -> z 3..7.
    assert_box(inst["/World/Matrix"], [-2, -2, 3], [2, 2, 7])
    # Mirror: scale (-1, 2, 3) -> x -1..1 (mirrored), y -2..2, z -3..3, + (-10, 0, 0).
    assert_box(inst["/World/Mirror"], [-11, -2, -3], [-9, 2, 3])
    # Pivot: p -> T (P (Rz180 (P^-1 p))): x - 1 -> -2..0; rotate 180 -> x 0..2, y -1..1;
    #   x + 1 -> 1..3; y - 10 -> -11..-9.
    assert_box(inst["/World/Pivot"], [1, -11, -1], [3, -9, 1])


@pytest.mark.parametrize("write", [write_foreign_home, write_transform_ops, write_instanced,
                                   write_visibility, write_newer_gprims, write_meshes])
def test_boxes_agree_with_usd_bbox_cache(tmp_path, write):
    # An independent reference: USD's own world bounds (extents through the same transforms),
    # in the stage's units and up axis, converted here by hand. Every shape in these stages is
    # unrotated or turned by quarter turns, so its box is exact both ways.
    path = write(tmp_path)
    stage = Usd.Stage.Open(str(path))
    cache = UsdGeom.BBoxCache(Usd.TimeCode.Default(), [UsdGeom.Tokens.default_, UsdGeom.Tokens.render])
    up_y = UsdGeom.GetStageUpAxis(stage) == UsdGeom.Tokens.y
    scale = UsdGeom.GetStageMetersPerUnit(stage)
    g = load_stage(path)
    paths = [i.prim for i in g.instances]
    for instance in g.instances:
        # The union of the gprims under this instance that no nearer label claims.
        nested = [p for p in paths if p.startswith(instance.prim + "/")]
        box = Gf.Range3d()
        prims = Usd.PrimRange(stage.GetPrimAtPath(instance.prim),
                              Usd.TraverseInstanceProxies(Usd.PrimDefaultPredicate))
        for prim in prims:
            path_text = str(prim.GetPath())
            if not prim.IsA(UsdGeom.Gprim) or any(path_text.startswith(p) for p in nested):
                continue
            imageable = UsdGeom.Imageable(prim)  # USD's own verdicts on what is geometry
            if (imageable.ComputeVisibility() == UsdGeom.Tokens.invisible
                    or imageable.ComputePurpose() in (UsdGeom.Tokens.guide, UsdGeom.Tokens.proxy)):
                continue
            box.UnionWith(cache.ComputeWorldBound(prim).ComputeAlignedRange())
        lo, hi = np.array(box.GetMin()), np.array(box.GetMax())
        if up_y:  # (x, y, z) -> (x, -z, y): -z swaps the ends of the z range
            lo, hi = np.array([lo[0], -hi[2], lo[1]]), np.array([hi[0], -lo[2], hi[1]])
        assert_box(instance, lo * scale, hi * scale)


def test_winding_stays_outward_under_mirrors_and_left_handed_meshes(tmp_path):
    ops = load_stage(write_transform_ops(tmp_path))
    inst = by_prim(ops)
    # Box volumes (2 x 2 x 2 cube times the scale factors): positive means outward winding.
    assert signed_volume(ops, inst["/World/Mirror"].id) == pytest.approx(8 * 1 * 2 * 3)
    assert signed_volume(ops, inst["/World/XYZ"].id) == pytest.approx(8 * 6)
    assert signed_volume(ops, inst["/World/Matrix"].id) == pytest.approx(8 * 8)
    assert signed_volume(ops, inst["/World/Outer"].id) == pytest.approx(8 * 6 * 2**3)
    meshes = load_stage(write_meshes(tmp_path))
    inst = by_prim(meshes)
    assert signed_volume(meshes, inst["/World/Flipped"].id) == pytest.approx(1.0)  # leftHanded
    assert signed_volume(meshes, inst["/World/Prism"].id) == pytest.approx(3.0)  # area 3 x 1


def test_gprim_volumes_approach_the_analytic_ones(tmp_path):
    g = load_stage(write_foreign_home(tmp_path))
    inst = by_prim(g)
    # Inscribed tessellations: a little under the analytic volume, never over, all outward.
    # Apple: sphere r 0.04 m; Cone: r 0.1, h 0.4; Pillar: capsule r 0.05, cylinder 1.0.
    cases = {
        "/World/Apple": 4 / 3 * np.pi * 0.04**3,
        "/World/Cone": np.pi * 0.1**2 * 0.4 / 3,
        "/World/Pillar": np.pi * 0.05**2 * 1.0 + 4 / 3 * np.pi * 0.05**3,
    }
    for prim, analytic in cases.items():
        volume = signed_volume(g, inst[prim].id)
        assert 0.95 * analytic < volume <= analytic * (1 + 1e-6), prim


def test_newer_gprim_schemas(tmp_path):
    g = load_stage(write_newer_gprims(tmp_path))
    inst = by_prim(g)
    # Cylinder_1: bottom radius 1 at z -1, top radius 0.5 at z +1 -> x, y -1..1, z -1..1; the top
    # rim stays within 0.5 of the axis.
    assert_box(inst["/World/Tapered"], [-1, -1, -1], [1, 1, 1])
    tapered = g.vertices_w[np.unique(g.triangles[g.face_instance == inst["/World/Tapered"].id])]
    assert np.abs(tapered[tapered[:, 2] > 0.999][:, :2]).max() == pytest.approx(0.5)
    # Capsule_1 along X (USD 26): a frustum from radius 0.5 at x -1 to 0.25 at x 1, closed by
    # spheres tangent to its slant. Slope s = (0.5 - 0.25) / 2 = 0.125, sec = sqrt(1 + 1/64)
    # = 1.0077822. Bottom sphere: radius 0.5 sec = 0.5038911 centred at -1 - s 0.5 = -1.0625,
    # so x from -1.5663911. Top sphere: radius 0.25 sec = 0.2519456 centred at 1 - s 0.25
    # = 0.96875, so x to 1.2206956. Across: the bigger sphere's radius, +-0.5038911.
    r = 0.5 * np.sqrt(1 + 1 / 64)
    assert_box(inst["/World/Pill"], [-1.0625 - r, -r, -r], [0.96875 + r / 2, r, r])
    # Plane, axis X: width 2 along z, length 4 along y (the schema's rule), at x = 5; faces +X.
    sheet = inst["/World/Sheet"]
    assert_box(sheet, [5, -2, -1], [5, 2, 1])
    v = g.vertices_w[g.triangles[g.face_instance == sheet.id]].astype(np.float64)
    assert (np.cross(v[:, 1] - v[:, 0], v[:, 2] - v[:, 0])[:, 0] > 0).all()
    # Both closed shapes wind outward: Cylinder_1 is a frustum, pi h (R^2 + R r + r^2) / 3.
    volume = signed_volume(g, inst["/World/Tapered"].id)
    assert 0.95 * np.pi * 2 * (1 + 0.5 + 0.25) / 3 < volume < np.pi * 2 * (1 + 0.5 + 0.25) / 3
    assert signed_volume(g, inst["/World/Pill"].id) > 0


def test_polygon_meshes_are_fan_triangulated(tmp_path):
    g = load_stage(write_meshes(tmp_path))
    inst = by_prim(g)
    # Prism: 2 pentagons (3 triangles each) + 5 quads (2 each) = 16; Flipped cube 12; Floor 2.
    assert (g.face_instance == inst["/World/Prism"].id).sum() == 16
    assert (g.face_instance == inst["/World/Flipped"].id).sum() == 12
    assert g.num_triangles == 16 + 12 + 2
    assert_box(inst["/World/Prism"], [0, 0, 0], [2, 2, 1])
    assert_box(inst["/World/Flipped"], [3, 3, 3], [4, 4, 4])
    # The floor bounds the robots' start region when the stage does not say.
    np.testing.assert_allclose(g.robot_start_region_w, [[-5, -4], [6, 3]])


@pytest.mark.parametrize("sizes", [(0, 9), (3, 4), (4, 5)], ids=["mixed", "triangles", "quads"])
def test_fan_triangulate_brute_force(sizes):
    rng = np.random.default_rng(0)
    counts = rng.integers(*sizes, size=50)  # "mixed" has degenerate faces of 0, 1, 2 corners
    indices = rng.integers(0, 1000, size=int(counts.sum()))
    expected, start = [], 0
    for n in counts:
        face = indices[start:start + n]
        expected += [(face[0], face[k], face[k + 1]) for k in range(1, n - 1)]
        start += n
    np.testing.assert_array_equal(fan_triangulate(counts, indices), np.array(expected).reshape(-1, 3))


# ---------------------------------------------------------------------- composition and labels


def test_references_and_instanceable_prims(tmp_path):
    g = load_stage(write_instanced(tmp_path))
    # Chair: Seat + Back (Helper is a guide, Hidden invisible); Lamp: Shade sphere + Stand cylinder.
    assert g.num_triangles == 3 * 2 * BOX_TRIS + 2 * (SPHERE_TRIS + CYLINDER_TRIS)
    assert [(i.prim, i.class_name) for i in g.instances] == [
        ("/World/Chair_0", "chair"), ("/World/Chair_1", "chair"), ("/World/Chair_2", "chair"),
        ("/World/Lamp_0/Shade", "lamp"), ("/World/Lamp_1/Shade", "lamp")]
    inst = by_prim(g)
    # Chair local: Seat (0.25, 0.25, 0.05) half sizes at z 0.45 -> z 0.40..0.50;
    #   Back (0.25, 0.05, 0.2) at (0, 0.2, 0.7) -> y 0.15..0.25, z 0.5..0.9;
    #   union x, y -0.25..0.25, z 0.4..0.9; then each chair's placement.
    assert_box(inst["/World/Chair_0"], [0.75, -0.25, 0.4], [1.25, 0.25, 0.9])
    assert_box(inst["/World/Chair_1"], [2.75, -0.25, 0.4], [3.25, 0.25, 0.9])
    assert_box(inst["/World/Chair_2"], [-0.25, 4.75, 0.4], [0.25, 5.25, 0.9])
    # Chair_1 is turned 90 degrees about Z ((x, y) -> (-y, x)): its back (y 0.15..0.25) now lies
    # at x -0.25..-0.15 + 3 = 2.75..2.85, across y -0.25..0.25; its top edge is at z 0.9.
    chair_1 = g.vertices_w[np.unique(g.triangles[g.face_instance == inst["/World/Chair_1"].id])]
    top = chair_1[chair_1[:, 2] > 0.9 - 1e-6]
    np.testing.assert_allclose(top[:, 0].min(), 2.75, atol=1e-6)
    np.testing.assert_allclose(top[:, 0].max(), 2.85, atol=1e-6)
    # Lamp shades: r 0.2 at (0, 0, 1.5) + (-2, -2, 0) and + (-4, -2, 0).
    assert_box(inst["/World/Lamp_0/Shade"], [-2.2, -2.2, 1.3], [-1.8, -1.8, 1.7])
    assert_box(inst["/World/Lamp_1/Shade"], [-4.2, -2.2, 1.3], [-3.8, -1.8, 1.7])
    # The stands carry no label: unlabeled geometry, still there to block rays.
    assert (g.face_instance == 0).sum() == 2 * CYLINDER_TRIS


def test_point_instancer(tmp_path):
    # The reader alone: no roles (a crate offers a top surface and would become a receptacle).
    g = load_stage(write_point_instancer(tmp_path), roles=False)
    # Points 0 and 2 are crates, 1 the ball, 3 invisible; two rocks; the prototypes themselves
    # are not drawn where they stand under the instancers.
    assert g.num_triangles == 2 * BOX_TRIS + SPHERE_TRIS + 2 * BOX_TRIS
    assert [(i.prim, i.class_name) for i in g.instances] == [
        ("/World/Scatter/Prototypes/Crate[0]", "crate"), ("/World/Scatter/Prototypes/Crate[2]", "crate"),
        ("/World/Rocks", "rock")]
    crate_0, crate_2, rocks = g.instances
    # The label on the instancer: both rocks are one instance. Cube 0.2 at (0, 5, 0.1) and
    # (1, 5, 0.1) -> x -0.1..1.1, y 4.9..5.1, z 0..0.2.
    assert (g.face_instance == rocks.id).sum() == 2 * BOX_TRIS
    assert_box(rocks, [-0.1, 4.9, 0], [1.1, 5.1, 0.2])
    # Crate: cube [-1, 1]^3 scaled 0.5 -> [-0.5, 0.5]^3 (its own xform comes first);
    #   point 0 at (0, 0, 0.5) + instancer (10, 0, 0) -> x 9.5..10.5, y -0.5..0.5, z 0..1.
    assert_box(crate_0, [9.5, -0.5, 0], [10.5, 0.5, 1])
    # Point 2: scale (2, 1, 1) -> x +-1, y +-0.5; 90 degrees about Z -> x +-0.5, y +-1;
    #   at (4, 0, 0.5) + (10, 0, 0) -> x 13.5..14.5, y -1..1, z 0..1.
    #   (orientations are half floats: sqrt(1/2) is off by ~1e-4, hence the tolerance)
    assert_box(crate_2, [13.5, -1, 0], [14.5, 1, 1], atol=5e-4)
    # Point 1, the unlabeled ball: r 0.25 at (0, 0, 0.25) + (2, 0, 0) + (10, 0, 0).
    ball = g.vertices_w[np.unique(g.triangles[g.face_instance == 0])]
    np.testing.assert_allclose(ball.min(axis=0), [11.75, -0.25, 0.0], atol=1e-6)
    np.testing.assert_allclose(ball.max(axis=0), [12.25, 0.25, 0.5], atol=1e-6)
    assert signed_volume(g, crate_2.id) == pytest.approx(2.0, rel=1e-3)  # 1 m^3 crate, x2


def test_invisible_and_guide_proxy_prims_are_not_geometry(tmp_path):
    g = load_stage(write_visibility(tmp_path), roles=False)  # the reader alone, as labelled
    # Seen, GuideGroup/Render (own purpose render overrides the inherited guide), RenderCube.
    assert g.num_triangles == 3 * BOX_TRIS
    assert [i.class_name for i in g.instances] == ["seen", "render_child"]
    assert (g.face_instance == 0).sum() == BOX_TRIS  # RenderCube, unlabeled
    assert_box(by_prim(g)["/World/GuideGroup/Render"], [-0.5] * 3, [0.5] * 3)


def test_taxonomy_selection(tmp_path):
    path = write_taxonomies(tmp_path)
    by_class = load_stage(path, taxonomy="class")
    assert [(i.class_name, i.class_id) for i in by_class.instances] == [
        ("couch", CLASS_ID["couch"]), ("cup", CLASS_ID["cup"]), ("tv", CLASS_ID["tv"])]
    assert by_class.class_names == CLASS_NAMES  # nothing new
    coarse = load_stage(path, taxonomy="coarse")
    n = len(CLASS_NAMES)
    assert coarse.class_names[n:] == ("furniture", "tableware")
    assert [(i.class_name, i.class_id) for i in coarse.instances] == [
        ("furniture", n), ("tableware", n + 1), ("furniture", n)]  # the Tv by old-style labels
    # A vocabulary of our own: ids come from it, in its order.
    own = load_stage(path, taxonomy="coarse", class_names=("none", "unlabeled", "tableware"))
    assert own.class_names == ("none", "unlabeled", "tableware", "furniture")
    assert [i.class_id for i in own.instances] == [3, 2, 3]


def test_vilabot_metadata(tmp_path):
    g = load_stage(write_metadata(tmp_path))
    inst = by_prim(g)
    counter = inst["/World/Counter"]
    np.testing.assert_allclose(counter.viewpoints_w, [[0.9, 1.2, -1.5708], [2.5, 0.3, 3.1416]],
                               atol=1e-6)
    assert counter.viewpoints_w.dtype == np.float32
    assert list(counter.attributes) == ["viewpoints"]
    np.testing.assert_allclose(counter.attributes["viewpoints"], counter.viewpoints_w, atol=1e-6)
    assert inst["/World/Apple"].attributes == {"on_receptacle": "/World/Counter"}
    assert inst["/World/Apple"].viewpoints_w.shape == (0, 3)
    assert inst["/World/Person"].attributes == {
        "activity": "cooking", "posture": "standing", "room": "kitchen"}
    # Person capsule: r 0.2, cylinder 1.3 at z 0.85 -> z 0.85 -+ (0.65 + 0.2) = 0..1.7.
    assert_box(inst["/World/Person"], [2.8, 2.8, 0.0], [3.2, 3.2, 1.7])
    np.testing.assert_allclose(g.human_anchors_w, [[1, 2, 0.5, 0], [3, 4, -1, 1]])
    np.testing.assert_allclose(g.robot_start_region_w, [[-1, -1], [2, 1.5]])
    # Every root attribute, as plain values, for whoever needs the rest (rooms, room_bounds).
    assert g.attributes["rooms"] == ["kitchen", "living_room"]
    assert set(g.attributes) == {"human_anchors", "robot_start_region", "rooms"}
    # Counter box mesh as written.
    assert_box(counter, [0, 0, 0], [1.8, 0.6, 0.9])


def test_many_prims_stage_loads_every_instance(tmp_path):
    # 2500 labelled prims under 2500 Xforms, 30,000 triangles: far more prims than a generated
    # home. Load time is a benchmark figure (README), not asserted here.
    path = write_many_boxes(tmp_path, 2500)
    g = load_stage(path, taxonomy="class")
    assert g.num_triangles == 30_000 and g.num_instances == 2500
    assert_box(g.instances[-1], [49, 49, 0], [49.5, 49.5, 0.5])  # item 2499 at (49, 49)


# ---------------------------------------------------------------------------------- the CLI


def run_cli(capsys, *argv):
    status = main(["scene", "info", *map(str, argv)])
    out, err = capsys.readouterr()
    return status, out, err


def test_scene_info_json_shape(tmp_path, capsys):
    status, out, err = run_cli(capsys, write_foreign_home(tmp_path), "--json")
    assert status == 0 and err == ""
    info = json.loads(out)
    assert list(info) == ["up_axis", "meters_per_unit", "source_up_axis", "source_meters_per_unit",
                          "triangles", "summary", "instances"]
    assert (info["up_axis"], info["meters_per_unit"]) == ("Z", 1.0)
    assert (info["source_up_axis"], info["source_meters_per_unit"]) == ("Y", 0.01)
    g = load_stage(write_foreign_home(tmp_path))
    assert info["triangles"] == g.num_triangles
    # dining_table, bowl, apple, cabinet, traffic_cone, pillar: cabinet and dining_table are
    # catalogue receptacles, bowl and apple catalogue objects.
    assert info["summary"] == {"people": 0, "receptacles": 2, "objects": 2}
    assert [i["id"] for i in info["instances"]] == [1, 2, 3, 4, 5, 6]
    first = info["instances"][0]
    assert list(first) == ["id", "prim", "class", "aabb_min", "aabb_max"]
    assert (first["prim"], first["class"]) == ("/World/Table", "dining_table")
    np.testing.assert_allclose(first["aabb_min"], [0.4, 1.6, 0.0], atol=1e-5)
    np.testing.assert_allclose(first["aabb_max"], [1.6, 2.4, 0.77], atol=1e-5)


def test_scene_info_table_and_people_summary(tmp_path, capsys):
    status, out, err = run_cli(capsys, write_metadata(tmp_path))
    assert status == 0 and err == ""
    assert "1 people, 1 receptacles, 1 objects" in out
    assert "/World/Person" in out and "counter" in out
    status, out, _ = run_cli(capsys, write_metadata(tmp_path), "--json")
    assert json.loads(out)["summary"] == {"people": 1, "receptacles": 1, "objects": 1}


def test_unauthored_units_and_labels_follow_usd_fallbacks(tmp_path):
    # No upAxis, no metersPerUnit, no labels: USD's fallbacks are Y-up and centimetres, and
    # everything is unlabeled geometry. A 100-unit cube at y = 50 (resting on the Y-up ground)
    # is a 1 m cube standing on Z = 0, X, Y -0.5..0.5.
    text = ('#usda 1.0\ndef Cube "Box"\n{\n    double size = 100\n'
            '    double3 xformOp:translate = (0, 50, 0)\n'
            '    uniform token[] xformOpOrder = ["xformOp:translate"]\n}\n')
    g = load_stage(write_stage_text(tmp_path, "bare.usda", text))
    assert (g.up_axis, g.meters_per_unit) == ("Y", 0.01)
    assert g.num_instances == 0 and (g.face_class == UNLABELED_CLASS_ID).all()
    np.testing.assert_allclose(g.bounds_w()[0], [-0.5, -0.5, 0.0], atol=1e-6)
    np.testing.assert_allclose(g.bounds_w()[1], [0.5, 0.5, 1.0], atol=1e-6)


NO_GEOMETRY = '#usda 1.0\n(\n    upAxis = "Z"\n)\ndef Xform "World"\n{\n    def Xform "Empty" {}\n}\n'
NAN_POINTS = (
    '#usda 1.0\n(\n    upAxis = "Z"\n    metersPerUnit = 1\n)\ndef Xform "World"\n{\n'
    '    def Mesh "Bad"\n    {\n        int[] faceVertexCounts = [3]\n'
    '        int[] faceVertexIndices = [0, 1, 2]\n'
    '        point3f[] points = [(0, 0, 0), (1, 0, 0), (nan, 0, 0)]\n    }\n}\n'
)
BAD_INDICES = NAN_POINTS.replace("(nan, 0, 0)", "(0, 1, 0)").replace("[0, 1, 2]", "[0, 1, 7]")


@pytest.mark.parametrize(
    "make, argv, message",
    [
        (lambda d: d / "missing.usda", [], "no such file"),
        (lambda d: write_stage_text(d, "notes.txt", "hello"), [], "is not a USD file"),
        (lambda d: write_stage_text(d, "garbage.usda", "this is not usda {"), [], "cannot read"),
        (lambda d: write_stage_text(d, "truncated.usda", NAN_POINTS[:120]), [], "cannot read"),
        (lambda d: write_stage_text(d, "empty.usda", NO_GEOMETRY), [], "no geometry"),
        (lambda d: write_stage_text(d, "nan.usda", NAN_POINTS), [], "non-finite"),
        (lambda d: write_stage_text(d, "indices.usda", BAD_INDICES), [], "outside its 3 points"),
        (write_taxonomies, ["--taxonomy", "room"], "taxonomies present: class, coarse"),
        (lambda d: d, [], "is a directory"),
        (lambda d: write_stage_text(d, "zero_units.usda", NAN_POINTS.replace(
            "(nan, 0, 0)", "(0, 1, 0)").replace("metersPerUnit = 1", "metersPerUnit = 0")), [],
         "metersPerUnit must be a positive number"),
    ],
    ids=["missing", "not_usd", "garbage", "truncated", "no_geometry", "nan", "indices",
         "taxonomy", "directory", "zero_units"],
)
def test_bad_input_is_one_line_and_exit_2(tmp_path, capsys, make, argv, message):
    status, out, err = run_cli(capsys, make(tmp_path), *argv)
    assert status == 2
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert message in lines[0] and lines[0].startswith("vilabot scene: error: ")
    assert "Traceback" not in err and out == ""
