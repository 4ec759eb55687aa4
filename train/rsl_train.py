"""Train one skill with rsl-rl PPO on the batched home env.

    python train/rsl_train.py --skill find_per --num-envs 16 --iterations 200 --out runs/find_per

A CNN (rsl-rl's CNNModel) reads the ``image`` group (depth + the skill's semantic channels);
``proprio`` (and ``goal`` for skills with category embeddings) join the latent. Actions are drawn
from ``vilabot_warp.env.categorical.CategoricalDistribution``. Tensorboard logs and checkpoints go
to ``--out``; the resolved env and train configs are written there as ``config.json``.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import os
import sys
from pathlib import Path

os.environ.setdefault("TI_SKIP_VERSION_CHECK", "ON")
os.environ.setdefault("HF_HUB_OFFLINE", "1")


def train_config(num_categories: int, steps_per_env: int, save_interval: int, has_goal: bool) -> dict:
    """The rsl-rl OnPolicyRunner config (a plain dict, written next to the checkpoints)."""
    # Strided first layer: 160x120 images on a CPU; about 40x30 after it.
    cnn = {"output_channels": [16, 32, 32], "kernel_size": [8, 4, 3], "stride": [4, 2, 2],
           "activation": "elu", "global_pool": "avg"}
    groups = ["image", "proprio"] + (["goal"] if has_goal else [])
    model = {"class_name": "rsl_rl.models:CNNModel", "hidden_dims": [128, 64], "activation": "elu",
             "cnn_cfg": cnn}
    return {
        "num_steps_per_env": steps_per_env,
        "save_interval": save_interval,
        "obs_groups": {"actor": groups, "critic": groups},
        "actor": {**model, "distribution_cfg": {
            "class_name": "vilabot_warp.env.categorical:CategoricalDistribution",
            "num_categories": num_categories}},
        "critic": dict(model),
        "algorithm": {"class_name": "PPO", "learning_rate": 3e-4, "num_learning_epochs": 4,
                      "num_mini_batches": 4, "clip_param": 0.2, "gamma": 0.99, "lam": 0.95,
                      "value_loss_coef": 1.0, "entropy_coef": 0.01, "max_grad_norm": 1.0,
                      "desired_kl": 0.01, "schedule": "adaptive"},
        "check_for_nan": True,
    }


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--skill", default="find_per")
    parser.add_argument("--num-envs", type=int, default=16)
    parser.add_argument("--iterations", type=int, default=100)
    parser.add_argument("--steps-per-env", type=int, default=32)
    parser.add_argument("--scenes", nargs="+", default=["train_000"])
    parser.add_argument("--scenes-dir", default="scenes_usd/homes")
    parser.add_argument("--max-episode-steps", type=int, default=500)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--save-interval", type=int, default=50)
    parser.add_argument("--out", default="runs/train")
    parser.add_argument("--torch-threads", type=int, default=1,
                        help="torch intra-op threads (0: torch's default); 1 leaves the cores to the ray caster "
                             "and avoids thread contention on small CPUs")
    args = parser.parse_args(argv)

    import torch
    from rsl_rl.runners import OnPolicyRunner

    from vilabot_warp.skills import make_env
    from vilabot_warp.env.config import EnvConfig
    from vilabot_warp.env.vec_env import HomeVecEnv
    from vilabot_warp.errors import UserError

    torch.manual_seed(args.seed)
    if args.torch_threads > 0:
        torch.set_num_threads(args.torch_threads)
    try:
        cfg = EnvConfig(num_envs=args.num_envs, scenes=tuple(args.scenes), skill=args.skill,
                        scenes_dir=args.scenes_dir, max_episode_steps=args.max_episode_steps, seed=args.seed)
        env = HomeVecEnv(make_env(cfg))
    except UserError as error:
        print(f"rsl_train: error: {error}", file=sys.stderr)
        return 2
    train_cfg = train_config(env.num_categories, args.steps_per_env, args.save_interval,
                             "goal" in env.get_observations().keys())  # noqa: SIM118
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    (out / "config.json").write_text(json.dumps({"env": dataclasses.asdict(cfg), "train": train_cfg,
                                                 "action_names": list(env.env.action_names),
                                                 "channels": list(env.env.channel_names)}, indent=2))
    runner = OnPolicyRunner(env, train_cfg, log_dir=str(out), device="cpu")
    runner.learn(num_learning_iterations=args.iterations)
    print(f"rsl_train: checkpoints and logs in {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
