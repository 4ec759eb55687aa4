"""FindTar: carry the held object to a receptacle of the target category; stop at a viewpoint.

Description:
    The robot holds an object (arm stowed) and explores until it reaches one of the viewpoints
    of any receptacle of the target category. Actions: stop, move_forward, turn_left,
    turn_right. Observations: depth, one semantic channel (``target_receptacle``: all instances
    of the target category), pose relative to the start, joints, and the text embedding of the
    target-receptacle category name.

Randomizations:
    The held object (uniform over the home's objects), the target category (uniform over the
    categories of receptacles with viewpoints other than the one the object came from, when
    there is another), the start cell and heading as in FindPer.

Success:
    On ``stop``: the base centre is within 0.1 m of a viewpoint of a receptacle of the target
    category.
"""

from __future__ import annotations

import numpy as np

from vilabot_warp.robot.arm import STOW_LIFT_M, STOW_TILT_RAD
from vilabot_warp.skills.base import (
    NAV_ACTIONS,
    EpisodeSpec,
    NoEpisode,
    Outcome,
    SkillTask,
    far_start,
    near_any,
)

VIEWPOINT_RADIUS_M = 0.1


def category_viewpoints(scene, category: str) -> np.ndarray:
    """(K, 2) viewpoints of every receptacle of ``category``."""
    rows = [scene.viewpoints(r)[:, :2] for r in scene.receptacles if scene.class_name(r) == category]
    return np.concatenate(rows).astype(np.float32) if rows else np.zeros((0, 2), np.float32)


def pick_target_category(scene, rng, exclude: str | None, max_top_m: float | None = None) -> str:
    cats = sorted({scene.class_name(r) for r in scene.receptacles
                   if max_top_m is None or scene.aabb[r, 1, 2] <= max_top_m})
    if not cats:
        raise NoEpisode(f"home {scene.scene.name!r} has no receptacle with viewpoints")
    others = [c for c in cats if c != exclude] or cats
    return str(others[int(rng.integers(len(others)))])


class FindTar(SkillTask):
    name = "find_tar"
    action_names = NAV_ACTIONS
    channels = ("target_receptacle",)
    embeddings = ("target_receptacle",)
    terminal_action = "stop"
    navigates = True

    def sample_episode(self, scene, rng):
        held = int(rng.choice(scene.objects)) if len(scene.objects) else 0
        exclude = scene.class_name(scene.object_on[held]) if held else None
        category = pick_target_category(scene, rng, exclude)
        vps = category_viewpoints(scene, category)
        geo = scene.geodesic(vps, category)
        xy, yaw = far_start(scene, rng, geo, min_distance_m=1.0)
        return EpisodeSpec(start_xy=xy, start_yaw=yaw, head_tilt=STOW_TILT_RAD, lift=STOW_LIFT_M, held=held,
                           classes={"target_receptacle": category}, embed_names=(category,),
                           viewpoints=vps, face=np.full_like(vps, np.nan), geo_goals=vps, geo_key=category)

    def stage_goal(self, scene, goal, robot_xy, person_xy):
        category = goal.target_receptacle
        vps = category_viewpoints(scene, category)
        return EpisodeSpec(start_xy=robot_xy, start_yaw=0.0, person=goal.person,
                           classes={"target_receptacle": category}, embed_names=(category,),
                           viewpoints=vps, face=np.full_like(vps, np.nan), geo_goals=vps, geo_key=category)

    def evaluate(self, env, ended):
        return Outcome.of(near_any(env.state.base_xy, env.vp_xy, env.vp_valid, VIEWPOINT_RADIUS_M))
