"""A top-down picture of a home: free space, rooms, walls, furniture, objects, people, viewpoints.

Works from any ``SceneGeometry`` (a generated home, or a stage loaded from anyone's USD): walls
are the triangles cut by a horizontal slice at 1 m, everything else is drawn as its instance's
bounding box in its class colour; rooms come from the ``rooms``/``room_bounds`` root metadata
when the stage has it.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.collections import PolyCollection
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import Patch, Rectangle

from vilabot_warp.scene.catalog import (
    FURNITURE_BY_NAME,
    OBJECT_BY_NAME,
    PERSON_CLASS,
    RECEPTACLE_BY_NAME,
    STRUCTURE_CLASSES,
    class_color,
)
from vilabot_warp.scene.free_space import FreeSpaceGrid, build_free_space
from vilabot_warp.scene.geometry import SceneGeometry

_SLICE_Z_M = 1.0


def draw_topdown(scene: SceneGeometry, out: str | Path, grid: FreeSpaceGrid | None = None,
                 title: str | None = None, dpi: int = 110) -> Path:
    """Render ``scene`` seen from above to the PNG ``out``; returns the path."""
    out = Path(out)
    grid = grid if grid is not None else build_free_space(scene)
    lo, hi = scene.bounds_w()
    span = np.maximum(hi[:2] - lo[:2], 1.0)
    fig = Figure(figsize=(min(16.0, 2.0 + span[0] * 0.9), min(14.0, 1.5 + span[1] * 0.9)))
    FigureCanvasAgg(fig)
    ax = fig.add_subplot(1, 1, 1)
    # Layer by layer, bottom up. Where two layers share a zorder, the one added first is drawn
    # first, so this order is part of the picture.
    _draw_free_space(ax, grid)
    _draw_rooms(ax, scene)
    _draw_walls(ax, scene)
    people = _draw_instances(ax, scene)
    _draw_markers(ax, scene, people)
    _draw_legend(ax)
    _label_axes(ax, scene, lo, hi, title)
    fig.tight_layout()
    out.parent.mkdir(parents=True, exist_ok=True)
    # "tight" grows the canvas to what is drawn: tight_layout leaves out the legend outside the
    # axes, which was cut at the right edge, and the y label was clipped at the left.
    fig.savefig(out, dpi=dpi, bbox_inches="tight", pad_inches=0.1)
    return out


def _draw_free_space(ax, grid: FreeSpaceGrid) -> None:
    """Free space under everything: green where the robot centre may be, grey where blocked."""
    h, w = grid.free.shape
    extent = (grid.origin_w[0], grid.origin_w[0] + w * grid.cell_m, grid.origin_w[1], grid.origin_w[1] + h * grid.cell_m)
    rgba = np.zeros((h, w, 4))
    rgba[grid.free] = (0.75, 0.93, 0.75, 1.0)
    if grid.blocked is not None:
        rgba[grid.blocked & ~grid.free] = (0.82, 0.82, 0.82, 1.0)
    ax.imshow(rgba, origin="lower", extent=extent, interpolation="nearest", zorder=0)


def _draw_rooms(ax, scene: SceneGeometry) -> None:
    """Each room's bounds, dotted, with its name in the top-left corner (when the stage says)."""
    rooms = scene.attributes.get("rooms", []) if hasattr(scene, "attributes") else []
    bounds = scene.attributes.get("room_bounds", []) if hasattr(scene, "attributes") else []
    for name, b in zip(rooms, bounds):
        ax.add_patch(Rectangle((b[0], b[1]), b[2] - b[0], b[3] - b[1], fill=False, lw=0.6, ls=":",
                               ec=(0.4, 0.4, 0.4), zorder=1))
        ax.text(b[0] + 0.15, b[3] - 0.15, name, ha="left", va="top", fontsize=8, color=(0.2, 0.2, 0.2), zorder=9,
                bbox={"fc": (1.0, 1.0, 1.0, 0.7), "lw": 0.0, "pad": 1.0})


def _draw_walls(ax, scene: SceneGeometry) -> None:
    """Walls (and door frames): triangles crossing the 1 m slice, projected."""
    tri = scene.vertices_w[scene.triangles]
    zmin, zmax = tri[:, :, 2].min(1), tri[:, :, 2].max(1)
    structure = {scene.class_names.index(c) for c in ("wall", "door_frame") if c in scene.class_names}
    walls = np.isin(scene.face_class, list(structure)) & (zmin <= _SLICE_Z_M) & (zmax >= _SLICE_Z_M)
    if walls.any():
        ax.add_collection(PolyCollection(tri[walls][:, :, :2], facecolors=(0.2, 0.2, 0.2), edgecolors=(0.2, 0.2, 0.2),
                                         linewidths=1.2, zorder=3))


def _draw_instances(ax, scene: SceneGeometry) -> list[tuple[float, float]]:
    """Furniture, objects, people: bounding boxes in class colours. Returns the people's
    centres, which ``_draw_markers`` dots on top of everything."""
    people = []
    for inst in scene.instances:
        c = inst.class_name
        if c in STRUCTURE_CLASSES or c == "ceiling":
            continue
        if c == PERSON_CLASS:
            people.append(_draw_person(ax, inst))
        else:
            _draw_item(ax, inst)
    return people


def _draw_person(ax, inst) -> tuple[float, float]:
    """A person's box, translucent red; returns its centre."""
    x0, y0 = inst.aabb_min[:2]
    x1, y1 = inst.aabb_max[:2]
    ax.add_patch(Rectangle((x0, y0), x1 - x0, y1 - y0, fc=(0.9, 0.3, 0.2, 0.5), ec=(0.7, 0.1, 0.1), lw=1.0,
                           zorder=5))
    return (x0 + x1) / 2, (y0 + y1) / 2


def _draw_item(ax, inst) -> None:
    """One piece of furniture or object: its box (objects on top, finer edged), the furniture's
    name, and the receptacle's viewpoints as arrows."""
    c = inst.class_name
    x0, y0 = inst.aabb_min[:2]
    x1, y1 = inst.aabb_max[:2]
    small = c in OBJECT_BY_NAME
    ax.add_patch(Rectangle((x0, y0), x1 - x0, y1 - y0, fc=(*class_color(c), 0.95 if small else 0.8),
                           ec=(0.1, 0.1, 0.1), lw=0.3 if small else 0.6, zorder=4 if small else 2))
    if c in RECEPTACLE_BY_NAME or c in FURNITURE_BY_NAME:
        ax.text((x0 + x1) / 2, (y0 + y1) / 2, c, ha="center", va="center", fontsize=5, zorder=6,
                color=(0.05, 0.05, 0.05))
    if len(inst.viewpoints_w):
        vp = inst.viewpoints_w
        ax.quiver(vp[:, 0], vp[:, 1], np.cos(vp[:, 2]), np.sin(vp[:, 2]), color=(0.1, 0.3, 0.9), scale=40,
                  width=0.002, zorder=5)


def _draw_markers(ax, scene: SceneGeometry, people: list[tuple[float, float]]) -> None:
    """Human anchors as stars, people as dots, the robot's start region dashed."""
    anchors = scene.human_anchors_w
    if len(anchors):
        ax.scatter(anchors[:, 0], anchors[:, 1], marker="*", s=40, c=[(0.85, 0.1, 0.6)], zorder=7)
    if people:
        p = np.array(people)
        ax.scatter(p[:, 0], p[:, 1], marker="o", s=30, c=[(0.8, 0.0, 0.0)], zorder=8)
    sr = np.asarray(scene.robot_start_region_w, np.float64)
    if sr.shape == (2, 2) and np.all(sr[1] > sr[0]):
        ax.add_patch(Rectangle(tuple(sr[0]), *(sr[1] - sr[0]), fill=False, ec=(0.0, 0.0, 0.0), lw=1.4, ls="--",
                               zorder=7))


def _draw_legend(ax) -> None:
    """What each colour and marker means, beside the axes rather than over the home."""
    handles = [
        Patch(fc=(0.75, 0.93, 0.75), label="free (robot centre)"),
        Patch(fc=(0.82, 0.82, 0.82), label="blocked / inflated"),
        Line2D([], [], color=(0.2, 0.2, 0.2), lw=2.5, label="walls (1 m slice)"),
        Patch(fc=(0.6, 0.5, 0.42), ec="k", lw=0.6, label="furniture / receptacles"),
        Patch(fc=(0.8, 0.2, 0.2), ec="k", lw=0.3, label="objects"),
        Line2D([], [], marker="o", ls="", color=(0.8, 0.0, 0.0), label="people"),
        Line2D([], [], marker="*", ls="", color=(0.85, 0.1, 0.6), label="human anchors"),
        Line2D([], [], marker=r"$\rightarrow$", ls="", color=(0.1, 0.3, 0.9), label="viewpoints"),
        Patch(fill=False, ec="k", ls="--", label="robot start region"),
    ]
    ax.legend(handles=handles, loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=7, frameon=False)


def _label_axes(ax, scene: SceneGeometry, lo: np.ndarray, hi: np.ndarray, title: str | None) -> None:
    """Equal aspect, the home's bounds with a 0.3 m margin, axis labels and title."""
    ax.set_aspect("equal")
    ax.set_xlim(lo[0] - 0.3, hi[0] + 0.3)
    ax.set_ylim(lo[1] - 0.3, hi[1] + 0.3)
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_title(title or f"{scene.name}: {scene.num_triangles} triangles, {scene.num_instances} instances",
                 fontsize=9)
