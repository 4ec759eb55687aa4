"""Frozen configuration of the batched home-robot env. Passed down explicitly, never global.

The resolved config is written next to every training run (``dataclasses.asdict``).
"""

from __future__ import annotations

from dataclasses import dataclass, field

from vilabot_warp.conventions import (
    CAMERA_HFOV_DEG,
    MAX_EPISODE_STEPS,
    POLICY_IMAGE_HEIGHT,
    POLICY_IMAGE_WIDTH,
)
from vilabot_warp.errors import UserError

#: Where the class image comes from: the ray cast's labels, or the learned segmenter on the RGB.
SEGMENTATION_MODES = ("gt", "pred")


@dataclass(frozen=True)
class RewardConfig:
    """Scales of the raw reward terms (each term is logged raw in ``extras["log"]``).

    Attributes:
        slack: per step (the paper's -0.005).
        success: bonus on the step the success test passes.
        geodesic: per metre of geodesic distance to the goal gained this step.
        collision: per blocked move (0 by default: the paper has no such term).
    """

    slack: float = -0.005
    success: float = 2.5
    geodesic: float = 1.0
    collision: float = 0.0


@dataclass(frozen=True)
class EnvConfig:
    """What to simulate.

    Attributes:
        num_envs: robots in the batch.
        scenes: home names; env ``i`` lives in ``scenes[i % len(scenes)]``. A name is loaded from
            ``scenes_dir/<name>.usda`` when that file exists, else generated from the name.
        skill: a registered skill name (``vilabot_warp.skills.registry.SKILLS``).
        image_width, image_height, hfov_deg, max_range_m: the head camera at policy resolution.
        segmentation: "gt" (ray-cast labels) or "pred" (a segmenter on the rendered RGB: the one
            passed to the env, else the checkpoint folder ``segmenter_path``).
        segmenter_path: with ``segmentation="pred"`` and no segmenter given, the checkpoint folder
            to load (None: the shipped ``checkpoints/perception/``).
        max_episode_steps: time-out, steps (the paper's 2050 for a whole plan).
        seed: mixed into every (home, episode) seed, so two seeds give two episode streams.
        humans_walk: V2 behaviour: a person may walk to another activity spot after the request.
        human_walk_prob: with ``humans_walk``, the chance an episode's person walks (drawn per episode).
        human_speed_m_per_step: how far a walking person moves per env step, m.
        caster_backend: ``RayCaster`` backend ("auto", "warp", "taichi", ...).
        device: torch device of the state and observations ("cpu").
        scenes_dir: where committed homes live.
        home_seed: the split seed a home missing from ``scenes_dir`` is generated with
            (``scenes_usd/splits.json`` says 0).
        rewards: reward scales.
        auto_reset: finished envs start their next episode inside ``step`` (rsl-rl's contract); the
            Gymnasium wrapper turns it off so it can return the terminal observation.
    """

    num_envs: int = 16
    scenes: tuple[str, ...] = ("train_000",)
    skill: str = "find_per"
    image_width: int = POLICY_IMAGE_WIDTH
    image_height: int = POLICY_IMAGE_HEIGHT
    hfov_deg: float = CAMERA_HFOV_DEG
    max_range_m: float = 10.0
    segmentation: str = "gt"
    segmenter_path: str | None = None
    max_episode_steps: int = 500
    seed: int = 0
    humans_walk: bool = False
    human_walk_prob: float = 0.5
    human_speed_m_per_step: float = 0.1
    caster_backend: str = "auto"
    device: str = "cpu"
    scenes_dir: str = "scenes_usd/homes"
    home_seed: int = 0
    rewards: RewardConfig = field(default_factory=RewardConfig)
    auto_reset: bool = True

    def __post_init__(self):
        if int(self.num_envs) < 1:
            raise UserError(f"num_envs must be >= 1, got {self.num_envs}")
        if not self.scenes:
            raise UserError("EnvConfig.scenes is empty: name at least one home")
        if self.segmentation not in SEGMENTATION_MODES:
            raise UserError(f"segmentation (--seg) must be gt or pred, got {self.segmentation!r}")
        if not 1 <= self.max_episode_steps <= 100 * MAX_EPISODE_STEPS:
            raise UserError(f"max_episode_steps out of range: {self.max_episode_steps}")
        if not 0.0 <= self.human_walk_prob <= 1.0:
            raise UserError(f"human_walk_prob must be in [0, 1], got {self.human_walk_prob}")
        if not self.human_speed_m_per_step > 0:
            raise UserError(f"human_speed_m_per_step must be > 0, got {self.human_speed_m_per_step}")
        if not (1 <= self.image_width <= 640 and 1 <= self.image_height <= 480):
            raise UserError(f"image size {self.image_width}x{self.image_height} outside 1..640 x 1..480")
