"""``scene.meshes.objects``: every pickable class's mesh fills the catalogue's size exactly, and
the classes with a shape of their own are no longer the primitive their twin is."""

from __future__ import annotations

import numpy as np
import pytest

from vilabot_warp.scene.catalog import OBJECT_BY_NAME, OBJECTS
from vilabot_warp.scene.meshes.objects import SHAPES, object_mesh


@pytest.mark.parametrize("spec", OBJECTS, ids=lambda s: s.name)
def test_every_object_fills_its_catalogue_box(spec):
    """Placement, reach and the success tests use the catalogue's box: the mesh's bounds are it,
    footprint centred on the origin, bottom at z = 0 (a class of its own shape exactly; the
    low-tessellation ellipsoid's equator lies between its rings, 2.5% inside)."""
    mesh = object_mesh(spec)
    w, d, h = spec.size
    box = np.array([[-w / 2, -d / 2, 0.0], [w / 2, d / 2, h]])
    np.testing.assert_allclose(mesh.bounds, box, atol=1e-9 if spec.name in SHAPES else 0.026 * max(spec.size))
    assert np.isfinite(mesh.vertices).all() and len(mesh.faces) > 0


def test_own_shapes_differ_from_the_primitive():
    """A mug is not the soda can's cylinder, nor a cup; a fork is not the spoon, a banana not the knife: within
    the same box, their convex hulls fill different shares of it."""

    def hull_share(name):
        spec = OBJECT_BY_NAME[name]
        return object_mesh(spec).convex_hull.volume / float(np.prod(spec.size))

    assert set(SHAPES) <= set(OBJECT_BY_NAME)
    for a, b in (("mug", "soda_can"), ("fork", "spoon"), ("banana", "knife"), ("cup", "soda_can"),
                 ("wine_glass", "water_bottle")):
        assert abs(hull_share(a) - hull_share(b)) > 0.05, (a, b)
