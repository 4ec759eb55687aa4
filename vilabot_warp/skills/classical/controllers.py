"""Deprecated home of the classical controllers, kept as a re-export while callers move.

Each controller now has its own file in ``vilabot_warp.skills.classical`` (``nav``,
``find_person``, ``find_object``, ``find_target``, ``gaze``, ``pick``, ``place``), with the
shared ``protocol`` and ``observation``; build them with
``from vilabot_warp.skills.classical import make_controller``. Import from those instead: this
module will go.
"""

from vilabot_warp.sensors.camera import project_points
from vilabot_warp.skills.classical.factory import make_controller
from vilabot_warp.skills.classical.find_object import FindObjectController
from vilabot_warp.skills.classical.find_person import FindPersonController
from vilabot_warp.skills.classical.find_target import FindTargetController
from vilabot_warp.skills.classical.gaze import GazeConfig, GazeController
from vilabot_warp.skills.classical.nav import STOP_AT_TARGET, STOP_EXHAUSTED, NavConfig, NavController
from vilabot_warp.skills.classical.observation import Observation, nearest_blob, read_proprio
from vilabot_warp.skills.classical.pick import PickConfig, PickController
from vilabot_warp.skills.classical.place import PlaceConfig, PlaceController
from vilabot_warp.skills.classical.protocol import Controller, env_id_array

#: The old name of PickController.
ScriptedImageController = PickController

__all__ = [
    "STOP_AT_TARGET", "STOP_EXHAUSTED", "Controller", "FindObjectController", "FindPersonController",
    "FindTargetController", "GazeConfig", "GazeController", "NavConfig", "NavController", "Observation",
    "PickConfig", "PickController", "PlaceConfig", "PlaceController", "ScriptedImageController",
    "env_id_array", "make_controller", "nearest_blob", "project_points", "read_proprio",
]
