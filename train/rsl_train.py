"""Train one skill with rsl-rl PPO on the batched home env.

    python train/rsl_train.py --skill find_per --num-envs 16 --iterations 200 --out runs/find_per

A CNN (rsl-rl's CNNModel) reads the ``image`` group (depth + the skill's semantic channels);
``proprio`` (and ``goal`` for skills with category embeddings) join the latent. Actions are drawn
from ``vilabot_warp.env.categorical.CategoricalDistribution``. Tensorboard logs and checkpoints
(``model_<iteration>.pt``) go to ``--out``, with the resolved configs in ``config.json``: ``env``
(``EnvConfig``), ``train`` (``train.config.TrainConfig``, the rsl-rl runner config), the action
and channel names, and this command's other settings under ``run``.

Bad input (an unknown skill or home, a count out of range, an ``--out`` that cannot be written)
is one line on stderr and exit status 2, answered before torch loads and before ``--out`` exists.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import re
import sys
from pathlib import Path

if not __package__:  # run as `python train/rsl_train.py`: import `train` and the package from this checkout
    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from train.config import PPOConfig, TrainConfig
from vilabot_warp.cli import CommandParser, UsageError
from vilabot_warp.errors import UserError
from vilabot_warp.runtime import configure_process, stdout_banners_hidden

PROG = "rsl_train.py"
#: The registered skills (``vilabot_warp.skills.registry.SKILLS``, which imports torch;
#: tests/test_cli_contract.py keeps the two the same).
SKILL_NAMES = ("find_per", "find_obj", "gaze_at_obj", "pick_obj", "find_tar", "place_obj")
DEFAULT_SCENES_DIR = "scenes_usd/homes"


def train_config(num_categories: int, steps_per_env: int, save_interval: int, has_goal: bool) -> dict:
    """The rsl-rl OnPolicyRunner config as a plain dict (``TrainConfig.for_skill(...).runner_dict()``)."""
    return TrainConfig.for_skill(num_categories, has_goal, steps_per_env, save_interval).runner_dict()


def build_parser() -> argparse.ArgumentParser:
    parser = CommandParser(prog=PROG, description=__doc__.split("\n")[0],
                           formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    parser.add_argument("--skill", default="find_per", choices=SKILL_NAMES, help="the skill to train")
    parser.add_argument("--num-envs", type=int, default=16, help="robots stepped at once")
    parser.add_argument("--iterations", type=int, default=100,
                        help="PPO iterations (each: a rollout of --steps-per-env steps per env, then updates)")
    parser.add_argument("--steps-per-env", type=int, default=32,
                        help="rollout length per env and iteration; num-envs x steps-per-env transitions "
                             f"are split into {PPOConfig.num_mini_batches} mini-batches, so it must be at least that")
    parser.add_argument("--scenes", nargs="+", default=["train_000"], metavar="HOME",
                        help="homes, by name: a home of scenes_usd/splits.json (generated in memory), a .usda "
                             "in --scenes-dir, or box_home; env i lives in home i mod len(scenes)")
    parser.add_argument("--scenes-dir", default=DEFAULT_SCENES_DIR, metavar="DIR",
                        help="where <HOME>.usda files are looked for first")
    parser.add_argument("--max-episode-steps", type=int, default=500, help="episode time-out, steps")
    parser.add_argument("--seed", type=int, default=0, help="seeds torch and every (home, episode) draw")
    parser.add_argument("--save-interval", type=int, default=50, help="a checkpoint every this many iterations")
    parser.add_argument("--device", default="cpu", choices=("cpu", "cuda"),
                        help="torch device of the env's state, the ray caster and the networks")
    parser.add_argument("--seg", default="gt", choices=("gt", "pred"),
                        help="segmentation the skill sees: gt (ray-cast labels) or pred (checkpoints/perception/)")
    parser.add_argument("--out", default="runs/train", metavar="DIR",
                        help="run folder: checkpoints, tensorboard logs, config.json (made if missing)")
    parser.add_argument("--torch-threads", type=int, default=1,
                        help="torch intra-op threads (0: torch's default); 1 leaves the cores to the ray caster "
                             "and avoids thread contention on small CPUs")
    parser.add_argument("--verbose", action="store_true",
                        help="also show the libraries' banners and warnings, and rsl-rl's model summary")
    return parser


def known_home(name: str, scenes_dir: str) -> bool:
    """Whether the env can make home ``name`` (``env.world.load_scene``), without making it."""
    from vilabot_warp.scene.authoring_cli import read_splits

    if name == "box_home" or re.fullmatch(r"box_home_\d+", name):
        return True
    if (Path(scenes_dir) / f"{name}.usda").is_file():
        return True
    splits = read_splits(None)
    return any(name in splits[s] for s in ("train", "test"))


def check_args(args) -> None:
    """UserError on the first bad setting; cheap (no torch, no homes loaded, nothing written)."""
    from vilabot_warp.paths import check_output_dir

    for option, value, low in (("--num-envs", args.num_envs, 1), ("--iterations", args.iterations, 1),
                               ("--steps-per-env", args.steps_per_env, 1), ("--save-interval", args.save_interval, 1),
                               ("--max-episode-steps", args.max_episode_steps, 1), ("--torch-threads", args.torch_threads, 0)):
        if value < low:
            raise UserError(f"{option} must be at least {low}, got {value}")
    batch, mini = args.num_envs * args.steps_per_env, PPOConfig.num_mini_batches
    if batch < mini:
        raise UserError(f"--num-envs x --steps-per-env is {batch} transitions a rollout, fewer than PPO's "
                        f"{mini} mini-batches; raise either")
    if args.scenes_dir != DEFAULT_SCENES_DIR and not Path(args.scenes_dir).is_dir():
        raise UserError(f"--scenes-dir {args.scenes_dir}: no such folder")
    unknown = [n for n in args.scenes if not known_home(n, args.scenes_dir)]
    if unknown:
        raise UserError(f"--scenes: unknown home {unknown[0]!r}: name a home of scenes_usd/splits.json "
                        f"(train_000 ..., test_000 ...), a .usda in {args.scenes_dir}, or box_home")
    check_output_dir(args.out)
    if args.seg == "pred":
        from vilabot_warp.perception.segmenter import check_checkpoint
        check_checkpoint()


def main(argv=None) -> int:
    argv = sys.argv[1:] if argv is None else list(argv)
    configure_process(verbose="--verbose" in argv)
    try:
        args = build_parser().parse_args(argv)
        check_args(args)
        return train(args)
    except UsageError as error:
        print(error, file=sys.stderr)
        return 2
    except UserError as error:
        print(f"{PROG}: error: {error}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"{PROG}: interrupted", file=sys.stderr)
        return 130


def train(args) -> int:
    import torch

    if args.device == "cuda" and not torch.cuda.is_available():
        raise UserError("--device cuda: torch sees no CUDA device here (this torch is "
                        f"{torch.__version__}); use --device cpu")
    from rsl_rl.runners import OnPolicyRunner

    from vilabot_warp.env.config import EnvConfig
    from vilabot_warp.env.vec_env import HomeVecEnv
    from vilabot_warp.skills import make_env

    torch.manual_seed(args.seed)
    if args.torch_threads > 0:
        torch.set_num_threads(args.torch_threads)
    cfg = EnvConfig(num_envs=args.num_envs, scenes=tuple(args.scenes), skill=args.skill, scenes_dir=args.scenes_dir,
                    max_episode_steps=args.max_episode_steps, seed=args.seed, device=args.device,
                    segmentation=args.seg)
    env = HomeVecEnv(make_env(cfg))
    train_cfg = TrainConfig.for_skill(env.num_categories, "goal" in env.get_observations().keys(),  # noqa: SIM118
                                      args.steps_per_env, args.save_interval)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    run = {"iterations": args.iterations, "torch_threads": args.torch_threads, "device": args.device}
    (out / "config.json").write_text(json.dumps({"env": dataclasses.asdict(cfg), "train": train_cfg.runner_dict(),
                                                 "action_names": list(env.env.action_names),
                                                 "channels": list(env.env.channel_names), "run": run}, indent=2))
    with stdout_banners_hidden():  # rsl-rl prints both models' layers as it builds them
        runner = OnPolicyRunner(env, train_cfg.runner_dict(), log_dir=str(out), device=cfg.device)
    runner.learn(num_learning_iterations=args.iterations)
    print(f"{PROG}: checkpoints and logs in {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
