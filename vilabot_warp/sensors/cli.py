"""``vilabot render SCENE ...``: one camera's depth, classes, instances and RGB from a USD home."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from vilabot_warp.errors import UserError
from vilabot_warp.paths import check_output_file, check_usd_file
from vilabot_warp.sensors.camera import validate_intrinsics
from vilabot_warp.sensors.types import CameraIntrinsics, CameraPoses

# The caster's backends (sensors.caster.BACKENDS, which imports more than --help needs).
BACKENDS = ("auto", "warp", "taichi")


def register(subparsers) -> None:
    """``vilabot render``, ground truth only (``perception.render_cli`` registers it with
    ``--seg pred`` for the ``vilabot`` command)."""
    add_render_parser(subparsers).set_defaults(func=render)


def add_render_parser(subparsers):
    """The ``render`` subparser and its camera, scene and output arguments."""
    render = subparsers.add_parser(
        "render",
        help="ray-cast one camera in a USD scene: depth, class, instance and RGB images",
        description="Cast one pinhole camera (Z-up world, yaw CCW from +X, pitch positive up) in a USD "
                    "stage and write depth (m, z-depth, 0 = no return), class_id, instance_id, rgb and "
                    "class_names to an .npz; optionally a PNG of depth, classes and RGB side by side.",
    )
    render.add_argument("scene", metavar="SCENE", help="a .usd/.usda/.usdc/.usdz file")
    render.add_argument("--eye", type=float, nargs=3, metavar=("X", "Y", "Z"), required=True,
                        help="optical centre, world metres")
    render.add_argument("--yaw", type=float, default=0.0, help="degrees about +Z, CCW from +X (default 0)")
    render.add_argument("--pitch", type=float, default=0.0,
                        help="degrees, positive looking up, -90..90 (default 0)")
    render.add_argument("--width", type=int, default=160, help="image width, pixels, 1..640 (default 160)")
    render.add_argument("--height", type=int, default=120, help="image height, pixels, 1..480 (default 120)")
    render.add_argument("--hfov", type=float, default=42.0,
                        help="horizontal field of view, degrees, 0..180 (default 42, the Stretch head camera)")
    render.add_argument("--max-range", type=float, default=10.0,
                        help="metres; a hit farther than this reads depth 0, class none (default 10)")
    render.add_argument("--backend", default="auto", choices=BACKENDS,
                        help="ray caster: auto (default: the fastest here), warp or taichi")
    render.add_argument("--taxonomy", default="class", help="semantic label taxonomy (default: class)")
    render.add_argument("--out", type=Path, required=True, metavar="FILE.npz",
                        help="depth, class_id, instance_id, rgb, class_names (its folder must exist)")
    render.add_argument("--png", type=Path, default=None, metavar="FILE.png",
                        help="also a picture: depth | classes | rgb (its folder must exist)")
    return render


def render(args, segment=None) -> int:
    """Cast the camera of ``args`` and write what it saw. ``segment``, where given, also labels
    the RGB: ``segment.check(args)`` runs with the other input checks (before the stage loads),
    ``segment.classes(args, scene, class_names, rgb, depth, pitch)`` gives (N, H, W) class ids."""
    # Everything that can be checked without the stage is checked first, so bad input is
    # answered at once and no file is written.
    scene_path = check_usd_file(args.scene)
    check_output_file(args.out, suffixes=(".npz",))
    if args.png is not None:
        check_output_file(args.png, "--png", suffixes=(".png",))
    eye = np.array(args.eye, np.float64)
    if not np.isfinite(eye).all():
        raise UserError(f"--eye must be three finite numbers, got {' '.join(map(str, args.eye))}")
    if not np.isfinite(args.yaw):
        raise UserError(f"--yaw must be a finite number of degrees, got {args.yaw}")
    if not (np.isfinite(args.pitch) and -90.0 <= args.pitch <= 90.0):
        raise UserError(f"--pitch must be in -90..90 degrees, got {args.pitch}")
    intrinsics = CameraIntrinsics(width=args.width, height=args.height, hfov_deg=args.hfov,
                                  max_range_m=args.max_range)
    validate_intrinsics(intrinsics)
    if segment is not None:
        segment.check(args)
    yaw_deg = math.remainder(args.yaw, 360.0)  # any finite angle is a direction; no float32 overflow

    from vilabot_warp.scene.usd_loader import load_stage
    from vilabot_warp.sensors.caster import RayCaster

    scene = load_stage(scene_path, taxonomy=args.taxonomy)
    lo, hi = scene.bounds_w()
    gap = float(np.linalg.norm(np.maximum(0.0, np.maximum(lo - eye, eye - hi))))  # eye to the scene's box
    if gap > args.max_range:
        raise UserError(f"--eye {_vec(eye)} is {gap:.3g} m outside the scene (bounds {_vec(lo)} .. {_vec(hi)}), "
                        f"beyond --max-range {args.max_range:g} m: the camera would see nothing")
    caster = RayCaster([scene], intrinsics, backend=args.backend)
    poses = CameraPoses(eye_w=eye[None].astype(np.float32),
                        yaw=np.array([np.deg2rad(yaw_deg)], np.float32),
                        pitch=np.array([np.deg2rad(args.pitch)], np.float32),
                        scene_index=np.zeros(1, np.int32))
    images = caster.render(poses, rgb=True)
    extra = {}
    if segment is not None:
        extra["pred_class_id"] = np.asarray(segment.classes(args, scene, caster.class_names, images.rgb,
                                                            images.depth, poses.pitch), np.int32)[0]
    np.savez_compressed(args.out, depth=images.depth[0], class_id=images.class_id[0],
                        instance_id=images.instance_id[0], rgb=images.rgb[0],
                        class_names=np.array(caster.class_names), **extra)
    where = " (the camera is outside the scene's bounds)" if gap > 0 else ""
    print(f"{args.out}: {args.width}x{args.height}, backend {caster.backend}, "
          f"{(images.depth[0] > 0).mean():.0%} of pixels hit{where}")
    if "pred_class_id" in extra:
        pred, true, hit = extra["pred_class_id"], images.class_id[0], images.depth[0] > 0
        names = tuple(caster.class_names)
        unlabeled = (pred == names.index("unlabeled")) & hit if "unlabeled" in names else np.zeros_like(hit)
        print(f"{args.out}: predicted classes agree with the true ones on {(pred == true)[hit].mean():.0%} "
              f"of the pixels hit, {unlabeled.mean():.0%} left unlabeled (below the segmenter's bar)")
    if args.png is not None:
        save_panel(args.png, images.depth[0], images.class_id[0], images.rgb[0], caster.class_names,
                   args.max_range, extra.get("pred_class_id"))
        print(f"{args.png}: depth | classes | rgb" + (" | predicted classes" if extra else ""))
    return 0


def _vec(v) -> str:
    return "(" + ", ".join(f"{float(x):.3g}" for x in v) + ")"


def save_panel(path: Path, depth: np.ndarray, class_id: np.ndarray, rgb: np.ndarray,
               class_names: tuple[str, ...], max_range: float, pred_class_id: np.ndarray | None = None) -> None:
    """A PNG of depth, classes (catalogue colours, legend of the visible ones) and RGB, and the
    predicted classes beside them where given (the same colours, "unlabeled" black)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.patches import Patch

    from vilabot_warp.scene.catalog import class_color

    colors = np.array([class_color(n) for n in class_names], np.float32)
    colors[0] = 0.0
    if "unlabeled" in class_names:
        colors[class_names.index("unlabeled")] = 0.0
    panels = [("depth", None), ("classes", class_id), ("rgb", None)]
    if pred_class_id is not None:
        panels.append(("predicted classes", pred_class_id))
    fig, axes = plt.subplots(1, len(panels), figsize=(4 * len(panels), 3.6))
    shown = axes[0].imshow(np.where(depth > 0, depth, np.nan), cmap="viridis", vmin=0, vmax=max_range)
    fig.colorbar(shown, ax=axes[0], fraction=0.035, label="z-depth, m")
    for ax, (_, classes) in zip(axes, panels):
        if classes is None:
            continue
        ax.imshow(colors[classes])
        visible = [c for c in np.unique(classes) if c > 0][:12]
        ax.legend(handles=[Patch(color=colors[c], label=class_names[c]) for c in visible], fontsize=6,
                  loc="upper right", framealpha=0.7)
    axes[2].imshow(rgb)
    for ax, (title, _) in zip(axes, panels):
        ax.set_title(title)
        ax.axis("off")
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)
