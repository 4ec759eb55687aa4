"""FindPer's controller: the navigation controller with the person as its target."""

from __future__ import annotations

from vilabot_warp.skills.classical.nav import NavConfig, NavController


class FindPersonController(NavController):
    """FindPer: explore until person pixels are seen, walk to within ~0.7 m, face them, stop."""

    mapped_channels = ("person",)
    #: success is measured to the person's centre; the map sees their near surface, so the
    #: centroid of the observed cells (biased ~0.1-0.2 m toward the robot) is the estimate
    default_config = NavConfig(approach_m=0.6, stop_m=0.7, cluster_m=0.9, approach_centre=True)

    def target_cells(self, env, semantic):
        return semantic[self.channel_index["person"]]
