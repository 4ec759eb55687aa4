"""FindTar's controller: the navigation controller with a target receptacle as its target."""

from __future__ import annotations

from vilabot_warp.skills.classical.nav import NavController


class FindTargetController(NavController):
    """FindTar: explore until a target receptacle is seen, approach it, face it, stop."""

    mapped_channels = ("target_receptacle",)

    def target_cells(self, env, semantic):
        return semantic[self.channel_index["target_receptacle"]]
