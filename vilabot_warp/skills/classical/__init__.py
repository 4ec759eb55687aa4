"""The classical skills: a semantic map, frontier exploration, shortest paths, heuristic controllers.

One controller per file, all of them ``protocol.Controller`` (``reset``, ``act``) reading only
the env's observation through ``observation.Observation``:

- ``nav``: ``NavController`` (map, explore, approach, stop), specialised by ``find_person``,
  ``find_object`` and ``find_target``;
- ``gaze``, ``pick``, ``place``: image-space controllers with their constants in
  ``GazeConfig``, ``PickConfig`` and ``PlaceConfig``.

``make_controller(skill, ...)`` (``factory``) builds the one a skill needs.
"""

from vilabot_warp.skills.classical.factory import make_controller
from vilabot_warp.skills.classical.protocol import Controller

__all__ = ["Controller", "make_controller"]
