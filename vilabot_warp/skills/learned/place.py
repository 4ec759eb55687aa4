"""PlaceObj's part of the learned memory: the classical controller's tests, decided, and a teacher
that decides from them.

Why: the classical PlaceObj (85.5% on the test homes) decides from a handful of tests of the
current image and a small memory (the highest part of the target seen, the farthest point of it
on the arm's line, the tilt it was last seen at, whether it looked above the view, the last arm
goal, the last two turns, whether the last motion was refused). A student given the pooled image
and its joints had to rebuild those from pixels and reached 77.3% in 60-75 steps where the
classical skill takes 16. So the memory runs the controller's own tests on the robot's own depth,
segmentation, pose and joints (nothing privileged), moves the controller's memory on with the
actions actually taken, and hands the tests over (``PlaceMemory.observe``;
``MemoryConfig.place_summary``; the columns are ``skills.classical.place``'s ``REFUSED`` ..
``TO_PERSON``). Every test is decided whatever rule fires, so a student must still learn the
rules' order. The teacher (``PlaceTeacher``) is ``place_rule`` of those tests: the classical
controller's action, as a function of the student's input.
"""

from __future__ import annotations

import numpy as np
import torch

from vilabot_warp.errors import UserError
from vilabot_warp.sensors.types import CameraIntrinsics
from vilabot_warp.skills.classical.observation import Observation
from vilabot_warp.skills.classical.place import TESTS_WIDTH, PlaceController, place_rule
from vilabot_warp.skills.classical.protocol import action_array, env_id_array

PLACE_WIDTH = TESTS_WIDTH


class PlaceMemory:
    """The classical PlaceObj's tests for a batch of ``num_envs`` robots.

    ``observe(obs)`` -> (N, PLACE_WIDTH) float32 (kept as ``features``); ``commit(actions)`` after
    each step with the actions taken; ``reset(env_ids)`` at episode starts.
    """

    def __init__(self, num_envs: int, channels, action_names, intrinsics: CameraIntrinsics):
        self.controller = PlaceController(num_envs, tuple(channels), tuple(action_names), intrinsics)
        self.channels, self.action_names, self.intrinsics = tuple(channels), tuple(action_names), intrinsics
        self.features = np.zeros((num_envs, PLACE_WIDTH), np.float32)

    def reset(self, env_ids) -> None:
        self.controller.reset(env_id_array(env_ids))

    def observe(self, obs) -> np.ndarray:
        ob = Observation.from_obs(obs, self.channels, self.intrinsics)
        for e in range(ob.num_envs):
            self.features[e] = self.controller.tests(e, ob)
            self.controller.remember_pose(e, ob)
        return self.features.copy()

    def commit(self, actions) -> None:
        for e, a in enumerate(action_array(actions)):
            self.controller.remember_action(e, int(a))


class PlaceTeacher:
    """The classical controller's rule on the memory's tests (``memory``: the student's
    ``EgoMapMemory``, after ``observe``). ``act(groups)``, ``taken``, ``reset`` and ``rule`` (each
    env's last rule code) as the field teacher's."""

    def __init__(self, memory, action_names):
        if getattr(memory, "place", None) is None:
            raise UserError("the place teacher needs a memory with place_summary "
                            "(policy.memory_config('place_obj'))")
        self.memory = memory
        self.num_envs = memory.num_envs
        self.ids = memory.place.controller.actions
        if tuple(action_names) != memory.place.action_names:
            raise UserError(f"the place teacher's actions {tuple(action_names)} are not its memory's "
                            f"{memory.place.action_names}")
        self.rule = np.zeros(self.num_envs, np.int8)

    def reset(self, env_ids) -> None:
        env_id_array(env_ids)  # nothing of its own: the memory restarts

    def taken(self, actions) -> None:
        action_array(actions)  # the memory is told by the student's commit

    def act(self, groups=None, active=None) -> torch.Tensor:
        out = np.empty(self.num_envs, np.int64)
        for e, tests in enumerate(self.memory.place.features):
            out[e], self.rule[e] = place_rule(tests, self.ids)
        return torch.from_numpy(out)
