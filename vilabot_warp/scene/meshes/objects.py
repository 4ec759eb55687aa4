"""Pickable objects: footprint centred on the origin, bottom at z = 0, from the catalogue's shape."""

from __future__ import annotations

import trimesh

from vilabot_warp.scene.catalog import ObjectSpec
from vilabot_warp.scene.meshes.primitives import OBJECT_CYLINDER_SECTIONS, cylinder, rounded_box, sphere


def object_mesh(spec: ObjectSpec) -> trimesh.Trimesh:
    """A cylinder, an ellipsoid, or a box with rounded vertical edges, filling ``spec.size``."""
    w, d, h = spec.size
    if spec.shape == "cylinder":
        return cylinder(w / 2, 0.0, h, OBJECT_CYLINDER_SECTIONS, radius_y=d / 2)
    if spec.shape == "sphere":
        return sphere((w / 2, d / 2, h / 2), (0.0, 0.0, h / 2))
    return rounded_box(w, d, h, radius=min(0.2 * min(w, d), 0.02))
