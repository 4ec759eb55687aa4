"""Pickable objects: footprint centred on the origin, bottom at z = 0, filling the catalogue's size.

Most classes are the catalogue's primitive (a cylinder, an ellipsoid or a rounded box). The
classes that a primitive would leave a twin of another class (same primitive, nearly the same
size: ``python -m vilabot_warp.perception.twins``) have a shape of their own, as the real things
do: a banana's curve, a mug's handle, a wine glass's stem, a fork's prongs. RGB randomised over
palettes that classes share leaves a segmenter only shape and context to tell classes apart, so
without these the twins were a coin toss for any segmenter (README, "Perception").

Each shape is built in the unit box ([-0.5, 0.5]^2 x [0, 1]) and scaled to ``spec.size``, so every
object still fills exactly the box that placement, reach and the success tests use.
"""

from __future__ import annotations

import numpy as np
import trimesh

from vilabot_warp.scene.catalog import ObjectSpec
from vilabot_warp.scene.meshes.primitives import (
    OBJECT_CYLINDER_SECTIONS,
    box,
    concatenate,
    cylinder,
    rounded_box,
    segment_cylinder,
    sphere,
)

_S = OBJECT_CYLINDER_SECTIONS


def _torus(major: float, minor: float, z: float, sections: int = 16, tube: int = 8) -> trimesh.Trimesh:
    """A ring of tube radius ``minor`` around a circle of radius ``major`` in the plane at ``z``."""
    ring = trimesh.creation.torus(major_radius=major, minor_radius=minor, major_sections=sections,
                                  minor_sections=tube)
    ring.apply_translation((0.0, 0.0, z))
    return ring


def _stack(rings) -> list[trimesh.Trimesh]:
    """Cylinders of (radius, z0, z1): a turned profile (a cup's taper, a bowl's curve)."""
    return [cylinder(r, z0, z1, _S) for r, z0, z1 in rings]


def _apple():
    return [sphere((0.5, 0.5, 0.42), (0, 0, 0.42)), cylinder(0.04, 0.8, 1.0, 6)]


def _pear():
    return [sphere((0.5, 0.5, 0.3), (0, 0, 0.3)), sphere((0.32, 0.32, 0.25), (0, 0, 0.62)),
            cylinder(0.04, 0.85, 1.0, 6)]


def _banana():
    # A bent capsule: beads along an arc in the footprint's long axis, ends raised.
    t = np.linspace(-1.0, 1.0, 9)
    xs, ys = 0.42 * t, -0.35 + 0.65 * (1.0 - t ** 2)
    return [sphere((0.09, 0.15, 0.5), (x, y, 0.5)) for x, y in zip(xs, ys)]


def _knife():
    return [box((-0.5, -0.5, 0.0), (-0.05, 0.5, 1.0)), box((-0.05, -0.35, 0.0), (0.5, 0.35, 0.25))]


def _spoon():
    return [box((-0.5, -0.15, 0.0), (0.15, 0.15, 0.45)), sphere((0.18, 0.5, 0.5), (0.32, 0, 0.5))]


def _fork():
    prongs = [box((0.2, y - 0.06, 0.0), (0.5, y + 0.06, 0.35)) for y in (-0.4, -0.13, 0.13, 0.4)]
    return [box((-0.5, -0.15, 0.0), (0.05, 0.15, 0.45)), box((0.05, -0.5, 0.0), (0.2, 0.5, 0.45)), *prongs]


def _toothbrush():
    return [box((-0.5, -0.3, 0.0), (0.5, 0.3, 0.35)), box((0.22, -0.5, 0.35), (0.48, 0.5, 1.0))]


def _cup():
    return _stack([(0.36, 0.0, 0.25), (0.42, 0.25, 0.6), (0.5, 0.6, 1.0)])


def _mug():
    handle = [box((0.3, -0.06, 0.2), (0.5, 0.06, 0.3)), box((0.3, -0.06, 0.7), (0.5, 0.06, 0.8)),
              box((0.42, -0.06, 0.2), (0.5, 0.06, 0.8))]
    return [cylinder(0.34, 0.0, 1.0, _S, center=(-0.14, 0.0)), *handle]


def _candle():
    return [cylinder(0.5, 0.0, 0.12, _S), cylinder(0.28, 0.12, 0.88, _S), sphere((0.07, 0.07, 0.06), (0, 0, 0.94))]


def _medicine_bottle():
    return [cylinder(0.5, 0.0, 0.72, _S), cylinder(0.32, 0.72, 1.0, _S)]


def _water_bottle():
    return [cylinder(0.5, 0.0, 0.62, _S), cylinder(0.32, 0.62, 0.78, _S), cylinder(0.18, 0.78, 1.0, _S)]


def _wine_glass():
    return [cylinder(0.34, 0.0, 0.04, _S), cylinder(0.06, 0.04, 0.5, 8), sphere((0.5, 0.5, 0.28), (0, 0, 0.72))]


def _bowl():
    return _stack([(0.25, 0.0, 0.25), (0.38, 0.25, 0.55), (0.5, 0.55, 1.0)])


def _plate():
    return _stack([(0.32, 0.0, 0.5), (0.5, 0.5, 1.0)])


def _donut():
    return [_torus(0.33, 0.17, 0.5).apply_scale((1.0, 1.0, 2.9))]


def _soap():
    return [sphere((0.5, 0.5, 0.5), (0, 0, 0.5))]


def _keys():
    blades = [box((0.0, -0.5, 0.0), (0.5, -0.2, 0.6)), box((0.0, 0.15, 0.0), (0.45, 0.4, 0.6))]
    return [_torus(0.2, 0.08, 0.5).apply_translation((-0.25, 0.0, 0.0)), *blades]


def _bottle_opener():
    return [box((-0.5, -0.3, 0.0), (0.2, 0.3, 0.7)), _torus(0.2, 0.09, 0.5).apply_translation((0.28, 0, 0))]


def _glasses():
    rims = [_torus(0.2, 0.05, 0.5).apply_translation((x, -0.2, 0.0)) for x in (-0.27, 0.27)]
    arms = [box((x - 0.03, -0.2, 0.4), (x + 0.03, 0.5, 0.6)) for x in (-0.47, 0.47)]
    return [*rims, box((-0.07, -0.23, 0.45), (0.07, -0.17, 0.6)), *arms]


def _candy():
    return [sphere((0.28, 0.5, 0.5), (0, 0, 0.5)), sphere((0.22, 0.3, 0.3), (-0.28, 0, 0.5)),
            sphere((0.22, 0.3, 0.3), (0.28, 0, 0.5))]


def _pillow():
    return [sphere((0.5, 0.5, 0.5), (0, 0, 0.5))]


def _bread():
    return [box((-0.5, -0.5, 0.0), (0.5, 0.5, 0.55)),
            segment_cylinder((-0.5, 0, 0.55), (0.5, 0, 0.55), 0.45, 12).apply_scale((1.0, 1.1, 1.0))]


def _headphones():
    t = np.linspace(0.0, np.pi, 7)
    band = [sphere((0.06, 0.1, 0.06), (0.4 * np.cos(a), 0.0, 0.4 + 0.55 * np.sin(a))) for a in t]
    cups = [cylinder(0.25, 0.0, 0.55, 12, center=(x, 0.0)) for x in (-0.35, 0.35)]
    return [*band, *cups]


def _chips():
    return [sphere((0.5, 0.5, 0.45), (0, 0, 0.45)), box((-0.45, -0.1, 0.8), (0.45, 0.1, 1.0))]


def _toy_car():
    wheels = [segment_cylinder((x, -0.5, 0.15), (x, -0.3, 0.15), 0.15, 10) for x in (-0.3, 0.3)]
    wheels += [segment_cylinder((x, 0.3, 0.15), (x, 0.5, 0.15), 0.15, 10) for x in (-0.3, 0.3)]
    return [box((-0.5, -0.35, 0.1), (0.5, 0.35, 0.55)), box((-0.25, -0.3, 0.55), (0.2, 0.3, 1.0)), *wheels]


def _toy_plane():
    return [segment_cylinder((-0.5, 0, 0.45), (0.5, 0, 0.45), 0.12, 10), box((-0.1, -0.5, 0.38), (0.12, 0.5, 0.5)),
            box((-0.5, -0.05, 0.45), (-0.38, 0.05, 1.0)), box((-0.5, -0.22, 0.42), (-0.4, 0.22, 0.5))]


def _notebook():
    rings = [cylinder(0.03, 0.0, 1.0, 6, center=(-0.47, y)) for y in np.linspace(-0.4, 0.4, 6)]
    return [box((-0.42, -0.5, 0.0), (0.5, 0.5, 0.8)), *rings]


def _remote():
    buttons = [box((-0.3, y - 0.04, 0.7), (0.3, y + 0.04, 1.0)) for y in (-0.3, -0.1, 0.1)]
    return [box((-0.5, -0.5, 0.0), (0.5, 0.5, 0.7)), *buttons]


#: Class name -> builder of its parts in the unit box (the others keep the catalogue's primitive).
SHAPES = {
    "apple": _apple, "pear": _pear, "banana": _banana, "knife": _knife, "spoon": _spoon, "fork": _fork,
    "toothbrush": _toothbrush, "cup": _cup, "mug": _mug, "candle": _candle, "medicine_bottle": _medicine_bottle,
    "water_bottle": _water_bottle, "wine_glass": _wine_glass, "bowl": _bowl, "plate": _plate, "donut": _donut,
    "soap": _soap, "keys": _keys, "bottle_opener": _bottle_opener, "glasses": _glasses, "candy": _candy,
    "pillow": _pillow, "bread": _bread, "headphones": _headphones, "chips": _chips, "toy_car": _toy_car,
    "toy_plane": _toy_plane, "notebook": _notebook, "remote": _remote,
}


def _fit(parts, size) -> trimesh.Trimesh:
    """The parts as one mesh, scaled so that its bounds are exactly the footprint-centred box of ``size``."""
    mesh = concatenate(parts)
    lo, hi = mesh.bounds
    v = (mesh.vertices - lo) / (hi - lo)  # unit cube
    w, d, h = size
    v = v * np.array([w, d, h]) - np.array([w / 2, d / 2, 0.0])
    return trimesh.Trimesh(vertices=v, faces=mesh.faces, process=False)


def object_mesh(spec: ObjectSpec) -> trimesh.Trimesh:
    """The class's own shape where it has one (``SHAPES``), else a cylinder, an ellipsoid, or a
    box with rounded vertical edges; either way filling ``spec.size``."""
    w, d, h = spec.size
    if spec.name in SHAPES:
        return _fit(SHAPES[spec.name](), spec.size)
    if spec.shape == "cylinder":
        return cylinder(w / 2, 0.0, h, OBJECT_CYLINDER_SECTIONS, radius_y=d / 2)
    if spec.shape == "sphere":
        return sphere((w / 2, d / 2, h / 2), (0.0, 0.0, h / 2))
    return rounded_box(w, d, h, radius=min(0.2 * min(w, d), 0.02))
