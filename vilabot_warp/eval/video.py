"""An MP4 of a composed episode: what the robot saw beside where it went, one frame per trace row.

Each frame has the robot's camera, re-rendered from the ``EpisodeTrace`` (depth | segmentation |
RGB, stacked on the left) beside the home from above with the path so far (coloured by leg as in
``eval.figures``), the robot and its field of view, and the person; the header says the home, the
request, the step, the current skill with what it seeks, and the plan step it carries out.

Speed: the home is drawn once into one matplotlib figure and kept as a background; per frame only
the path, the markers and the header are drawn over it (Agg blitting), the camera images are pasted
into the pixel buffer with numpy, and the cameras are cast in batches of rows.
"""

from __future__ import annotations

import textwrap
from pathlib import Path

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import Patch, Polygon

from vilabot_warp.eval.figures import (
    CROSS,
    LEG_COLORS,
    TICK,
    caster_scene_index,
    class_palette,
    depth_to_rgb,
    draw_home,
    home_of,
    path_spans,
    plan_step_text,
    render_rows,
    skill_label,
    stage_legs,
)

VIEWS = ("depth", "segmentation", "rgb")
_DPI = 100
_PAD, _LABEL, _HEADER, _FOOTER = 8, 16, 44, 24
#: The field-of-view wedge drawn on the map, m.
_WEDGE_M = 1.0


def _round16(n: int) -> int:
    """Frame sides are multiples of 16, so ffmpeg never rescales (a rescale would blur the views)."""
    return -(-int(n) // 16) * 16


def _fill_box(ax, box_aspect: float) -> None:
    """Widen the shorter of the axes' limits so the home keeps its aspect and fills the whole box:
    a box shrunk by ``set_aspect`` let the animated artists (clipped to the full box) spill out."""
    (x0, x1), (y0, y1) = ax.get_xlim(), ax.get_ylim()
    w, h = x1 - x0, y1 - y0
    if w / h < box_aspect:
        grow = (h * box_aspect - w) / 2
        ax.set_xlim(x0 - grow, x1 + grow)
    else:
        grow = (w / box_aspect - h) / 2
        ax.set_ylim(y0 - grow, y1 + grow)


def _fit_text(text, head: str, body: str, tail: str, right_px: float, renderer) -> None:
    """Set ``text`` to head + body + tail, shortening the body (at word ends, "...") until the
    text ends left of ``right_px``: a long request is cut short rather than cut off at the edge."""
    words = len(body)
    text.set_text(head + body + tail)
    while words > 10 and text.get_window_extent(renderer).x1 > right_px:
        words -= 8
        text.set_text(head + textwrap.shorten(body, width=words, placeholder=" ...") + tail)


class EpisodeFrames:
    """The video frames of one episode, as (H, W, 4) uint8 RGBA arrays, alpha 255 (iterate; ``len``
    is the number of rows).

    Args:
        trace: an ``EpisodeTrace``.
        scene: the env's ``SceneIndex`` or a ``SceneGeometry``; caster: a ``RayCaster`` holding it.
        scene_index: the home's index in the caster (``eval.figures.caster_scene_index``).
        rows_per_cast: rows rendered in one batched cast (bounds memory: ~0.5 MB a row at 160x120).
        depth_range_m: depth shown from black-blue (0 m) to yellow (this far and beyond): indoors the
            camera's 10 m range left every picture dark.

    Attributes:
        boxes: name -> (top, left, height, width) pixel box of "depth", "segmentation", "rgb", "map".
        zoom: integer upscale of the camera images (small policy images are hard to watch).
    """

    def __init__(self, trace, scene, caster, scene_index: int | None = None, rows_per_cast: int = 64,
                 depth_range_m: float = 5.0):
        self.trace, self.caster = trace, caster
        self.depth_range_m = float(min(depth_range_m, caster.intrinsics.max_range_m))
        self.index = caster_scene_index(scene, caster, scene_index)
        self.rows_per_cast = int(rows_per_cast)
        self.geometry, free, origin, cell = home_of(scene)
        self.palette = class_palette(caster.class_names)
        # Where each instance stood (xy of its box centre): a moved object is drawn from there.
        self._centres = np.zeros((len(self.geometry.instances) + 1, 2))
        for inst in self.geometry.instances:
            self._centres[inst.id] = 0.5 * (inst.aabb_min[:2] + inst.aabb_max[:2])
        h, w = caster.intrinsics.height, caster.intrinsics.width
        self.zoom = max(1, 240 // h)
        vh, vw = h * self.zoom, w * self.zoom
        self.boxes = {name: (_HEADER + k * (_LABEL + vh) + _LABEL, _PAD, vh, vw) for k, name in enumerate(VIEWS)}
        map_h = 3 * (_LABEL + vh)
        lo, hi = self.geometry.bounds_w()
        aspect = float(np.clip((hi[0] - lo[0]) / max(hi[1] - lo[1], 1e-3), 0.75, 1.6))
        map_w = int(map_h * aspect)
        self.boxes["map"] = (_HEADER, 2 * _PAD + vw, map_h, map_w)
        self.size = (_round16(_HEADER + map_h + _FOOTER), _round16(3 * _PAD + vw + map_w))
        self._build_figure(free, origin, cell)

    def __len__(self) -> int:
        return len(self.trace.base_xy)

    def _build_figure(self, free, origin, cell) -> None:
        """The static picture (home, labels, request) and the artists redrawn every frame."""
        height, width = self.size
        fig = Figure(figsize=(width / _DPI, height / _DPI), dpi=_DPI, facecolor="white")
        self.canvas = FigureCanvasAgg(fig)
        top, left, mh, mw = self.boxes["map"]
        ax = fig.add_axes((left / width, 1 - (top + mh) / height, mw / width, mh / height))
        draw_home(ax, self.geometry, free, origin, cell)
        ax.set_axis_off()
        _fill_box(ax, mw / mh)
        for name in VIEWS:
            t, x, _, _ = self.boxes[name]
            label = {"rgb": "RGB", "depth": f"depth (0\u2013{self.depth_range_m:g} m)"}.get(name, name)
            fig.text(x / width, 1 - (t - 2) / height, label, fontsize=8, va="bottom")
        tr = self.trace
        title = fig.text(_PAD / width, 1 - 4 / height, "", fontsize=9, va="top", fontweight="bold")
        _fit_text(title, f"{tr.scene}  episode {tr.episode}  {tr.task}: \u201c", str(tr.query), "\u201d",
                  width - _PAD, self.canvas.get_renderer())
        self.spans = path_spans(tr)
        _, names = stage_legs(tr)
        keys = [Line2D([], [], color=LEG_COLORS[g], lw=2, label=names[g]) for g in sorted({s[0] for s in self.spans})]
        keys += [Line2D([], [], marker="o", ls="", color="black", label="robot"),
                 Patch(fc=(1.0, 0.85, 0.2, 0.45), ec="0.4", label="camera's field of view"),
                 Line2D([], [], marker="*", ls="", ms=10, color="#de2d26", mec="black", label="person"),
                 Line2D([], [], marker="D", ls="", color="#fdae6b", mec="black", label="object moved")]
        # Under the map, not over it: the footer band is reserved for it.
        fig.legend(handles=keys, loc="lower left", bbox_to_anchor=(left / width, 0.0), ncol=len(keys),
                   fontsize=8, frameon=False, handlelength=1.5, borderaxespad=0.2)
        self.paths = [ax.plot([], [], "-", lw=1.8, color=LEG_COLORS[leg], animated=True)[0] for leg, _, _ in self.spans]
        self.wedge = ax.add_patch(Polygon(np.zeros((3, 2)), closed=True, fc=(1.0, 0.85, 0.2, 0.45), ec="0.4",
                                          lw=0.5, animated=True))
        self.robot = ax.plot([], [], "o", ms=7, color="black", animated=True)[0]
        self.person = ax.plot([], [], "*", ms=13, color="#de2d26", mec="black", mew=0.5, animated=True)[0]
        self.object = ax.plot([], [], "D", ms=6, color="#fdae6b", mec="black", animated=True)[0]
        # The stage line changes a few times an episode, so it is baked into the background (one
        # per stage and outcome); only the step count is drawn every frame (glyphs are slow).
        self.stage_line = fig.text(120 / width, 1 - 24 / height, "", fontsize=9, va="top")
        self.step_text = fig.text(_PAD / width, 1 - 24 / height, "", fontsize=9, va="top", animated=True)
        self.ax = ax
        self.canvas.draw()
        self._base = self.canvas.copy_from_bbox(fig.bbox)
        self._backgrounds: dict[tuple, object] = {}

    def _stage_text(self, t: int) -> tuple[tuple, str]:
        """(key, words) of row ``t``'s stage: the skill and what it seeks, the plan step, and on the
        stage's last row its outcome."""
        tr = self.trace
        n = len(tr.stage_names)
        if not n:
            return (-1, False), ""
        k = int(np.clip(tr.stage_of_row[t], 0, n - 1))
        end = t == int(tr.stage_end[k])
        line = f"stage {k + 1}/{n} {skill_label(tr.stage_names[k])}: {tr.goal_text[k]}"
        if end:
            line += f"  {TICK if tr.stage_success[k] else CROSS}"
        step = plan_step_text(tr, k)
        return (k, end), line + (f"   plan: {step}" if step else "")

    def _background(self, t: int):
        """The static picture with row ``t``'s stage line (made once per stage and outcome)."""
        key, words = self._stage_text(t)
        if key not in self._backgrounds:
            self.canvas.restore_region(self._base)
            _fit_text(self.stage_line, "", words, "", self.size[1] - _PAD, self.canvas.get_renderer())
            self.canvas.figure.draw_artist(self.stage_line)
            self._backgrounds[key] = self.canvas.copy_from_bbox(self.canvas.figure.bbox)
        return self._backgrounds[key]

    def _draw_map(self, t: int) -> np.ndarray:
        """Draw row ``t``'s header, path, robot and person over its background; returns the canvas's
        own (H, W, 4) RGBA buffer (overwritten by the next call)."""
        tr = self.trace
        xy = tr.base_xy
        self.canvas.restore_region(self._background(t))
        for line, (_, a, b) in zip(self.paths, self.spans):
            line.set_data(xy[a:min(b, t) + 1, 0], xy[a:min(b, t) + 1, 1])
        yaw = float(tr.base_yaw[t] + tr.head_pan[t])
        half = np.radians(self.caster.intrinsics.hfov_deg) / 2
        rays = _WEDGE_M * np.array([(np.cos(yaw + d), np.sin(yaw + d)) for d in (-half, half)])
        self.wedge.set_xy(np.array([xy[t], xy[t] + rays[0], xy[t] + rays[1]]))
        self.robot.set_data([xy[t, 0]], [xy[t, 1]])
        self.person.set_data([tr.person_xy[t, 0]], [tr.person_xy[t, 1]])
        oid = int(tr.moved_object[t])
        at = self._centres[oid] + tr.object_motion[t, :2] if oid else np.full(2, np.nan)
        self.object.set_data([at[0]], [at[1]])
        self.step_text.set_text(f"step {t}/{len(self) - 1}")
        for artist in (*self.paths, self.wedge, self.robot, self.person, self.object):
            self.ax.draw_artist(artist)
        self.canvas.figure.draw_artist(self.step_text)
        return np.asarray(self.canvas.buffer_rgba())

    def views(self, images, j: int) -> dict[str, np.ndarray]:
        """Camera row ``j`` of ``images`` (a ``SensorImages``) as the three panels, zoomed, uint8."""
        z = self.zoom
        panels = {"depth": depth_to_rgb(images.depth[j], self.depth_range_m),
                  "segmentation": self.palette[images.class_id[j]], "rgb": images.rgb[j]}
        return {k: np.repeat(np.repeat(v, z, axis=0), z, axis=1) for k, v in panels.items()}

    def __iter__(self):
        for start in range(0, len(self), self.rows_per_cast):
            rows = np.arange(start, min(start + self.rows_per_cast, len(self)))
            images = render_rows(self.trace, self.caster, rows, self.index)
            for j, t in enumerate(rows):
                frame = self._draw_map(int(t))
                for name, panel in self.views(images, j).items():
                    top, left, h, w = self.boxes[name]
                    frame[top:top + h, left:left + w, :3] = panel
                # RGBA as the canvas holds it: dropping alpha is a strided copy, ~10 ms a frame.
                yield frame.copy()


def write_episode_video(trace, scene, caster, out_mp4: str | Path, fps: int = 10, scene_index: int | None = None,
                        quality: int = 8) -> Path:
    """Write ``trace`` as an H.264 MP4 (one frame per row) to ``out_mp4``; returns the path.

    Args: as ``EpisodeFrames``; ``fps``: frames (env steps) a second; ``quality``: imageio's 0..10
    (8: sharp class edges, x264 CRF 10).
    """
    import imageio.v2 as imageio

    out_mp4 = Path(out_mp4)
    frames = EpisodeFrames(trace, scene, caster, scene_index=scene_index)
    if not len(frames):
        raise ValueError(f"{out_mp4}: the trace of {trace.scene} episode {trace.episode} has no rows")
    out_mp4.parent.mkdir(parents=True, exist_ok=True)
    # macro_block_size=1: the frame is already a multiple of 16, and imageio must not resize it.
    with imageio.get_writer(out_mp4, format="FFMPEG", mode="I", fps=fps, codec="libx264", quality=quality,
                            pixelformat="yuv420p", macro_block_size=1, ffmpeg_log_level="error",
                            ffmpeg_params=["-preset", "veryfast"]) as writer:
        for frame in frames:
            writer.append_data(frame)
    return out_mp4
