"""FindObj's controller: the navigation controller with a goal object on a start receptacle as its target."""

from __future__ import annotations

import numpy as np

from vilabot_warp.skills.classical.nav import NavController
from vilabot_warp.skills.classical.path_planning import within


class FindObjectController(NavController):
    """FindObj: explore until a goal object is seen on a start-receptacle instance, approach to
    ``approach_m`` of the object's observed cells, face it, stop.

    An object counts as "on a start receptacle" when some start-receptacle cell lies within
    ``on_m`` of it in the map. Start receptacles are the inspect channel: the search looks at
    each from close by before it gives up on them (small objects show only from near).
    """

    mapped_channels = ("goal_object", "start_receptacle")
    inspect_channel = "start_receptacle"
    #: an object cell within this of a start-receptacle cell is on it, m
    on_m: float = 0.3

    def target_cells(self, env, semantic):
        obj = semantic[self.channel_index["goal_object"]]
        rec = semantic[self.channel_index["start_receptacle"]]
        if not obj.any() or not rec.any():
            return np.zeros_like(obj)
        near_rec = within(rec, self.on_m, self.config.map.cell_m)
        return obj & near_rec
