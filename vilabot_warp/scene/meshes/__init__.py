"""Shape recipes: catalogue shapes, structure and people as ``trimesh.Trimesh`` (metres, Z-up).

Every recipe builds in its item's *local frame*: the footprint is centred on the origin, the
floor is z = 0, width runs along x and depth along y (the catalogue's ``size`` at yaw 0). The
front of a piece of furniture (where you sit, open a shelf, stand at a counter) faces -y; its
back (seat back, headboard, shelf back) is at +y. A person's local frame instead faces +x,
so a person's yaw is the direction they face (``conventions``: yaw counter-clockwise from +X).

Meshes are plain triangles, counter-clockwise seen from outside. Recipes that use booleans
(walls with doorways, the sink basin, the bathtub) go through manifold3d and are put into a
canonical vertex/face order afterwards, so the same inputs give the same arrays bit for bit.

One module per kind of thing; import them all from here (``from vilabot_warp.scene import
meshes``):

- ``primitives``: boxes, cylinders, ellipsoids, limbs, rounded prisms, floor quads, booleans;
- ``structure``: walls with doorways, door frames;
- ``furniture``: one builder per furniture shape family, and the surfaces objects rest on;
- ``objects``: pickable objects;
- ``people``: the articulated humanoid in its postures.
"""

from vilabot_warp.scene.meshes.furniture import Surface, furniture_mesh, surfaces, tv_local_offset
from vilabot_warp.scene.meshes.objects import object_mesh
from vilabot_warp.scene.meshes.people import COUNTER_STAND_OFF_M, THIGH_M, person_parts
from vilabot_warp.scene.meshes.primitives import (
    KNOB_SECTIONS,
    LEG_SECTIONS,
    LIMB_SECTIONS,
    OBJECT_CYLINDER_SECTIONS,
    OBJECT_SPHERE_RINGS,
    OBJECT_SPHERE_SECTIONS,
    box,
    canonical,
    concatenate,
    cylinder,
    difference,
    floor_quad,
    rounded_box,
    segment_cylinder,
    sphere,
    transformed,
)
from vilabot_warp.scene.meshes.structure import (
    DOOR_HEIGHT_M,
    WALL_HEIGHT_M,
    WALL_THICKNESS_M,
    door_frame,
    wall,
)

__all__ = [
    "COUNTER_STAND_OFF_M", "DOOR_HEIGHT_M", "KNOB_SECTIONS", "LEG_SECTIONS", "LIMB_SECTIONS",
    "OBJECT_CYLINDER_SECTIONS", "OBJECT_SPHERE_RINGS", "OBJECT_SPHERE_SECTIONS", "THIGH_M",
    "WALL_HEIGHT_M", "WALL_THICKNESS_M", "Surface", "box", "canonical", "concatenate", "cylinder",
    "difference", "door_frame", "floor_quad", "furniture_mesh", "object_mesh", "person_parts",
    "rounded_box", "segment_cylinder", "sphere", "surfaces", "transformed", "tv_local_offset", "wall",
]
