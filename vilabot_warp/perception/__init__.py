"""Perception: what turns the robot's RGB (and depth) into the class ids the skills read.

``segmenter`` holds the protocol the env calls with ``segmentation="pred"`` and the learned
segmenter's loader; ``unet`` the network; ``views`` and ``dataset`` the rendered training and
test images; ``train`` the training loop and scoring; ``color_baseline`` the colour-only
classifier it is measured against; ``metrics`` the scores; ``confidence`` the sweep that chose
the per-pixel confidence threshold ``--seg pred`` applies; ``vocabulary`` the classes a home's
object and receptacle lists leave the segmenter there; ``render_cli`` the ``vilabot render``
command with ``--seg pred``. ``vilabot perception train|eval`` (``eval/perception_cli.py``)
drives them.
"""

from vilabot_warp.perception.segmenter import Segmenter

__all__ = ["Segmenter"]
