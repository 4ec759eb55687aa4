"""FindPer: find the person in an unseen home and stop near them, facing them.

Description:
    The robot starts somewhere in the home and explores until it sees the person, then walks up
    to them and stops. Actions: stop, move_forward (0.25 m), turn_left, turn_right (10 deg).
    Observations: depth, one semantic channel (``person``: every pixel of class person), the pose
    relative to the start and the joint states.

Randomizations:
    Which person of the home (when it has several); the start cell (uniform over free cells of
    the home's robot start region, at least 1 m of geodesic distance from the goal, never
    nearer: a draw without such a cell is drawn again) and heading (uniform). In V2 (``EnvConfig.humans_walk``) the person walks to another activity spot.

Success:
    On ``stop``: the horizontal distance from the base centre to the person's centre is at most
    1 m, and the person's centre is within half the camera hfov (21 deg) of the camera heading.
"""

from __future__ import annotations

import numpy as np
import torch

from vilabot_warp.robot.arm import STOW_LIFT_M, STOW_TILT_RAD
from vilabot_warp.skills.base import (
    NAV_ACTIONS,
    EpisodeSpec,
    NoEpisode,
    Outcome,
    SkillTask,
    facing,
    far_start,
    ring_points,
)

SUCCESS_DISTANCE_M = 1.0


class FindPer(SkillTask):
    name = "find_per"
    action_names = NAV_ACTIONS
    channels = ("person",)
    embeddings = ()
    terminal_action = "stop"
    navigates = True

    def sample_episode(self, scene, rng):
        if len(scene.people) == 0:
            raise NoEpisode(f"home {scene.scene.name!r} has no person")
        pid = int(rng.choice(scene.people))
        goals = ring_points(scene.center[pid, :2], radii=(0.5, 0.75, 0.95))
        goals = goals[scene.is_free(goals)]
        if len(goals) == 0:
            raise NoEpisode("no free cell within 1 m of the person")
        geo = scene.geodesic(goals, f"person:{pid}")
        xy, yaw = far_start(scene, rng, geo, min_distance_m=1.0)
        return EpisodeSpec(start_xy=xy, start_yaw=yaw, head_tilt=STOW_TILT_RAD, lift=STOW_LIFT_M,
                           person=pid, classes={"person": "person"}, geo_goals=goals, geo_key=str(pid))

    def stage_goal(self, scene, goal, robot_xy, person_xy):
        goals = _goal_ring(scene, person_xy)
        key = f"person_at:{person_xy[0]:.3f},{person_xy[1]:.3f}"
        return EpisodeSpec(start_xy=robot_xy, start_yaw=0.0, person=goal.person, classes={"person": "person"},
                           geo_goals=goals, geo_key=key)

    def on_person_walk(self, spec, scene):
        # The person ends up elsewhere: the geodesic shaping aims at where the walk ends.
        end = spec.walk_path[-1, :2]
        goals = ring_points(end)
        spec.geo_goals = goals[scene.is_free(goals)]
        spec.geo_key = f"person_walk:{end[0]:.3f},{end[1]:.3f}"
        return spec

    def evaluate(self, env, ended):
        return Outcome.of(person_reached(env.state.base_xy, env.camera_yaw(), env.state.human_xy, env.half_fov))


def _goal_ring(scene, person_xy) -> np.ndarray:
    """The free points 0.5-0.95 m around a person, m (the shaping goal)."""
    goals = ring_points(np.asarray(person_xy, np.float32), radii=(0.5, 0.75, 0.95))
    return goals[scene.is_free(goals)]


def person_reached(base_xy, cam_yaw, person_xy, half_fov) -> torch.Tensor:
    """(N,) bool: within SUCCESS_DISTANCE_M of the person and facing them."""
    near = torch.linalg.norm(person_xy - base_xy, dim=-1) <= SUCCESS_DISTANCE_M
    return near & facing(base_xy, cam_yaw, person_xy[:, None, :], half_fov)[:, 0]



