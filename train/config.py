"""The typed training config: frozen dataclasses whose ``asdict`` is rsl-rl's OnPolicyRunner config.

``TrainConfig`` has exactly the shape of the dict ``OnPolicyRunner(env, train_cfg, ...)`` takes
(PPO's keyword arguments flat under ``algorithm``; the actor and critic models),
so there is one structure, not a dataclass and a dict that could drift apart:
``train/rsl_train.py`` passes ``runner_dict()`` to the runner and writes the same dict as
``config.json["train"]``, which ``vilabot skill-eval`` and ``eval.checkpoints.load_policy`` read
back to rebuild the actor.

The defaults were chosen by measurement on the 2-core machine (``kernels/bench_train.py``; the
figures and the reasons are in the README's training section): a small training image
(``TRAIN_IMAGE_WIDTH`` x ``TRAIN_IMAGE_HEIGHT``, which the actor resamples any render to), an
asymmetric critic (an MLP on the ``privileged`` group, no second CNN), and fewer, larger PPO
updates. ``TrainConfig.landed`` is the config before that choice (a CNN critic on the actor's
groups, 4 epochs x 4 mini-batches), kept as the benchmark's baseline.

Importing this module is cheap (no torch, no rsl-rl).
"""

from __future__ import annotations

import dataclasses
import json
from dataclasses import dataclass, field

#: rsl-rl classes, named as its ``resolve_class`` expects (ours: the same contract).
CNN_MODEL = "rsl_rl.models:CNNModel"
MLP_MODEL = "rsl_rl.models:MLPModel"
IMAGE_CNN_MODEL = "vilabot_warp.env.image_model:ImageCNNModel"
CATEGORICAL = "vilabot_warp.env.categorical:CategoricalDistribution"

#: The env's render size while training (``EnvConfig.image_width/height``); see the README.
TRAIN_IMAGE_WIDTH = 64
TRAIN_IMAGE_HEIGHT = 48


@dataclass(frozen=True)
class CNNConfig:
    """The image encoder of rsl-rl's ``CNNModel`` (``cnn_cfg``).

    Strided from the first layer, so that most of the work is done on few pixels: at 64x48,
    11x15 after the first layer, 1x2 after the third, then a global average.
    """

    output_channels: tuple[int, ...] = (16, 32, 32)
    kernel_size: tuple[int, ...] = (8, 4, 3)
    stride: tuple[int, ...] = (4, 2, 2)
    activation: str = "elu"
    global_pool: str = "avg"


@dataclass(frozen=True)
class DistributionConfig:
    """The actor's action distribution: one categorical over the skill's discrete actions."""

    class_name: str = CATEGORICAL
    num_categories: int = 4  # stop, move_forward, turn_left, turn_right; for_skill sets the skill's


@dataclass(frozen=True)
class CriticConfig:
    """A ``CNNModel``: the CNN reads the ``image`` group; the others join its latent in the MLP.

    The critic of ``TrainConfig.landed``; the actor's model is this plus its distribution.
    """

    class_name: str = CNN_MODEL
    hidden_dims: tuple[int, ...] = (128, 64)
    activation: str = "elu"
    cnn_cfg: CNNConfig = field(default_factory=CNNConfig)


@dataclass(frozen=True)
class ActorConfig(CriticConfig):
    """The critic's model plus the distribution it samples actions from."""

    distribution_cfg: DistributionConfig = field(default_factory=DistributionConfig)


@dataclass(frozen=True)
class ImageActorConfig(ActorConfig):
    """The actor of ``TrainConfig.for_skill``: ``ImageCNNModel``, which resamples any render to
    ``image_hw`` (height, width), the size it was trained at; it feeds its CNN channels-last
    images (a faster backward pass on the CPU; ``channels_last=False``: the default layout)."""

    class_name: str = IMAGE_CNN_MODEL
    image_hw: tuple[int, int] = (TRAIN_IMAGE_HEIGHT, TRAIN_IMAGE_WIDTH)
    channels_last: bool = True


@dataclass(frozen=True)
class PrivilegedCriticConfig:
    """An ``MLPModel`` on 1-D groups (``proprio`` and ``privileged``): the asymmetric critic.

    No image, so no second CNN to run in the rollout and to train; the geodesic distance it sees
    is most of a navigation skill's value. Its inputs are normalized (metres and flags mixed).
    """

    class_name: str = MLP_MODEL
    hidden_dims: tuple[int, ...] = (128, 64)
    activation: str = "elu"
    obs_normalization: bool = True


@dataclass(frozen=True)
class PPOConfig:
    """rsl-rl's ``PPO`` keyword arguments (flat, as the runner passes them on)."""

    class_name: str = "PPO"
    learning_rate: float = 3e-4
    num_learning_epochs: int = 2
    num_mini_batches: int = 2
    clip_param: float = 0.2
    gamma: float = 0.99
    lam: float = 0.95
    value_loss_coef: float = 1.0
    entropy_coef: float = 0.01
    max_grad_norm: float = 1.0
    desired_kl: float = 0.01
    schedule: str = "adaptive"


@dataclass(frozen=True)
class TrainConfig:
    """One training run's OnPolicyRunner config.

    Attributes:
        num_steps_per_env: rollout length per env and iteration; the rollout batch is
            num_envs x num_steps_per_env transitions, split into ``algorithm.num_mini_batches``.
        save_interval: a checkpoint ``model_<it>.pt`` every this many iterations (and the last).
        obs_groups: which observation groups the actor and the critic see.
        actor, critic: the models.
        algorithm: PPO's settings.
        check_for_nan: rsl-rl stops on a NaN in the rollout.
    """

    num_steps_per_env: int = 32
    save_interval: int = 50
    obs_groups: dict = field(default_factory=lambda: {"actor": ["image", "proprio"],
                                                      "critic": ["proprio", "privileged"]})
    actor: ActorConfig = field(default_factory=ImageActorConfig)
    critic: CriticConfig | PrivilegedCriticConfig = field(default_factory=PrivilegedCriticConfig)
    algorithm: PPOConfig = field(default_factory=PPOConfig)
    check_for_nan: bool = True

    @classmethod
    def for_skill(cls, num_categories: int, has_goal: bool, steps_per_env: int = 32,
                  save_interval: int = 50, image_hw: tuple[int, int] = (TRAIN_IMAGE_HEIGHT, TRAIN_IMAGE_WIDTH),
                  ) -> TrainConfig:
        """The config for a skill with ``num_categories`` actions (and a ``goal`` group if it has
        one), trained on ``image_hw`` (height, width) renders: the actor sees the robot's senses,
        the critic ``proprio`` and ``privileged``."""
        groups = ["image", "proprio"] + (["goal"] if has_goal else [])
        return cls(num_steps_per_env=steps_per_env, save_interval=save_interval,
                   obs_groups={"actor": groups, "critic": ["proprio", "privileged"]},
                   actor=ImageActorConfig(distribution_cfg=DistributionConfig(num_categories=num_categories),
                                          image_hw=tuple(image_hw)))

    @classmethod
    def landed(cls, num_categories: int, has_goal: bool, steps_per_env: int = 32,
               save_interval: int = 50) -> TrainConfig:
        """The config as it landed before the throughput work: a CNN critic on the actor's groups,
        4 epochs x 4 mini-batches (the benchmark's baseline)."""
        groups = ["image", "proprio"] + (["goal"] if has_goal else [])
        return cls(num_steps_per_env=steps_per_env, save_interval=save_interval,
                   obs_groups={"actor": list(groups), "critic": list(groups)},
                   actor=ActorConfig(distribution_cfg=DistributionConfig(num_categories=num_categories)),
                   critic=CriticConfig(),
                   algorithm=PPOConfig(num_learning_epochs=4, num_mini_batches=4))

    def runner_dict(self) -> dict:
        """``asdict`` with tuples as lists: the plain-JSON dict rsl-rl is given and config.json holds."""
        return json.loads(json.dumps(dataclasses.asdict(self)))
