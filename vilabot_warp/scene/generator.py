"""Procedural homes: floor plan, doorways, furniture, people, viewpoints, objects on surfaces.

``generate_layout(name, seed)`` builds a ``HomeLayout`` (every instance with its meshes and
metadata, what the USD writer writes); ``generate_home`` returns its ``SceneGeometry``, the same
thing loading the written ``.usda`` gives. The same (name, seed) gives the same home, bit for
bit, in any process.

This module is the stable import path; the generator itself is the ``scene.generation``
package, one module per stage (its docstring gives the shape), and the placement rules it reads
are catalogue data in ``scene.placement_rules``.
"""

from vilabot_warp.scene.generation.home import generate_home, generate_layout
from vilabot_warp.scene.generation.layout import (
    Door,
    HomeConfig,
    HomeLayout,
    HumanAnchor,
    Part,
    PlacedInstance,
    Room,
    room_kind,
)

__all__ = ["Door", "HomeConfig", "HomeLayout", "HumanAnchor", "Part", "PlacedInstance", "Room",
           "generate_home", "generate_layout", "room_kind"]
