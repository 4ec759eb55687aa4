"""Warm-start a skill policy by DAgger from its classical controller (imitation on the states it visits).

    python train/dagger_train.py --skill find_per --num-envs 16 --iterations 40 --out runs/dagger/find_per

The student is ``skills.learned`` (the robot's own egocentric map memory + rsl-rl's CNNModel with
the categorical distribution); the teacher is ``skills.classical.make_controller``, which sees
the same observations. Both run side by side on one batched env: each episode is driven by the
teacher with probability beta (beta_start x beta_decay^iteration) and by the student otherwise,
and every state either visits is labelled with the teacher's action. After each rollout the
student takes ``--updates`` cross-entropy steps on minibatches of everything gathered (a FIFO of
``--buffer`` samples). rsl-rl's ``Distillation`` is DAgger-shaped too, but its loss is a
regression of the teacher network's continuous outputs; our teacher is a stateful controller
with categorical actions, so this sibling script does the loop.

Writes to ``--out``: ``model_<it>.pt`` every ``--save-interval`` iterations and at the end
(rsl-rl's checkpoint dict: actor_state_dict, critic_state_dict, optimizer_state_dict, iter,
infos), ``policy.pt`` (the latest, without the optimizer), ``config.json`` (env, train, memory,
action_names, channels, run) and TensorBoard scalars; one line per iteration on stderr.
``--resume`` continues from the newest ``model_*.pt`` in ``--out`` (the iteration count goes on;
the sample buffer starts empty again). Homes: the train split only (``scenes_usd/splits.json``).
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import sys
import time
from pathlib import Path

if not __package__:  # run as `python train/dagger_train.py`: import the package from this checkout
    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from vilabot_warp.cli import CommandParser, run_script
from vilabot_warp.errors import UserError
from vilabot_warp.runtime import stdout_banners_hidden

PROG = "dagger_train.py"
SKILL_NAMES = ("find_per", "find_obj", "gaze_at_obj", "pick_obj", "find_tar", "place_obj")


def build_parser() -> argparse.ArgumentParser:
    parser = CommandParser(prog=PROG, description=__doc__.split("\n")[0],
                           formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    parser.add_argument("--skill", default="find_per", choices=SKILL_NAMES, help="the skill to train")
    parser.add_argument("--num-envs", type=int, default=16, help="robots stepped at once")
    parser.add_argument("--iterations", type=int, default=40, help="DAgger iterations (a rollout, then updates)")
    parser.add_argument("--steps-per-iter", type=int, default=32, help="rollout steps per env and iteration")
    parser.add_argument("--scenes", nargs="+", default=None, metavar="HOME",
                        help="train homes by name (default: the first --num-envs of the train split, never the val split's 6)")
    parser.add_argument("--max-episode-steps", type=int, default=500, help="episode time-out, steps")
    parser.add_argument("--beta-start", type=float, default=1.0, help="share of teacher-driven episodes at first")
    parser.add_argument("--beta-decay", type=float, default=0.9, help="beta's factor per iteration")
    parser.add_argument("--beta-min", type=float, default=0.1, help="beta's floor")
    parser.add_argument("--buffer", type=int, default=30000, help="samples kept for the updates (FIFO)")
    parser.add_argument("--updates", type=int, default=40, help="gradient steps per iteration")
    parser.add_argument("--batch-size", type=int, default=256, help="samples a gradient step")
    parser.add_argument("--lr", type=float, default=1e-3, help="Adam's learning rate")
    parser.add_argument("--save-interval", type=int, default=5, help="a model_<it>.pt every this many iterations")
    parser.add_argument("--teacher-replan-every", type=int, default=1,
                        help="Find skills: the teacher plans its path afresh every this many steps (the "
                             "classical skill's 4 follows a cached path in between, whose look-ahead "
                             "point is picked by another rule than a fresh plan's: at the same state the "
                             "two can say turn_left and turn_right, which the student cannot tell apart)")
    parser.add_argument("--teacher", default="classical", choices=("classical", "fields"),
                        help="who labels the states: the classical controller, or the teacher that "
                             "decides from the student's own memory (Find skills: the field teacher, "
                             "skills/learned/field_teacher.py; GazeAtObj: the aim teacher, aim_teacher.py; "
                             "PlaceObj: the classical tests, place.py), "
                             "so that its labels can be imitated")
    parser.add_argument("--no-actor-goal", action="store_true",
                        help="the student does not read the goal embedding (its semantic channels already "
                             "mark the goal categories; see policy.train_dict)")
    parser.add_argument("--no-actor-egomap", action="store_true",
                        help="the student is an MLP on proprio and the memory vector, without the egomap's "
                             "CNN (see policy.train_dict; the critic keeps it)")
    parser.add_argument("--rule-weight-power", type=float, default=0.0,
                        help="--teacher fields: weigh each sample's loss by (1 / the share of its teacher "
                             "rule in the batch) to this power (0: every sample alike; 1: every rule alike). "
                             "The rules that end a search (face and stop, look at a receptacle) label a few "
                             "percent of the states, and a student trained without it disagreed with the "
                             "teacher on half of them")
    parser.add_argument("--seed", type=int, default=0, help="seeds torch and the episodes")
    parser.add_argument("--torch-threads", type=int, default=1, help="torch intra-op threads")
    parser.add_argument("--out", default="runs/dagger", metavar="DIR", help="run folder (made if missing)")
    parser.add_argument("--resume", action="store_true", help="continue from the newest model_*.pt in --out")
    parser.add_argument("--verbose", action="store_true", help="also show the libraries' banners and warnings")
    return parser


def check_args(args) -> None:
    from vilabot_warp.eval.homes import split_scenes, training_homes
    from vilabot_warp.skills.learned.teachers import MEMORY_TEACHER_SKILLS
    from vilabot_warp.paths import check_output_dir

    for option, value, low in (("--num-envs", args.num_envs, 1), ("--iterations", args.iterations, 1),
                               ("--steps-per-iter", args.steps_per_iter, 1), ("--buffer", args.buffer, 1),
                               ("--updates", args.updates, 0), ("--batch-size", args.batch_size, 1),
                               ("--save-interval", args.save_interval, 1), ("--torch-threads", args.torch_threads, 0),
                               ("--teacher-replan-every", args.teacher_replan_every, 1),
                               ("--max-episode-steps", args.max_episode_steps, 1)):
        if value < low:
            raise UserError(f"{option} must be at least {low}, got {value}")
    for option, value in (("--beta-start", args.beta_start), ("--beta-decay", args.beta_decay),
                          ("--beta-min", args.beta_min), ("--rule-weight-power", args.rule_weight_power)):
        if not 0.0 <= value <= 1.0:
            raise UserError(f"{option} must be in [0, 1], got {value}")
    train, _ = split_scenes("train")
    if args.scenes is None:
        # Never the val split's homes by default: checkpoints are chosen on them.
        args.scenes = list(training_homes(args.num_envs))
    bad = [s for s in args.scenes if s not in train and not s.startswith("box_home")]
    if bad:
        raise UserError(f"--scenes: {bad[0]!r} is not a train home (scenes_usd/splits.json); "
                        "DAgger never trains on the test homes")
    check_output_dir(args.out)
    if args.teacher == "fields" and args.skill not in MEMORY_TEACHER_SKILLS:
        raise UserError(f"--teacher fields drives {', '.join(MEMORY_TEACHER_SKILLS)} only, not {args.skill}")
    if args.no_actor_egomap and args.skill not in MEMORY_TEACHER_SKILLS:
        raise UserError(f"--no-actor-egomap is for {', '.join(MEMORY_TEACHER_SKILLS)}, whose memory vector "
                        f"holds what their memory teacher reads; {args.skill}'s student needs its egomap and view")
    if args.rule_weight_power > 0 and args.teacher != "fields":
        raise UserError("--rule-weight-power weighs the field teacher's rules: it needs --teacher fields")
    if args.resume and not list(Path(args.out).glob("model_*.pt")):
        raise UserError(f"--resume: no model_*.pt in {args.out}")


def main(argv=None) -> int:
    return run_script(PROG, build_parser, check_args, train, argv)


def newest_model(out: Path) -> Path | None:
    models = sorted(out.glob("model_*.pt"), key=lambda p: int(p.stem.split("_")[1]))
    return models[-1] if models else None


class Buffer:
    """A FIFO of (groups, label, rule) samples (rule: the field teacher's ``RULE_*``, 0 for another
    teacher); the egomap's layers are stored as uint8 (they are 0..1),
    everything else as float16. The memory vector is not 0..1: its look-ahead bearings are
    cos/sin in [-1, 1] and its step count runs to 2; stored as uint8 (clamped to 0..1) the
    student never saw a bearing to its right, nor an angle past 90 degrees, and turned at random
    where the teacher walked."""

    def __init__(self, capacity: int):
        self.capacity, self.data, self.labels, self.rules, self.size, self.next = capacity, None, None, None, 0, 0

    @staticmethod
    def _encode(key, value):
        import torch

        if key == "egomap":
            return (value.clamp(0, 1) * 255).round().to(torch.uint8)
        return value.to(torch.float16)

    @staticmethod
    def _decode(key, value):
        import torch

        return value.float() / 255 if value.dtype == torch.uint8 else value.float()

    def add(self, groups, labels, rules=None) -> None:
        import torch

        n = labels.shape[0]
        if self.data is None:
            self.data = {k: torch.zeros((self.capacity,) + tuple(groups[k].shape[1:]), dtype=self._encode(k, groups[k][:1]).dtype)
                         for k in groups.keys()}  # noqa: SIM118
            self.labels = torch.zeros(self.capacity, dtype=torch.long)
            self.rules = torch.zeros(self.capacity, dtype=torch.long)
        idx = (self.next + torch.arange(n)) % self.capacity
        for k in self.data:
            self.data[k][idx] = self._encode(k, groups[k])
        self.labels[idx] = labels
        self.rules[idx] = 0 if rules is None else torch.as_tensor(rules, dtype=torch.long)
        self.next = int((self.next + n) % self.capacity)
        self.size = min(self.capacity, self.size + n)

    def sample(self, batch: int, generator):
        import torch
        from tensordict import TensorDict

        idx = torch.randint(0, self.size, (min(batch, self.size),), generator=generator)
        return TensorDict({k: self._decode(k, v[idx]) for k, v in self.data.items()}, batch_size=[len(idx)]), \
            self.labels[idx], self.rules[idx]


def rule_weights(rules, power: float):
    """(B,) loss weights: 1 / the share of each sample's rule in the batch, to ``power``,
    normalised to mean 1 (all ones at power 0)."""
    import torch

    counts = torch.bincount(rules)
    w = (len(rules) / counts[rules].float()) ** power
    return w / w.mean()


def train(args) -> list[dict]:
    """Run DAgger; each iteration's logged figures."""
    import numpy as np
    import torch
    from torch.utils.tensorboard import SummaryWriter
    from tqdm import tqdm

    from train.config import PPOConfig
    from vilabot_warp.env.world import intrinsics_of
    from vilabot_warp.eval.homes import split_scenes
    from vilabot_warp.eval.skill_eval import make_eval_env
    from vilabot_warp.skills.classical import make_controller
    from vilabot_warp.skills.classical.nav import NavController
    from vilabot_warp.skills.learned.field_teacher import memory_teacher
    from vilabot_warp.skills.learned.policy import LearnedPolicy, build_model, memory_config, train_dict

    torch.manual_seed(args.seed)
    if args.torch_threads > 0:
        torch.set_num_threads(args.torch_threads)
    t_start = time.time()
    _, home_seed = split_scenes("train")
    if all(s.startswith("box_home") for s in args.scenes):
        home_seed = None  # the analytic test home, made by name
    env = make_eval_env(args.skill, args.scenes, args.num_envs, max_steps=args.max_episode_steps, seed=args.seed,
                        home_seed=home_seed, progress=True)
    task = env.task
    n = env.num_envs
    intr = intrinsics_of(env.cfg)
    obs = env.get_observations()
    has_goal = "goal" in obs.keys()  # noqa: SIM118
    memory = memory_config(args.skill)
    train_cfg = train_dict(args.skill, len(task.action_names), has_goal, memory,
                           dataclasses.asdict(PPOConfig()), args.steps_per_iter, args.save_interval,
                           actor_goal=not args.no_actor_goal, actor_egomap=not args.no_actor_egomap)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    student = LearnedPolicy(train_cfg, memory, n, task.channels, task.action_names, intr)
    if args.teacher == "fields":
        # Reads the student's memory: the labels are a function of what the student sees.
        teacher = memory_teacher(args.skill, student.memory, task.action_names)
        kind = type(teacher)
        teacher_name = f"{kind.__module__.removeprefix('vilabot_warp.')}.{kind.__name__}({args.skill!r})"
    else:
        teacher = make_controller(task.name, n, task.channels, task.action_names, intr,
                                  terminal_action=task.terminal_action)
        teacher_name = f"skills.classical.make_controller({args.skill!r})"
    run = {k: v for k, v in vars(args).items() if k not in ("verbose",)}
    (out / "config.json").write_text(json.dumps({
        "env": dataclasses.asdict(env.cfg), "train": train_cfg, "memory": memory.to_dict(),
        "action_names": list(task.action_names), "channels": list(task.channels), "run": run,
        "algorithm": "dagger", "teacher": teacher_name}, indent=2, default=str))

    if isinstance(teacher, NavController):
        teacher.config = dataclasses.replace(teacher.config, replan_every=args.teacher_replan_every)
    all_ids = torch.arange(n)
    teacher.reset(all_ids)
    student.reset(all_ids)
    groups = student.groups(obs)
    with stdout_banners_hidden():
        actor = student.ensure_actor(groups)
        critic = build_model(train_cfg, "critic", groups)
    optimizer = torch.optim.Adam(actor.parameters(), lr=args.lr)
    start_it = 0
    if args.resume:
        path = newest_model(out)
        state = torch.load(path, map_location="cpu", weights_only=False)
        actor.load_state_dict(state["actor_state_dict"])
        critic.load_state_dict(state["critic_state_dict"])
        optimizer.load_state_dict(state["optimizer_state_dict"])
        start_it = int(state["iter"])
        print(f"{PROG}: resumed from {path} (iteration {start_it})", file=sys.stderr)

    writer = SummaryWriter(log_dir=str(out))
    buffer = Buffer(args.buffer)
    gen = torch.Generator().manual_seed(args.seed + start_it)
    rng = np.random.default_rng(args.seed + start_it)

    def beta_at(it: int) -> float:
        return max(args.beta_min, args.beta_start * args.beta_decay ** it)

    teacher_drives = torch.as_tensor(rng.random(n) < beta_at(start_it))
    history: list[dict] = []
    bar = tqdm(range(start_it, start_it + args.iterations), desc=f"dagger {args.skill}", unit="it", file=sys.stderr)
    for it in bar:
        t0 = time.time()
        beta = beta_at(it)
        agree = total = 0
        ended = {"teacher": [], "student": []}
        actor.eval()
        for _ in range(args.steps_per_iter):
            with torch.no_grad():
                student_a = actor(groups)[:, 0].long()
            teacher_a = torch.as_tensor(teacher.act(groups if args.teacher == "fields" else obs), dtype=torch.long)
            buffer.add(groups, teacher_a, teacher.rule if args.teacher == "fields" else None)
            agree += int((student_a == teacher_a).sum())  # on every state visited, either driver
            total += n
            actions = torch.where(teacher_drives, teacher_a, student_a)
            # Both remember what was done, not what each chose: the teacher reads the next
            # observation through its last action (a stalled forward step is a bump).
            teacher.taken(actions)
            student.commit(actions)
            obs, _, dones, extras = env.step(actions)
            ids = torch.nonzero(dones).flatten()
            if len(ids):
                success = extras["episode_stats"]["success"]
                for i in ids.tolist():
                    ended["teacher" if bool(teacher_drives[i]) else "student"].append(bool(success[i]))
                teacher.reset(ids)
                student.reset(ids)
                teacher_drives[ids] = torch.as_tensor(rng.random(len(ids)) < beta)
            groups = student.groups(obs)
        t_collect = time.time() - t0
        with torch.no_grad():  # the imitation accuracy before this iteration's updates
            batch, labels, _ = buffer.sample(args.batch_size, gen)
            acc_before = float((actor.mlp(actor.get_latent(batch)).argmax(-1) == labels).float().mean())
        actor.train()
        losses, accs = [], []
        for _ in range(args.updates):
            batch, labels, rules = buffer.sample(args.batch_size, gen)
            logits = actor.mlp(actor.get_latent(batch))
            loss = (torch.nn.functional.cross_entropy(logits, labels, reduction="none")
                    * rule_weights(rules, args.rule_weight_power)).mean()
            optimizer.zero_grad()
            loss.backward()
            torch.nn.utils.clip_grad_norm_(actor.parameters(), 1.0)
            optimizer.step()
            losses.append(float(loss.detach()))
            accs.append(float((logits.argmax(-1) == labels).float().mean()))
        dt = time.time() - t0
        logged = {
            "dagger/beta": beta,
            "dagger/student_agreement": agree / total if total else float("nan"),
            "dagger/train_loss": float(np.mean(losses)) if losses else float("nan"),
            "dagger/train_accuracy": float(np.mean(accs)) if accs else float("nan"),
            "dagger/accuracy_before_updates": acc_before,
            "dagger/buffer": buffer.size,
            "episodes/student_success": float(np.mean(ended["student"])) if ended["student"] else float("nan"),
            "episodes/student_count": len(ended["student"]),
            "episodes/teacher_success": float(np.mean(ended["teacher"])) if ended["teacher"] else float("nan"),
            "perf/steps_per_s": n * args.steps_per_iter / t_collect,
            "perf/iteration_s": dt,
        }
        history.append(logged)
        for key, value in logged.items():
            if value == value:  # not NaN
                writer.add_scalar(key, value, it + 1)
        tqdm.write(f"it {it + 1}: beta {beta:.2f} agree {logged['dagger/student_agreement']:.3f} "
                   f"loss {logged['dagger/train_loss']:.3f} acc {logged['dagger/train_accuracy']:.3f} "
                   f"student SR {logged['episodes/student_success']:.2f} ({len(ended['student'])}) "
                   f"teacher SR {logged['episodes/teacher_success']:.2f} ({len(ended['teacher'])}) "
                   f"{logged['perf/steps_per_s']:.0f} steps/s {dt:.1f} s", file=sys.stderr)
        last = it + 1 == start_it + args.iterations
        if (it + 1) % args.save_interval == 0 or last:
            state = {"actor_state_dict": actor.state_dict(), "critic_state_dict": critic.state_dict(),
                     "iter": it + 1, "infos": {"algorithm": "dagger", **logged}}
            torch.save({**state, "optimizer_state_dict": optimizer.state_dict()}, out / f"model_{it + 1}.pt")
            torch.save(state, out / "policy.pt")
    writer.close()
    bar.close()
    print(f"{PROG}: {args.iterations} iterations in {time.time() - t_start:.0f} s; checkpoints and logs in {out}",
          file=sys.stderr)
    return history


if __name__ == "__main__":
    sys.exit(main())
