"""The vocabulary the env and the skills share: actions, channels, episodes, outcomes, the task contract.

This is a leaf module (it imports nothing of the env or the skills), so the import graph runs one
way: ``scene -> sensors -> robot -> env -> skills -> eval``. The env drives any ``SkillTask``; the
six skills in ``vilabot_warp.skills`` implement it.

Actions. Every skill's discrete action ``a`` indexes its ``action_names``; the names come from
``ACTIONS`` below, and the env applies them the same way for every skill:

- ``stop``: end the episode; the success test is evaluated on the pose the robot stopped at.
- ``move_forward`` 0.25 m, ``turn_left`` / ``turn_right`` 10 deg (the paper's step sizes).
- ``tilt_up`` / ``tilt_down``: head tilt +-10 deg; ``pan_left`` / ``pan_right``: head pan +-10 deg.
- ``lift_up`` / ``lift_down``: lift +-0.1 m; ``extend`` / ``retract``: arm +-0.1 m. An arm motion
  that would put the gripper point inside furniture or a person is refused and counts a collision;
  so is a drive or turn that would, with the arm extended (a retracted arm, extension 0, is
  tucked over the base and never collides).
- ``grasp``: close the gripper; ends PickObj (the env attaches the object the outcome names).
- ``release``: open the gripper; ends PlaceObj (the env puts the object where the outcome says).

Observations (TensorDict groups, see ``vilabot_warp.env.batched_env``): ``image`` (N, 1 + C, H, W):
depth in metres then the C binary semantic channels named by the env's ``channel_names``;
``proprio`` (N, 10): pose relative to the start (dx, dy in the start frame, m; sin, cos of the yaw
change), head pan, head tilt (rad), lift, extension (m), gripper closed, holding an object;
``goal`` (N, 384 * k): the text embedding of each named category (only for skills that have
``embeddings``).

Facing (used by FindPer and FindObj): a point is faced when its horizontal bearing from the base
centre is within half the camera's horizontal field of view (21 deg) of the camera heading (base
yaw + head pan).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING, ClassVar

import numpy as np
import torch

if TYPE_CHECKING:  # pragma: no cover
    from vilabot_warp.env.scene_index import SceneIndex

ACTIONS: tuple[str, ...] = (
    "stop", "move_forward", "turn_left", "turn_right",
    "tilt_up", "tilt_down", "pan_left", "pan_right",
    "lift_up", "lift_down", "extend", "retract",
    "grasp", "release",
)
ACTION_CODE: dict[str, int] = {name: i for i, name in enumerate(ACTIONS)}
NAV_ACTIONS: tuple[str, ...] = ("stop", "move_forward", "turn_left", "turn_right")

#: Semantic channel names a skill may ask for; each marks every pixel of one class. An env whose
#: batch runs several skills observes the union of theirs, in this order.
CHANNELS: tuple[str, ...] = ("goal_object", "start_receptacle", "target_receptacle", "person")

#: The class a channel marks when it marks every receptacle class: FindObj's candidate start
#: receptacles when the task does not say which (V1.2, V2.2).
ANY_RECEPTACLE_CLASS = "*receptacle"
#: Its code in ``EpisodeState.channel_class``.
ANY_RECEPTACLE_ID = -2

#: Width of one category embedding in the ``goal`` observation (MiniLM).
EMBEDDING_DIM = 384


@dataclass
class EpisodeSpec:
    """One env's episode, drawn by a skill at reset (numpy, world frame).

    The first group is where the robot starts (ignored when a composed episode switches skill: the
    robot carries on from where it is); the second is the skill's goal and success tables.

    Attributes:
        start_xy: (2,) base centre, m; start_yaw: rad.
        head_pan, head_tilt: rad; lift, extension: m (start joint values).
        held: instance id the robot starts holding (0 = none).
        person: instance id of the episode's person (0 = none).
        walk_path: (L, 2|3) the person's walk, one row per env step (None: the person stays).
        classes: channel name -> class name it marks (missing channels stay empty).
        embed_names: category names embedded into the ``goal`` observation, in ``embeddings`` order.
        viewpoints: (K, 2) success positions, m; face: (K, 2) what must be faced from each
            (NaN rows: no facing needed).
        instances: (M,) instance ids the test is about (goal objects, or target receptacles).
        to_person: PlaceObj hands the object to the person instead of a receptacle.
        geo_goals: (G, 2) points the geodesic shaping measures distance to (empty: no shaping).
        geo_key: cache key of that distance map within the home.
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


@dataclass(frozen=True)
class StageGoal:
    """What one stage of a composed episode is about, in category names (the plan's words).

    Attributes:
        object_category: the goal object's class (FindObj, GazeAtObj, PickObj).
        start_receptacle: its start receptacle's class, or None when the task does not tell it
            (V1.2, V2.2: every receptacle holding such an object counts).
        target_receptacle: the receptacle class to carry it to (FindTar, PlaceObj in V1).
        to_person: FindTar / PlaceObj go to the person (V2).
        person: the episode's person (instance id).
    """

    object_category: str = ""
    start_receptacle: str | None = None
    target_receptacle: str = ""
    to_person: bool = False
    person: int = 0


@dataclass(frozen=True)
class Outcome:
    """What a skill's success test found on one step (torch, leading dim N). The env acts on it.

    Attributes:
        success: (N,) bool the test passed.
        grasp: (N,) long instance id to attach to the gripper (0 = none).
        release: (N,) bool open the gripper.
        release_z: (N,) float32 where a released object's bottom comes to rest, m (0: the floor;
            NaN: taken away, as a person takes what is handed over).
    """

    success: torch.Tensor
    grasp: torch.Tensor | None = None
    release: torch.Tensor | None = None
    release_z: torch.Tensor | None = None

    @staticmethod
    def of(success: torch.Tensor) -> Outcome:
        return Outcome(success=success)


class NoEpisode(RuntimeError):
    """The home lacks what the skill needs (no person, no receptacle with viewpoints, ...)."""


class SkillTask:
    """The contract of a skill the env drives. Subclasses set the class variables and the methods.

    ``sample_episode`` (numpy, once per reset, per env) draws a whole episode; ``stage_goal`` (the
    composed evaluation's hook) builds only the goal of a stage from the plan's words; ``evaluate``
    (torch, batched, every step) only reports (ManiSkill style): it never changes the env.
    """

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

    def stage_goal(self, scene: SceneIndex, goal: StageGoal, robot_xy: np.ndarray,
                   person_xy: np.ndarray) -> EpisodeSpec:
        """The goal tables of this skill as one stage of a composed episode (start fields unused).

        ``robot_xy`` (2,) is where the robot is, ``person_xy`` (2,) where the person is now, m.
        """
        raise NotImplementedError(f"skill {self.name} cannot be a stage of a composed episode")

    def on_person_walk(self, spec: EpisodeSpec, scene: SceneIndex) -> EpisodeSpec:
        """Hook: the episode's person will walk along ``spec.walk_path``; adjust the goal (FindPer
        aims at where they end up). Default: nothing to change."""
        return spec

    def evaluate(self, env, ended: torch.Tensor) -> Outcome:
        """The success test of the envs whose terminal action was taken (``ended``), batched.

        ``env`` is read, never written: the env applies the outcome (grasp, release) itself.
        """
        raise NotImplementedError
