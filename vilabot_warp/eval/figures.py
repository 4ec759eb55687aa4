"""Pictures of a composed episode in the style of the paper's Fig. 1.

``draw_episode_figure`` draws the home from above with the robot's path coloured by leg (A: to the
person, B: to the object, C: to the target or back to the person), where it started (S) and ended
(E), each stage's end numbered, the person (and where they walked), the object that was moved, and
under the map the robot's camera (RGB and segmentation) at the end of each stage, re-rendered from
the ``EpisodeTrace`` so the run itself never pays for RGB.

The helpers below (camera re-rendering, colour tables, the static map) are shared with
``eval.video``.
"""

from __future__ import annotations

import textwrap
from pathlib import Path

import numpy as np
import torch
from matplotlib import colormaps
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.collections import PolyCollection
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import Rectangle

from vilabot_warp.robot.arm import camera_eye_w
from vilabot_warp.scene.catalog import OBJECT_BY_NAME, PERSON_CLASS, STRUCTURE_CLASSES, class_color
from vilabot_warp.sensors.types import CameraPoses, DynamicInstances, SensorImages

#: Which leg of the errand each skill belongs to (Fig. 1's trajectories A, B, C).
LEG_OF_SKILL = {"find_per": 0, "find_obj": 1, "gaze_at_obj": 1, "pick_obj": 1, "find_tar": 2, "place_obj": 2}
LEG_COLORS = ("#e6550d", "#3182bd", "#756bb1", "#636363")
TICK, CROSS = "\u2713", "\u2717"
#: Walls are the wall triangles cut by this horizontal slice (as ``scene.topdown`` draws them).
_SLICE_Z_M = 1.0


# ---- what the trace says, in words ----------------------------------------------------------
def skill_label(name: str) -> str:
    """``find_per`` -> ``FindPer`` (the paper's names)."""
    return "".join(part.capitalize() for part in name.split("_"))


def stage_legs(trace) -> tuple[list[int], tuple[str, ...]]:
    """Each stage's leg index and the legs' names (C says "back to the person" for a hand-over)."""
    legs = [LEG_OF_SKILL.get(n, 3) for n in trace.stage_names]
    to_person = any(leg == 2 and "person" in str(g) for leg, g in zip(legs, trace.goal_text))
    c = "C: back to the person" if to_person else "C: to the target"
    return legs, ("A: to the person", "B: to the object", c, "other")


def plan_step_text(trace, stage: int) -> str:
    """The plan step stage ``stage`` carries out, in words."""
    if not (0 <= stage < len(trace.plan_step)):
        return ""
    k = int(trace.plan_step[stage])
    return str(trace.plan[k]) if 0 <= k < len(trace.plan) else "(before the request)"


def path_spans(trace) -> list[tuple[int, int, int]]:
    """(leg, first row, last row) of each stage's piece of the path: a stage starts where the one
    before it ended, and the last one runs on to the final row (which may follow its recorded end).
    A trace without stages (the planner refused) is one span of leg 3, "other"."""
    legs, _ = stage_legs(trace)
    last = len(trace.base_xy) - 1
    if not legs:
        return [(3, 0, last)]
    ends = [int(e) for e in trace.stage_end]
    return [(leg, ends[k - 1] if k else 0, last if k == len(legs) - 1 else ends[k]) for k, leg in enumerate(legs)]


# ---- the home and the camera ------------------------------------------------------------------
def home_of(scene):
    """(geometry, free (H, W) bool, origin (2,) m, cell m) of a ``SceneIndex`` (what the env holds)
    or of a bare ``SceneGeometry`` (its free-space grid is built here)."""
    if hasattr(scene, "grid") and hasattr(scene, "scene"):
        return scene.scene, scene.free, scene.origin, scene.cell_m
    from vilabot_warp.robot.base import BASE_RADIUS_M
    from vilabot_warp.scene.free_space import build_free_space

    grid = build_free_space(scene, robot_radius_m=BASE_RADIUS_M)
    return scene, np.asarray(grid.free, bool), np.asarray(grid.origin_w, np.float64)[:2], float(grid.cell_m)


def caster_scene_index(scene, caster, scene_index: int | None = None) -> int:
    """Which of the caster's homes the trace's home is: as given; 0 for a one-home caster; else the
    env's position of a ``SceneIndex`` (the env's caster is built over its homes in that order)."""
    if scene_index is not None:
        return int(scene_index)
    if caster.scene_set.num_scenes == 1:
        return 0
    if hasattr(scene, "index"):
        return int(scene.index)
    raise ValueError("the caster has several homes: pass scene_index (or the env's SceneIndex as scene)")


def camera_rows(trace, rows: np.ndarray, scene_index: int) -> tuple[CameraPoses, DynamicInstances]:
    """The head camera and the moved object / walking person at ``rows``, as the env renders them."""
    rows = np.asarray(rows, np.int64)
    xy = np.asarray(trace.base_xy, np.float32)[rows]
    eye = camera_eye_w(torch.from_numpy(xy)).numpy().astype(np.float32)
    yaw = np.asarray(trace.base_yaw, np.float64)[rows] + np.asarray(trace.head_pan, np.float64)[rows]
    yaw = (yaw + np.pi) % (2 * np.pi) - np.pi
    poses = CameraPoses(eye_w=eye, yaw=yaw.astype(np.float32),
                        pitch=np.asarray(trace.head_tilt, np.float32)[rows],
                        scene_index=np.full(len(rows), scene_index, np.int32))
    # A person who did not walk has zero motion: drawing them "moved by zero" is the same picture.
    ids = np.zeros((len(rows), 2), np.int32)
    ids[:, 0] = np.asarray(trace.moved_object)[rows]
    ids[:, 1] = int(trace.person)
    motion = np.zeros((len(rows), 2, 4), np.float32)
    motion[:, 0] = np.asarray(trace.object_motion, np.float32)[rows]
    motion[:, 1] = np.asarray(trace.person_motion, np.float32)[rows]
    return poses, DynamicInstances(instance_id=ids, motion=motion)


def render_rows(trace, caster, rows, scene_index: int) -> SensorImages:
    """Depth, classes and RGB of the robot's camera at ``rows``, in one batched cast."""
    poses, dynamic = camera_rows(trace, rows, scene_index)
    return caster.render(poses, dynamic, rgb=True)


def class_palette(class_names) -> np.ndarray:
    """(C, 3) uint8 colour per class id (the catalogue's, as ``sensors.cli.save_panel``); 0 black."""
    colors = np.array([class_color(n) for n in class_names], np.float64)
    colors[0] = 0.0
    return np.round(255 * colors).astype(np.uint8)


def depth_to_rgb(depth: np.ndarray, max_range_m: float) -> np.ndarray:
    """(..., 3) uint8 viridis of z-depth over 0..max_range; no return is black."""
    lut = np.round(255 * colormaps["viridis"](np.linspace(0.0, 1.0, 256))[:, :3]).astype(np.uint8)
    k = np.clip(np.asarray(depth) / max_range_m * 255.0, 0, 255).astype(np.int64)
    out = lut[k]
    out[np.asarray(depth) <= 0] = 0
    return out


def draw_home(ax, geometry, free: np.ndarray, origin: np.ndarray, cell: float) -> None:
    """The static home from above: free space, walls at 1 m, furniture and objects in class colours."""
    h, w = free.shape
    rgba = np.ones((h, w, 4))
    rgba[free] = (0.86, 0.95, 0.86, 1.0)
    ax.imshow(rgba, origin="lower", extent=(origin[0], origin[0] + w * cell, origin[1], origin[1] + h * cell),
              interpolation="nearest", zorder=0)
    tri = geometry.vertices_w[geometry.triangles]
    structure = {geometry.class_names.index(c) for c in ("wall", "door_frame") if c in geometry.class_names}
    cut = (tri[:, :, 2].min(1) <= _SLICE_Z_M) & (tri[:, :, 2].max(1) >= _SLICE_Z_M)
    walls = np.isin(geometry.face_class, list(structure)) & cut
    if walls.any():
        ax.add_collection(PolyCollection(tri[walls][:, :, :2], facecolors="0.25", edgecolors="0.25",
                                         linewidths=1.0, zorder=3))
    for inst in geometry.instances:
        c = inst.class_name
        if c in STRUCTURE_CLASSES or c == "ceiling":
            continue
        (x0, y0), (x1, y1) = inst.aabb_min[:2], inst.aabb_max[:2]
        small = c in OBJECT_BY_NAME
        fc = (0.9, 0.45, 0.4, 0.35) if c == PERSON_CLASS else (*class_color(c), 0.9 if small else 0.55)
        ax.add_patch(Rectangle((x0, y0), x1 - x0, y1 - y0, fc=fc, ec="0.3", lw=0.3, zorder=4 if small else 2))
        if not small and c != PERSON_CLASS:
            ax.text((x0 + x1) / 2, (y0 + y1) / 2, c, ha="center", va="center", fontsize=5, color="0.15", zorder=2.5)
    lo, hi = geometry.bounds_w()
    ax.set_xlim(lo[0] - 0.2, hi[0] + 0.2)
    ax.set_ylim(lo[1] - 0.2, hi[1] + 0.2)
    ax.set_aspect("equal")


def moved_object_ends(trace, geometry) -> tuple[np.ndarray, np.ndarray] | None:
    """(where the moved object stood, where it is at the end) in world xy, or None if none moved."""
    moved = np.asarray(trace.moved_object)
    nonzero = np.flatnonzero(moved)
    if not len(nonzero):
        return None
    oid = int(moved[nonzero[0]])
    inst = geometry.instances[oid - 1]
    home = 0.5 * (inst.aabb_min[:2] + inst.aabb_max[:2])
    last = nonzero[-1]
    return home, home + np.asarray(trace.object_motion)[last, :2]


# ---- the Fig. 1 picture -----------------------------------------------------------------------
def _draw_path(ax, trace, geometry) -> list:
    """Path by leg, S / E, numbered stage ends, person, moved object; returns the legend handles."""
    xy = np.asarray(trace.base_xy, np.float64)
    spans = path_spans(trace)
    for leg, a, b in spans:
        ax.plot(xy[a:b + 1, 0], xy[a:b + 1, 1], "-", color=LEG_COLORS[leg], lw=1.8, zorder=6)
    _, leg_names = stage_legs(trace)
    handles = [Line2D([], [], color=LEG_COLORS[g], lw=2, label=leg_names[g]) for g in sorted({s[0] for s in spans})]
    # Stages that end at one spot (gaze, pick) share one label: "2,3,4".
    groups: list[tuple[np.ndarray, list[int]]] = []
    for k, row in enumerate(trace.stage_end):
        p = xy[int(row)]
        near = [g for g in groups if np.linalg.norm(g[0] - p) < 0.25]
        if near:
            near[0][1].append(k + 1)
        else:
            groups.append((p, [k + 1]))
    for p, ks in groups:
        ax.plot(*p, "o", ms=7, mfc="white", mec="black", mew=1.0, zorder=8)
        ax.annotate(",".join(map(str, ks)), p, xytext=(5, 5), textcoords="offset points", fontsize=8,
                    fontweight="bold", zorder=9, bbox={"fc": (1, 1, 1, 0.8), "lw": 0, "pad": 0.5})
    handles.append(Line2D([], [], marker="o", ls="", mfc="white", mec="black", label="stage ends (numbered)"))
    ax.plot(*xy[0], "o", ms=9, color="#31a354", zorder=8)
    ax.annotate("S", xy[0], xytext=(-12, -12), textcoords="offset points", fontsize=9, fontweight="bold", zorder=9)
    ax.plot(*xy[-1], "X", ms=10, color="black", zorder=8)
    ax.annotate("E", xy[-1], xytext=(6, -12), textcoords="offset points", fontsize=9, fontweight="bold", zorder=9)
    handles += [Line2D([], [], marker="o", ls="", color="#31a354", label="S: start"),
                Line2D([], [], marker="X", ls="", color="black", label="E: end")]
    pxy = np.asarray(trace.person_xy, np.float64)
    ax.plot(*pxy[0], "*", ms=14, color="#de2d26", mec="black", mew=0.5, zorder=7)
    handles.append(Line2D([], [], marker="*", ls="", ms=10, color="#de2d26", label="person"))
    if np.linalg.norm(pxy - pxy[0], axis=1).max() > 0.05:  # V2: they walked after the request
        ax.plot(pxy[:, 0], pxy[:, 1], "--", color="#de2d26", lw=1.0, zorder=6)
        ax.plot(*pxy[-1], "*", ms=14, color="#fcae91", mec="black", mew=0.5, zorder=7)
        handles.append(Line2D([], [], marker="*", ls="--", ms=10, color="#fcae91", label="person at the end"))
    obj = moved_object_ends(trace, geometry)
    if obj is not None:
        ax.plot(*obj[0], "D", ms=7, color="#fdae6b", mec="black", zorder=7)
        handles.append(Line2D([], [], marker="D", ls="", color="#fdae6b", mec="black", label="object (start)"))
        if int(np.asarray(trace.held)[-1]) == 0 and np.linalg.norm(obj[1] - obj[0]) > 0.05:
            ax.plot(*obj[1], "s", ms=7, color="#fdae6b", mec="black", zorder=7)
            handles.append(Line2D([], [], marker="s", ls="", color="#fdae6b", mec="black", label="object (end)"))
    return handles


def _stage_caption(trace, k: int) -> str:
    ok = TICK if trace.stage_success[k] else CROSS
    return f"{k + 1} {skill_label(trace.stage_names[k])} {ok}"


def _figure_title(trace) -> str:
    query = textwrap.fill(f"\u201c{trace.query}\u201d", 90)
    plan = " \u2192 ".join(map(str, trace.plan)) if trace.plan else "(no plan)"
    return (f"{trace.scene}, episode {trace.episode}, task {trace.task}\n{query}\n"
            + textwrap.fill(f"plan: {plan}", 100))


def draw_episode_figure(trace, scene, caster, out_png: str | Path, scene_index: int | None = None,
                        dpi: int = 110) -> Path:
    """Draw ``trace`` (an ``EpisodeTrace``) in the style of Fig. 1 to the PNG ``out_png``.

    Args:
        scene: the home: the env's ``SceneIndex`` (``env.scenes[k]``) or a ``SceneGeometry``.
        caster: a ``RayCaster`` that holds the home (the env's ``env.world.caster`` will do).
        scene_index: the home's index in the caster (see ``caster_scene_index``).
    """
    out_png = Path(out_png)
    geometry, free, origin, cell = home_of(scene)
    index = caster_scene_index(scene, caster, scene_index)
    num_stages = len(trace.stage_names)
    ends = np.asarray(trace.stage_end, np.int64)
    images = render_rows(trace, caster, ends, index) if num_stages else None
    lo, hi = geometry.bounds_w()
    aspect = float((hi[1] - lo[1]) / max(hi[0] - lo[0], 1e-3))
    cols = max(num_stages, 1)
    width = max(7.0, 1.55 * cols)
    map_h = min(7.0, 5.0 * aspect)
    cam_h = 2 * 0.78 * width / cols * caster.intrinsics.height / caster.intrinsics.width
    fig = Figure(figsize=(width, map_h + cam_h + 1.6))
    FigureCanvasAgg(fig)
    outer = fig.add_gridspec(2, 1, height_ratios=(map_h, cam_h), hspace=0.3)
    strip = outer[1].subgridspec(2, cols, hspace=0.05, wspace=0.06)
    ax = fig.add_subplot(outer[0])
    draw_home(ax, geometry, free, origin, cell)
    handles = _draw_path(ax, trace, geometry)
    ax.set_xlabel("x (m)", fontsize=8)
    ax.set_ylabel("y (m)", fontsize=8)
    ax.tick_params(labelsize=7)
    # Outside the axes, on the right: a legend inside the map covered the end markers.
    ax.legend(handles=handles, loc="upper left", bbox_to_anchor=(1.02, 1.0), fontsize=7, frameon=False)
    stages = "\n".join(f"{_stage_caption(trace, k)}  {trace.goal_text[k]}" for k in range(num_stages))
    ax.text(1.03, 0.0, stages or "(no stages)", transform=ax.transAxes, ha="left", va="bottom", fontsize=7)
    palette = class_palette(caster.class_names)
    for k in range(num_stages):
        for r, (picture, name) in enumerate(((images.rgb[k], "RGB"), (palette[images.class_id[k]], "segmentation"))):
            cam = fig.add_subplot(strip[r, k])
            cam.imshow(picture, interpolation="nearest")
            cam.set_xticks([])
            cam.set_yticks([])
            if r == 0:
                cam.set_title(_stage_caption(trace, k), fontsize=8,
                              color="#238b45" if trace.stage_success[k] else "#cb181d")
            if k == 0:
                cam.set_ylabel(name, fontsize=7)
    fig.suptitle(_figure_title(trace), fontsize=9)
    out_png.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out_png, dpi=dpi, bbox_inches="tight")
    return out_png
