"""What a skill task is: its actions, its observation channels, its episodes and its success test.

A skill is data plus two functions: ``sample_episode`` (numpy, once per reset, per env) and
``evaluate`` (torch, batched, every step). The batched env does everything else (motion,
rendering, rewards, resets), so all six skills share one step.

Actions. Every skill's discrete action ``a`` indexes its ``action_names``; the names come from
``ACTIONS`` below, and the env applies them the same way for every skill:

- ``stop``: end the episode; the success test is evaluated on the pose the robot stopped at.
- ``move_forward`` 0.25 m, ``turn_left`` / ``turn_right`` 10 deg (the paper's step sizes).
- ``tilt_up`` / ``tilt_down``: head tilt +-10 deg; ``pan_left`` / ``pan_right``: head pan +-10 deg.
- ``lift_up`` / ``lift_down``: lift +-0.1 m; ``extend`` / ``retract``: arm +-0.1 m. An arm motion
  that would put the gripper point inside furniture or a person is refused and counts a collision;
  so is a drive or turn that would, with the arm extended (a retracted arm, extension 0, is
  tucked over the base and never collides).
- ``grasp``: close the gripper; ends PickObj (the object attaches if the success test passes).
- ``release``: open the gripper; ends PlaceObj (the object goes where the test says).

Observations (TensorDict groups, see ``vilabot_warp.env.batched_env``):
``image`` (N, 1 + C, H, W): depth in metres then the skill's C binary semantic channels named by
``channels``; ``proprio`` (N, 10): pose relative to the start (dx, dy in the start frame, m;
sin, cos of the yaw change), head pan, head tilt (rad), lift, extension (m), gripper closed,
holding an object; ``goal`` (N, 384 * len(embeddings)): the text embedding of each named category
(only for skills that have ``embeddings``).

Facing (used by FindPer and FindObj): a point is faced when its horizontal bearing from the base
centre is within half the camera's horizontal field of view (21 deg) of the camera heading
(base yaw + head pan).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING, ClassVar

import numpy as np
import torch

from vilabot_warp.robot.base import wrap_angle

if TYPE_CHECKING:  # pragma: no cover
    from vilabot_warp.env.batched_env import HomeEnv
    from vilabot_warp.env.scene_index import SceneIndex

ACTIONS: tuple[str, ...] = (
    "stop", "move_forward", "turn_left", "turn_right",
    "tilt_up", "tilt_down", "pan_left", "pan_right",
    "lift_up", "lift_down", "extend", "retract",
    "grasp", "release",
)
ACTION_CODE: dict[str, int] = {name: i for i, name in enumerate(ACTIONS)}
NAV_ACTIONS: tuple[str, ...] = ("stop", "move_forward", "turn_left", "turn_right")

#: Semantic channel names a skill may ask for; each marks every pixel of one class.
CHANNELS: tuple[str, ...] = ("goal_object", "start_receptacle", "target_receptacle", "person")


@dataclass
class EpisodeSpec:
    """One env's episode, drawn by a skill at reset (numpy, world frame).

    Attributes:
        start_xy: (2,) base centre, m; start_yaw: rad.
        head_pan, head_tilt: rad; lift, extension: m (start joint values).
        held: instance id the robot starts holding (0 = none).
        person: instance id of the episode's person (0 = none).
        classes: channel name -> class name it marks (missing channels stay empty).
        embed_names: category names embedded into the ``goal`` observation, in ``embeddings`` order.
        viewpoints: (K, 2) success positions, m; face: (K, 2) what must be faced from each
            (NaN rows: no facing needed).
        instances: (M,) instance ids the test is about (goal objects, or target receptacles).
        to_person: PlaceObj hands the object to the person instead of a receptacle.
        geo_goals: (G, 2) points the geodesic shaping measures distance to (empty: no shaping).
        geo_key: cache key of that distance map within the home.
        walk_path: (L, 2) the person's walk, one row per env step (None: the person stays).
    """

    start_xy: np.ndarray
    start_yaw: float
    head_pan: float = 0.0
    head_tilt: float = 0.0
    lift: float = 0.6
    extension: float = 0.0
    held: int = 0
    person: int = 0
    classes: dict = field(default_factory=dict)
    embed_names: tuple[str, ...] = ()
    viewpoints: np.ndarray = field(default_factory=lambda: np.zeros((0, 2), np.float32))
    face: np.ndarray = field(default_factory=lambda: np.zeros((0, 2), np.float32))
    instances: np.ndarray = field(default_factory=lambda: np.zeros((0,), np.int64))
    to_person: bool = False
    geo_goals: np.ndarray = field(default_factory=lambda: np.zeros((0, 2), np.float32))
    geo_key: str = ""
    walk_path: np.ndarray | None = None


class SkillTask:
    """Base class of the six skills. Subclasses set the class variables and the two methods."""

    name: ClassVar[str] = ""
    action_names: ClassVar[tuple[str, ...]] = NAV_ACTIONS
    channels: ClassVar[tuple[str, ...]] = ()
    embeddings: ClassVar[tuple[str, ...]] = ()
    #: The action that ends the episode and triggers the success test.
    terminal_action: ClassVar[str] = "stop"
    #: A navigation skill: its episodes have a geodesic goal, so SPL means something (the
    #: manipulation skills start where they act; their SPL would be 0 by construction).
    navigates: ClassVar[bool] = False

    def sample_episode(self, scene: SceneIndex, rng: np.random.Generator) -> EpisodeSpec:
        """Draw one episode in ``scene``; raise ``NoEpisode`` when the home cannot host one."""
        raise NotImplementedError

    def evaluate(self, env: HomeEnv, ended: torch.Tensor) -> torch.Tensor:
        """(N,) bool success of the envs whose terminal action was taken (``ended``); batched."""
        raise NotImplementedError


class NoEpisode(RuntimeError):
    """The home lacks what the skill needs (no person, no receptacle with viewpoints, ...)."""


def facing(base_xy: torch.Tensor, cam_yaw: torch.Tensor, points: torch.Tensor,
           half_fov_rad: float) -> torch.Tensor:
    """(N, K) bool: ``points`` (N, K, 2) lie within ``half_fov_rad`` of the camera heading (N,).

    NaN points count as faced (no facing requirement).
    """
    d = points - base_xy[:, None, :]
    bearing = torch.atan2(d[..., 1], d[..., 0])
    ok = wrap_angle(bearing - cam_yaw[:, None]).abs() <= half_fov_rad
    return ok | torch.isnan(points[..., 0])


def near_any(base_xy: torch.Tensor, points: torch.Tensor, valid: torch.Tensor, radius_m: float,
             face_ok: torch.Tensor | None = None) -> torch.Tensor:
    """(N,) bool: some valid point k of (N, K, 2) within ``radius_m`` (and faced, when given)."""
    d = torch.linalg.norm(points - base_xy[:, None, :], dim=-1)
    hit = valid & (d <= radius_m)
    if face_ok is not None:
        hit &= face_ok
    return hit.any(dim=1)


def ring_points(center_xy: np.ndarray, radii=(0.6, 0.9), num: int = 16) -> np.ndarray:
    """(len(radii) * num, 2) points on circles around ``center_xy``, m."""
    a = np.linspace(0.0, 2 * np.pi, num, endpoint=False)
    rows = [center_xy[None, :] + r * np.stack([np.cos(a), np.sin(a)], axis=-1) for r in radii]
    return np.concatenate(rows).astype(np.float32)
