"""The typed training config: frozen dataclasses whose ``asdict`` is rsl-rl's OnPolicyRunner config.

``TrainConfig`` has exactly the shape of the dict ``OnPolicyRunner(env, train_cfg, ...)`` takes
(PPO's keyword arguments flat under ``algorithm``; the actor and critic models with their CNN),
so there is one structure, not a dataclass and a dict that could drift apart:
``train/rsl_train.py`` passes ``runner_dict()`` to the runner and writes the same dict as
``config.json["train"]``, which ``vilabot skill-eval`` and ``skills.policy.load_policy`` read
back to rebuild the actor.

Importing this module is cheap (no torch, no rsl-rl).
"""

from __future__ import annotations

import dataclasses
import json
from dataclasses import dataclass, field

#: rsl-rl classes, named as its ``resolve_class`` expects.
CNN_MODEL = "rsl_rl.models:CNNModel"
CATEGORICAL = "vilabot_warp.env.categorical:CategoricalDistribution"


@dataclass(frozen=True)
class CNNConfig:
    """The image encoder of rsl-rl's ``CNNModel`` (``cnn_cfg``).

    The strided first layer suits 160x120 images on a CPU: about 40x30 after it.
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
    """A ``CNNModel``: the CNN reads the ``image`` group; the others join its latent in the MLP."""

    class_name: str = CNN_MODEL
    hidden_dims: tuple[int, ...] = (128, 64)
    activation: str = "elu"
    cnn_cfg: CNNConfig = field(default_factory=CNNConfig)


@dataclass(frozen=True)
class ActorConfig(CriticConfig):
    """The critic's model plus the distribution it samples actions from."""

    distribution_cfg: DistributionConfig = field(default_factory=DistributionConfig)


@dataclass(frozen=True)
class PPOConfig:
    """rsl-rl's ``PPO`` keyword arguments (flat, as the runner passes them on)."""

    class_name: str = "PPO"
    learning_rate: float = 3e-4
    num_learning_epochs: int = 4
    num_mini_batches: int = 4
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
                                                      "critic": ["image", "proprio"]})
    actor: ActorConfig = field(default_factory=ActorConfig)
    critic: CriticConfig = field(default_factory=CriticConfig)
    algorithm: PPOConfig = field(default_factory=PPOConfig)
    check_for_nan: bool = True

    @classmethod
    def for_skill(cls, num_categories: int, has_goal: bool, steps_per_env: int = 32,
                  save_interval: int = 50) -> TrainConfig:
        """The config for a skill with ``num_categories`` actions (and a ``goal`` group if it has one)."""
        groups = ["image", "proprio"] + (["goal"] if has_goal else [])
        return cls(num_steps_per_env=steps_per_env, save_interval=save_interval,
                   obs_groups={"actor": list(groups), "critic": list(groups)},
                   actor=ActorConfig(distribution_cfg=DistributionConfig(num_categories=num_categories)))

    def runner_dict(self) -> dict:
        """``asdict`` with tuples as lists: the plain-JSON dict rsl-rl is given and config.json holds."""
        return json.loads(json.dumps(dataclasses.asdict(self)))
