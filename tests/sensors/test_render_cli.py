"""`vilabot render` on a small USD stage written here."""

import numpy as np
import pytest
from pxr import Gf, Sdf, Usd, UsdGeom

from vilabot_warp.cli import main
from vilabot_warp.scene.catalog import CLASS_NAMES


def write_stage(path):
    stage = Usd.Stage.CreateNew(str(path))
    UsdGeom.SetStageUpAxis(stage, UsdGeom.Tokens.z)
    UsdGeom.SetStageMetersPerUnit(stage, 1.0)
    UsdGeom.Xform.Define(stage, "/World")
    for name, label, centre, size in [("wall", "wall", (4.1, 0, 1.5), (0.2, 20, 3)),
                                      ("couch", "couch", (3.0, 0, 0.5), (1.0, 1.0, 1.0))]:
        cube = UsdGeom.Cube.Define(stage, f"/World/{name}")
        cube.CreateSizeAttr(1.0)
        xf = UsdGeom.Xformable(cube)
        xf.AddTranslateOp().Set(Gf.Vec3d(*centre))
        xf.AddScaleOp().Set(Gf.Vec3f(*size))
        cube.GetPrim().CreateAttribute("semantics:labels:class", Sdf.ValueTypeNames.TokenArray).Set([label])
    stage.GetRootLayer().Save()


def test_render_writes_npz_and_png(tmp_path, capsys):
    scene = tmp_path / "two_boxes.usda"
    write_stage(scene)
    out, png = tmp_path / "view.npz", tmp_path / "view.png"
    status = main(["render", str(scene), "--eye", "0", "0", "1.5", "--yaw", "0", "--pitch", "0",
                   "--width", "64", "--height", "48", "--backend", "warp", "--out", str(out), "--png", str(png)])
    assert status == 0 and png.stat().st_size > 1000
    data = np.load(out)
    assert data["depth"].shape == (48, 64) and data["rgb"].shape == (48, 64, 3)
    names = list(data["class_names"])
    assert names[: len(CLASS_NAMES)] == list(CLASS_NAMES)
    # The centre pixel looks along +x at the wall's near face, x = 4.0, from x = 0.
    assert data["depth"][24, 32] == pytest.approx(4.0, abs=1e-4)
    assert names[data["class_id"][24, 32]] == "wall"
    assert names[data["class_id"][47, 32]] == "couch"  # low in the image: the couch in front


def test_render_bad_input_exits_2(tmp_path, capsys):
    scene = tmp_path / "s.usda"
    write_stage(scene)
    assert main(["render", str(scene), "--eye", "0", "0", "1", "--width", "0", "--out", str(tmp_path / "a.npz")]) == 2
    assert "size" in capsys.readouterr().err
    assert main(["render", str(scene), "--eye", "0", "0", "1", "--backend", "vulkan",
                 "--out", str(tmp_path / "a.npz")]) == 2
    assert main(["render", str(tmp_path / "missing.usda"), "--eye", "0", "0", "1", "--out", str(tmp_path / "a.npz")]) == 2
    assert main(["render", str(scene), "--eye", "nan", "0", "1", "--out", str(tmp_path / "a.npz")]) == 2


def test_render_seg_pred_draws_the_segmenters_classes_beside_the_truth(tmp_path, capsys):
    """`--seg pred` segments the rendered RGB with the shipped segmenter, as the env's `--seg pred`
    does: the same classes every run, none where the ray hit nothing, and the near wall a wall."""
    scene = tmp_path / "two_boxes.usda"
    write_stage(scene)
    runs = []
    for k in range(2):
        out, png = tmp_path / f"view{k}.npz", tmp_path / f"view{k}.png"
        assert main(["render", str(scene), "--eye", "0", "0", "1.5", "--seg", "pred", "--out", str(out),
                     "--png", str(png)]) == 0
        assert png.stat().st_size > 1000
        runs.append(np.load(out))
    assert "predicted classes agree" in capsys.readouterr().out
    data = runs[0]
    pred, names = data["pred_class_id"], list(data["class_names"])
    assert pred.shape == data["depth"].shape == (120, 160)
    np.testing.assert_array_equal(pred, runs[1]["pred_class_id"])
    assert (pred[data["depth"] == 0] == 0).all() and pred.max() < len(CLASS_NAMES)
    wall = data["class_id"] == names.index("wall")
    assert (pred[wall] == names.index("wall")).mean() > 0.5


def test_render_seg_pred_bad_input_exits_2(tmp_path, capsys):
    scene = tmp_path / "s.usda"
    write_stage(scene)
    out = str(tmp_path / "a.npz")
    assert main(["render", str(scene), "--eye", "0", "0", "1", "--seg", "pred", "--width", "64", "--out", out]) == 2
    assert "160x120" in capsys.readouterr().err
    assert main(["render", str(scene), "--eye", "0", "0", "1", "--segmenter", str(tmp_path), "--out", out]) == 2
    assert "only with --seg pred" in capsys.readouterr().err
    assert main(["render", str(scene), "--eye", "0", "0", "1", "--seg", "pred", "--segmenter", str(tmp_path),
                 "--out", out]) == 2
    assert "no segmenter checkpoint" in capsys.readouterr().err
