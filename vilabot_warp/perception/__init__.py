"""Perception: what turns the robot's RGB (and depth) into the class ids the skills read.

Today this holds the segmenter protocol the env calls with ``segmentation="predicted"``; the
learned segmenter trained on rendered RGB of the training homes will live here too.
"""

from vilabot_warp.perception.segmenter import Segmenter

__all__ = ["Segmenter"]
