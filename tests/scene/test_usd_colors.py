"""A USD home written elsewhere keeps its authored colours; ours (catalogue class colours) do not."""

import numpy as np
from pxr import Gf, Sdf, Usd, UsdGeom, UsdShade

from tests.scene.usd_fixtures import label
from vilabot_warp.scene.usd_loader import load_stage


def _cube(stage, path, centre, size, color=None, name=None):
    cube = UsdGeom.Cube.Define(stage, path)
    cube.CreateSizeAttr(1.0)
    cube.AddTranslateOp().Set(Gf.Vec3d(*centre))
    cube.AddScaleOp().Set(Gf.Vec3f(*size))
    if color is not None:
        cube.CreateDisplayColorAttr([Gf.Vec3f(*color)])
    if name:
        label(cube.GetPrim(), name)
    return cube


def _write(path, ours=False):
    """Z-up metres. /World: Floor (label floor, no colour); Table (red displayColor); Couch (blue
    displayColor, but a bound UsdPreviewSurface with diffuseColor green: the material wins);
    Shelf, an Xform label "shelf" over two equal cubes, red and blue; Chair with no colour."""
    stage = Usd.Stage.CreateNew(str(path))
    UsdGeom.SetStageUpAxis(stage, UsdGeom.Tokens.z)
    UsdGeom.SetStageMetersPerUnit(stage, 1.0)
    world = UsdGeom.Xform.Define(stage, "/World").GetPrim()
    stage.SetDefaultPrim(world)
    if ours:
        world.CreateAttribute("vilabot:seed", Sdf.ValueTypeNames.Int64, custom=True).Set(0)
    _cube(stage, "/World/Floor", (0, 0, -0.05), (8, 8, 0.1), name="floor")
    _cube(stage, "/World/Table", (2.0, 0, 0.4), (0.8, 0.8, 0.8), (0.8, 0.05, 0.05), "table")
    couch = _cube(stage, "/World/Couch", (-2.0, 0, 0.4), (0.8, 1.6, 0.8), (0.0, 0.0, 1.0), "couch")
    material = UsdShade.Material.Define(stage, "/World/Looks/Green")
    shader = UsdShade.Shader.Define(stage, "/World/Looks/Green/Surface")
    shader.CreateIdAttr("UsdPreviewSurface")
    shader.CreateInput("diffuseColor", Sdf.ValueTypeNames.Color3f).Set(Gf.Vec3f(0.1, 0.7, 0.2))
    material.CreateSurfaceOutput().ConnectToSource(shader.ConnectableAPI(), "surface")
    UsdShade.MaterialBindingAPI.Apply(couch.GetPrim()).Bind(material)
    shelf = UsdGeom.Xform.Define(stage, "/World/Shelf")
    label(shelf.GetPrim(), "shelf")
    _cube(stage, "/World/Shelf/A", (0, 2.0, 0.2), (0.5, 0.5, 0.4), (1.0, 0.0, 0.0))
    _cube(stage, "/World/Shelf/B", (0, 2.0, 0.6), (0.5, 0.5, 0.4), (0.0, 0.0, 1.0))
    _cube(stage, "/World/Chair", (0, -2.0, 0.4), (0.5, 0.5, 0.8), name="chair")
    stage.Save()
    return path


def _colors(home):
    return {i.prim.rsplit("/", 1)[-1]: i.attributes.get("display_color") for i in home.instances}


def test_authored_colours_are_kept_per_instance(tmp_path):
    colors = _colors(load_stage(_write(tmp_path / "elsewhere.usda"), roles=False))
    np.testing.assert_allclose(colors["Table"], (0.8, 0.05, 0.05), atol=1e-6)
    np.testing.assert_allclose(colors["Couch"], (0.1, 0.7, 0.2), atol=1e-6)  # the material, not displayColor
    np.testing.assert_allclose(colors["Shelf"], (0.5, 0.0, 0.5), atol=1e-6)  # two equal cubes: the mean
    assert colors["Chair"] is None and colors["Floor"] is None


def test_a_home_of_ours_keeps_no_colour(tmp_path):
    assert all(c is None for c in _colors(load_stage(_write(tmp_path / "ours.usda", ours=True), roles=False)).values())


def test_the_rgb_render_shows_the_authored_colour(tmp_path):
    from vilabot_warp.sensors.caster import RayCaster
    from vilabot_warp.sensors.types import CameraIntrinsics, CameraPoses

    def centre_pixel(home):
        caster = RayCaster((home,), CameraIntrinsics(width=16, height=12), backend="warp")
        # From the origin at table height, looking along +x at the red table 2 m away.
        poses = CameraPoses(eye_w=np.array([[0.0, 0.0, 0.4]], np.float32), yaw=np.zeros(1, np.float32),
                            pitch=np.zeros(1, np.float32), scene_index=np.zeros(1, np.int32))
        images = caster.render(poses, rgb=True)
        assert home.instances[images.instance_id[0, 6, 8] - 1].prim == "/World/Table"
        return images.rgb[0, 6, 8].astype(float)

    r, g, b = centre_pixel(load_stage(_write(tmp_path / "elsewhere.usda"), roles=False))
    assert r > 2.5 * g and r > 2.5 * b  # red, whatever the light: its albedo is (0.8, 0.05, 0.05)
    ours = centre_pixel(load_stage(_write(tmp_path / "ours.usda", ours=True), roles=False))
    assert not np.allclose(ours, (r, g, b), atol=2)  # a drawn material instead
