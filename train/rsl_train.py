"""Train one skill with rsl-rl PPO on the batched home env.

    python train/rsl_train.py --skill find_per --num-envs 64 --iterations 200 --out runs/find_per
    python train/rsl_train.py --skill find_per --iterations 400 --resume runs/find_per   # go on to 400
    torchrun --nproc-per-node 2 train/rsl_train.py --skill find_per ...                  # 2 processes

The actor (``vilabot_warp.env.image_model.ImageCNNModel``, rsl-rl's CNNModel) reads the
``image`` group (depth + the skill's semantic channels, rendered at ``--image``, by default
small for throughput) with ``proprio`` (and ``goal`` for skills with category embeddings)
joining the latent; actions are drawn from ``vilabot_warp.env.categorical.CategoricalDistribution``.
The critic is an MLP on ``proprio`` and the ``privileged`` group (``vilabot_warp.env.vec_env``:
geodesic distance, where the goal is), which only the simulator knows. TensorBoard logs and
checkpoints (``model_<iteration>.pt``, rsl-rl's format) go to ``--out``, with the resolved
configs in ``config.json``: ``env`` (``EnvConfig``), ``train`` (``train.config.TrainConfig``, the
rsl-rl runner config), the action and channel names, and this command's other settings under
``run``. Each iteration prints one line (``train.runner.progress_line``).

``--warm-start`` (a ``train/dagger_train.py`` run folder or a shipped ``checkpoints/<skill>``)
fine-tunes that DAgger actor with PPO instead (the warm start PIRLNav uses: imitation first, then
RL): the actor keeps its network and its map memory (``skills.learned.vec_env.MemoryVecEnv``
adds the memory groups to the env's), renders at the size it was trained at, and starts from the
DAgger weights; the critic is new and also reads ``privileged``; ``--critic-warmup N`` first
trains the critic alone for N iterations (the actor frozen), so that the first policy updates
follow a critic that values the warm-started policy rather than noise.

``--resume`` (a run folder: its newest ``model_*.pt``; or a ``.pt``) loads the models, the
optimizer and the iteration count through rsl-rl's ``OnPolicyRunner.load`` and trains on until
``--iterations`` iterations are done in all; the run's own ``config.json`` gives the networks.
Under ``torchrun`` (``WORLD_SIZE`` > 1) each process steps its own ``--num-envs`` envs, seeded
``--seed + RANK``; rsl-rl averages the gradients (gloo on the CPU, nccl on CUDA) and rank 0 logs
and saves.

Bad input (an unknown skill or home, a count out of range, an ``--out`` that cannot be written,
a ``--resume`` that is not a run of this skill) is one line on stderr and exit status 2,
answered before torch loads and before ``--out`` exists.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import os
import re
import sys
import zipfile
from pathlib import Path

if not __package__:  # run as `python train/rsl_train.py`: import `train` and the package from this checkout
    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from train.config import TRAIN_IMAGE_HEIGHT, TRAIN_IMAGE_WIDTH, PPOConfig, TrainConfig
from vilabot_warp.cli import CommandParser, run_script
from vilabot_warp.errors import UserError
from vilabot_warp.runtime import stdout_banners_hidden

PROG = "rsl_train.py"
#: The registered skills (``vilabot_warp.skills.registry.SKILLS``, which imports torch;
#: tests/test_cli_contract.py keeps the two the same).
SKILL_NAMES = ("find_per", "find_obj", "gaze_at_obj", "pick_obj", "find_tar", "place_obj")
DEFAULT_SCENES_DIR = "scenes_usd/homes"
DEFAULT_IMAGE = f"{TRAIN_IMAGE_WIDTH}x{TRAIN_IMAGE_HEIGHT}"
MIN_IMAGE = 36


def train_config(num_categories: int, steps_per_env: int, save_interval: int, has_goal: bool) -> dict:
    """The rsl-rl OnPolicyRunner config as a plain dict (``TrainConfig.for_skill(...).runner_dict()``)."""
    return TrainConfig.for_skill(num_categories, has_goal, steps_per_env, save_interval).runner_dict()


def build_parser() -> argparse.ArgumentParser:
    parser = CommandParser(prog=PROG, description=__doc__.split("\n")[0],
                           formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    parser.add_argument("--skill", default="find_per", choices=SKILL_NAMES, help="the skill to train")
    parser.add_argument("--num-envs", type=int, default=64, help="robots stepped at once (per process)")
    parser.add_argument("--iterations", type=int, default=100,
                        help="PPO iterations in all (each: a rollout of --steps-per-env steps per env, then "
                             "updates); with --resume, those already done count")
    parser.add_argument("--steps-per-env", type=int, default=32,
                        help="rollout length per env and iteration; num-envs x steps-per-env transitions "
                             f"are split into {PPOConfig.num_mini_batches} mini-batches, so it must be at least that")
    parser.add_argument("--scenes", nargs="+", default=["train_000"], metavar="HOME",
                        help="homes, by name: a home of scenes_usd/splits.json (generated in memory), a .usda "
                             "in --scenes-dir, or box_home; env i lives in home i mod len(scenes)")
    parser.add_argument("--scenes-dir", default=DEFAULT_SCENES_DIR, metavar="DIR",
                        help="where <HOME>.usda files are looked for first")
    parser.add_argument("--image", default=None, metavar="WxH",
                        help=f"render size while training (default {DEFAULT_IMAGE}, or the resumed run's); the "
                             "actor resamples any render to the size it was trained at, so evaluations at "
                             "160x120 load it as it is")
    parser.add_argument("--max-episode-steps", type=int, default=500, help="episode time-out, steps")
    parser.add_argument("--seed", type=int, default=0,
                        help="seeds torch and every (home, episode) draw (process RANK adds RANK)")
    parser.add_argument("--save-interval", type=int, default=50, help="a checkpoint every this many iterations")
    parser.add_argument("--device", default="cpu", choices=("cpu", "cuda"),
                        help="torch device of the env's state, the ray caster and the networks "
                             "(under torchrun, cuda means cuda:LOCAL_RANK)")
    parser.add_argument("--resume", default=None, metavar="PATH",
                        help="go on from a checkpoint: a run folder (its newest model_*.pt) or a model_*.pt")
    parser.add_argument("--out", default=None, metavar="DIR",
                        help="run folder: checkpoints, tensorboard logs, config.json (made if missing; "
                             "default: the --resume run's folder, else runs/<skill>)")
    parser.add_argument("--warm-start", default=None, metavar="DIR",
                        help="fine-tune a DAgger actor with PPO: a train/dagger_train.py run folder or "
                             "checkpoints/<skill> (its config.json and policy.pt)")
    parser.add_argument("--critic-warmup", type=int, default=0, metavar="N",
                        help="with --warm-start: the first N iterations train the critic only")
    parser.add_argument("--learning-rate", type=float, default=None, metavar="LR",
                        help="PPO's learning rate, held fixed (default: the config's, under rsl-rl's adaptive "
                             "schedule, which can step too far for a warm-started actor of a long skill)")
    parser.add_argument("--seg", default="gt", choices=("gt", "pred"),
                        help="segmentation the skill sees: gt (ray-cast labels) or pred (checkpoints/perception/)")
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


def parse_image(text: str) -> tuple[int, int]:
    """``"WxH"`` -> (width, height); UserError otherwise."""
    m = re.fullmatch(r"(\d+)x(\d+)", text.strip().lower())
    # 36: the fewest pixels the actor's three strided layers (train.config.CNNConfig) can read.
    if not m or not (MIN_IMAGE <= int(m[1]) <= 640 and MIN_IMAGE <= int(m[2]) <= 480):
        raise UserError(f"--image must be WIDTHxHEIGHT within {MIN_IMAGE}x{MIN_IMAGE} .. 640x480, "
                        f"e.g. {DEFAULT_IMAGE}; got {text!r}")
    return int(m[1]), int(m[2])


def checkpoint_of(resume: str) -> Path:
    """The ``.pt`` that ``--resume`` names (a run folder: its highest ``model_<it>.pt``); UserError if none."""
    path = Path(resume)
    if path.is_dir():
        models = [p for p in path.glob("model_*.pt") if p.stem.split("_")[-1].isdigit()]
        if not models:
            raise UserError(f"--resume {resume}: no model_*.pt in that folder")
        path = max(models, key=lambda p: int(p.stem.split("_")[-1]))
    if not path.is_file():
        raise UserError(f"--resume {resume}: no such file or folder")
    if not zipfile.is_zipfile(path):  # what torch.save writes; checked without loading torch
        raise UserError(f"--resume {resume}: not a torch checkpoint (model_*.pt as rsl_train.py saves them)")
    return path


def resumed_config(args) -> dict | None:
    """The ``config.json`` of the run ``--resume`` names (checked to be of ``--skill``), or None."""
    if args.resume is None:
        return None
    ckpt = checkpoint_of(args.resume)
    conf_path = ckpt.parent / "config.json"
    try:
        conf = json.loads(conf_path.read_text())
        skill, train = conf["env"]["skill"], conf["train"]
        train["actor"], train["critic"], train["obs_groups"]
    except FileNotFoundError as error:
        raise UserError(f"--resume {args.resume}: no config.json beside {ckpt.name}") from error
    except (ValueError, KeyError, TypeError) as error:
        raise UserError(f"--resume {args.resume}: {conf_path} is not a {PROG} config ({error})") from error
    if skill != args.skill:
        raise UserError(f"--resume {args.resume} is a run of skill {skill!r}, not --skill {args.skill}")
    return conf


def warm_start_config(args) -> dict | None:
    """The ``config.json`` of the DAgger run ``--warm-start`` names (checked: of ``--skill``, with a
    memory and a ``policy.pt``), or None."""
    if args.warm_start is None:
        return None
    folder = Path(args.warm_start)
    conf_path, policy = folder / "config.json", folder / "policy.pt"
    if not folder.is_dir() or not policy.is_file():
        raise UserError(f"--warm-start {args.warm_start}: not a folder with policy.pt (a dagger_train.py run "
                        "or checkpoints/<skill>)")
    try:
        conf = json.loads(conf_path.read_text())
        conf["train"]["actor"], conf["memory"]
    except FileNotFoundError as error:
        raise UserError(f"--warm-start {args.warm_start}: no config.json beside policy.pt") from error
    except (ValueError, KeyError, TypeError) as error:
        raise UserError(f"--warm-start {args.warm_start}: {conf_path} is not a dagger_train.py config "
                        f"(no {error})") from error
    skill = conf.get("env", {}).get("skill") or conf.get("run", {}).get("skill")
    if skill != args.skill:
        raise UserError(f"--warm-start {args.warm_start} is a policy of skill {skill!r}, not --skill {args.skill}")
    return conf


def fine_tune_config(warm: dict, steps_per_env: int, save_interval: int) -> dict:
    """The runner config of a PPO fine-tune of ``warm``'s actor: its actor and PPO settings, a critic
    that reads the warm run's critic groups (the actor's, and what an actor without the goal or
    the egomap left to the critic) and the ``privileged`` group."""
    train = json.loads(json.dumps(warm["train"]))
    actor_groups = list(train["obs_groups"]["actor"])
    critic_groups = list(train["obs_groups"].get("critic", actor_groups))
    train["obs_groups"] = {"actor": actor_groups, "critic": [*critic_groups, "privileged"]}
    return {**train, "num_steps_per_env": steps_per_env, "save_interval": save_interval}


def check_args(args) -> None:
    """UserError on the first bad setting; cheap (no torch, no homes loaded, nothing written)."""
    from vilabot_warp.paths import check_output_dir

    for option, value, low in (("--num-envs", args.num_envs, 1), ("--iterations", args.iterations, 1),
                               ("--steps-per-env", args.steps_per_env, 1), ("--save-interval", args.save_interval, 1),
                               ("--max-episode-steps", args.max_episode_steps, 1), ("--torch-threads", args.torch_threads, 0)):
        if value < low:
            raise UserError(f"{option} must be at least {low}, got {value}")
    if args.image is not None:
        parse_image(args.image)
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
    resumed_config(args)
    if args.warm_start is not None and args.resume is not None:
        raise UserError("--warm-start starts a fine-tune; --resume goes on with one: give one of them")
    if args.learning_rate is not None and not 0.0 < args.learning_rate < 1.0:
        raise UserError(f"--learning-rate must be in (0, 1), got {args.learning_rate}")
    if args.critic_warmup < 0 or (args.critic_warmup and args.warm_start is None):
        raise UserError("--critic-warmup needs --warm-start and a count of at least 0")
    warm_start_config(args)
    check_output_dir(out_dir(args))
    if args.seg == "pred":
        from vilabot_warp.perception.segmenter import check_checkpoint

        check_checkpoint()


def out_dir(args) -> str:
    if args.out is not None:
        return args.out
    if args.resume is not None:
        return str(checkpoint_of(args.resume).parent)
    return f"runs/{args.skill}"


def main(argv=None) -> int:
    return run_script(PROG, build_parser, check_args, train, argv)


def train(args) -> int:
    import torch

    if args.device == "cuda" and not torch.cuda.is_available():
        raise UserError("--device cuda: torch sees no CUDA device here (this torch is "
                        f"{torch.__version__}); use --device cpu")
    from train.runner import HomeRunner
    from vilabot_warp.env.config import EnvConfig
    from vilabot_warp.env.vec_env import HomeVecEnv
    from vilabot_warp.skills import make_env

    # torchrun's variables (rsl-rl reads the same ones in OnPolicyRunner._configure_multi_gpu).
    rank, local_rank = int(os.getenv("RANK", "0")), int(os.getenv("LOCAL_RANK", "0"))
    distributed = int(os.getenv("WORLD_SIZE", "1")) > 1
    device = f"cuda:{local_rank}" if args.device == "cuda" and distributed else args.device
    torch.manual_seed(args.seed + rank)
    if args.torch_threads > 0:
        torch.set_num_threads(args.torch_threads)
    resumed = resumed_config(args)
    warm = warm_start_config(args)
    # A run with a map memory (a fine-tune, or the resumed run of one) keeps the memory's groups.
    memory_run = warm if warm is not None else resumed if resumed is not None and "memory" in resumed else None
    if args.image is not None:
        width, height = parse_image(args.image)
    elif warm is not None or resumed is not None:  # the size the actor was trained at
        source = warm if warm is not None else resumed
        width, height = source["env"]["image_width"], source["env"]["image_height"]
    else:
        width, height = TRAIN_IMAGE_WIDTH, TRAIN_IMAGE_HEIGHT
    cfg = EnvConfig(num_envs=args.num_envs, scenes=tuple(args.scenes), skill=args.skill, scenes_dir=args.scenes_dir,
                    image_width=width, image_height=height, max_episode_steps=args.max_episode_steps,
                    seed=args.seed + rank, device=device, segmentation=args.seg)
    env = HomeVecEnv(make_env(cfg))
    if warm is not None:
        runner_cfg = fine_tune_config(warm, args.steps_per_env, args.save_interval)
    elif resumed is not None:  # the run's networks and PPO settings; this command's rollout and saving
        runner_cfg = {**resumed["train"], "num_steps_per_env": args.steps_per_env,
                      "save_interval": args.save_interval}
    else:
        runner_cfg = TrainConfig.for_skill(env.num_categories, "goal" in env.get_observations().keys(),  # noqa: SIM118
                                           args.steps_per_env, args.save_interval, (height, width)).runner_dict()
    if args.learning_rate is not None:
        runner_cfg["algorithm"] = {**runner_cfg["algorithm"], "learning_rate": args.learning_rate, "schedule": "fixed"}
    if memory_run is not None:
        from vilabot_warp.skills.learned.memory import MemoryConfig
        from vilabot_warp.skills.learned.vec_env import MemoryVecEnv

        env = MemoryVecEnv(env, runner_cfg, MemoryConfig.from_dict(memory_run["memory"]))
    out = Path(out_dir(args))
    if rank == 0:
        out.mkdir(parents=True, exist_ok=True)
        run = {"iterations": args.iterations, "torch_threads": args.torch_threads, "device": device,
               "steps_per_env": args.steps_per_env, "world_size": int(os.getenv("WORLD_SIZE", "1")),
               "resumed_from": str(checkpoint_of(args.resume)) if args.resume else None,
               "warm_start": args.warm_start, "critic_warmup": args.critic_warmup,
               "learning_rate": args.learning_rate}
        home = env.vec.env if memory_run is not None else env.env
        conf = {"env": dataclasses.asdict(cfg), "train": runner_cfg, "action_names": list(home.action_names),
                "channels": list(home.channel_names), "run": run}
        if memory_run is not None:
            conf["memory"] = memory_run["memory"]
        (out / "config.json").write_text(json.dumps(conf, indent=2))
    with stdout_banners_hidden():  # rsl-rl prints both models' layers as it builds them
        runner = HomeRunner(env, json.loads(json.dumps(runner_cfg)), log_dir=str(out) if rank == 0 else None,
                            device=device)
    try:
        done = runner.resume(str(checkpoint_of(args.resume))) if args.resume else 0
    except (RuntimeError, KeyError, ValueError) as error:  # a checkpoint of other networks, or damaged
        raise UserError(f"--resume {args.resume}: cannot load it into this run's networks: "
                        f"{type(error).__name__}: {error}") from error
    if warm is not None:
        state = torch.load(Path(args.warm_start) / "policy.pt", map_location=device, weights_only=False)
        runner.alg.load({"actor_state_dict": state["actor_state_dict"]}, {"actor": True}, strict=True)
    if done >= args.iterations:
        if rank == 0:
            print(f"{PROG}: {out} has {done} iterations already (--iterations {args.iterations}); nothing to do")
        return 0
    if warm is not None and args.critic_warmup:
        runner.critic_first(args.critic_warmup)
    runner.learn(num_learning_iterations=args.iterations - done)
    if rank == 0:
        print(f"{PROG}: checkpoints and logs in {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
