"""Pickable classes that share a shape and size: what RGB randomised by shared palettes leaves a
segmenter to tell them apart by.

    python -m vilabot_warp.perception.twins

A pickable object without a shape of its own (``scene/meshes/objects.py: SHAPES``) is a catalogue
primitive (a sphere, a cylinder or a rounded box filling its size), and five times in seven its
material comes from a palette that all classes share (``sensors/shading.py``). Two classes of the
same primitive and nearly the same size then differ, in five of seven instances, by nothing a pixel
shows but where they stand. A class with a shape of its own is nobody's twin.
"""

from __future__ import annotations

import itertools
import sys

import numpy as np

from vilabot_warp.scene.catalog import OBJECTS
from vilabot_warp.scene.meshes.objects import SHAPES


def shape_twins(objects=OBJECTS, rel_tol: float = 0.15, abs_tol_m: float = 0.02, own_shapes=SHAPES) -> dict[str, list[str]]:
    """Class name -> the other classes of the same primitive whose size differs on no axis by more
    than ``abs_tol_m + rel_tol`` x the larger of the two (m); classes without one, and classes
    with a shape of their own (``own_shapes``), are left out."""
    twins: dict[str, list[str]] = {}
    for a, b in itertools.combinations([o for o in objects if o.name not in own_shapes], 2):
        sa, sb = np.asarray(a.size), np.asarray(b.size)
        if a.shape == b.shape and np.all(np.abs(sa - sb) <= abs_tol_m + rel_tol * np.maximum(sa, sb)):
            twins.setdefault(a.name, []).append(b.name)
            twins.setdefault(b.name, []).append(a.name)
    return twins


def main() -> int:
    twins = shape_twins()
    plain = [o for o in OBJECTS if o.name not in SHAPES]
    exact = sum(1 for a, b in itertools.combinations(plain, 2) if a.shape == b.shape and a.size == b.size)
    print(f"{len(SHAPES)} of {len(OBJECTS)} pickable classes have a shape of their own; {len(twins)} of the other "
          f"{len(plain)} have a twin of the same primitive within 15% + 2 cm on every axis; {exact} pairs are "
          "the same primitive of the same size")
    for name in sorted(twins):
        print(f"  {name}: {', '.join(twins[name])}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
