"""rsl-rl's ``OnPolicyRunner`` with one progress line per iteration and CPU ``torch.distributed``.

rsl-rl 5.5 prints a block of about 25 lines per iteration and supports several processes only
on CUDA (it asks for ``cuda:<LOCAL_RANK>`` and the ``nccl`` backend). ``HomeRunner`` changes
only those two things: its logger writes the same TensorBoard scalars and prints one line, and
under ``torchrun`` on the CPU it starts the process group with ``gloo`` (on CUDA it leaves it to
rsl-rl). PPO, the rollout, the gradient all-reduce and the checkpoints are rsl-rl's.

Imports torch and rsl-rl: ``train/rsl_train.py`` imports this only once its arguments are checked.
"""

from __future__ import annotations

import contextlib
import datetime
import io
import os
import statistics
from pathlib import Path

import torch
from rsl_rl.runners import OnPolicyRunner
from rsl_rl.utils.logger import Logger


def progress_line(it: int, total_it: int, steps: int, collect_s: float, learn_s: float, rewards, lengths,
                  successes: list[float], eta_s: float) -> str:
    """The one line an iteration prints: throughput, then rsl-rl's 100-episode reward and length
    means, then the success rate of the episodes that ended in this iteration."""
    fps = steps / max(collect_s + learn_s, 1e-9)
    reward = f"{statistics.mean(rewards):8.3f}" if rewards else "       -"
    length = f"{statistics.mean(lengths):6.1f}" if lengths else "     -"
    success = f"{statistics.mean(successes):4.2f} of {len(successes):3d}" if successes else "   - of   0"
    return (f"it {it + 1:5d}/{total_it} | {fps:6.0f} steps/s (collect {collect_s:5.2f} s, learn {learn_s:5.2f} s)"
            f" | reward {reward} | ep len {length} | success {success} | ETA {datetime.timedelta(seconds=int(eta_s))}")


class OneLineLogger(Logger):
    """rsl-rl's ``Logger`` (TensorBoard scalars, rank 0 only) that prints ``progress_line`` instead
    of its block, and keeps its other chatter (the git-state notes) off the console.

    rsl-rl stores the git state of the repository its own files lie in (``git/<repo>.diff`` in the
    run folder); here that would be whatever checkout holds the virtual environment, so it stores
    this kit's instead: the commit and diff that reproduce the run.
    """

    def init_logging_writer(self) -> None:
        self.git_status_repos = [str(Path(__file__).resolve())]
        with contextlib.redirect_stdout(io.StringIO()):
            super().init_logging_writer()

    def log(self, it: int, start_it: int, total_it: int, collect_time: float, learn_time: float, **kwargs) -> None:
        if self.writer is None:
            return
        successes = [float(v) for ep in self.ep_extras for key, t in ep.items() if key.startswith("/success/")
                     for v in torch.as_tensor(t).reshape(-1).tolist()]
        with contextlib.redirect_stdout(io.StringIO()):  # rsl-rl's block; its scalars still go out
            super().log(it=it, start_it=start_it, total_it=total_it, collect_time=collect_time,
                        learn_time=learn_time, **kwargs)
        if successes:
            self.writer.add_scalar("Train/success_rate", statistics.mean(successes), it)
        done = it + 1 - start_it
        eta = self.tot_time / done * (total_it - start_it - done)
        steps = self.cfg["num_steps_per_env"] * self.num_envs * self.gpu_world_size
        print(progress_line(it, total_it, steps, collect_time, learn_time, list(self.rewbuffer),
                            list(self.lenbuffer), successes, eta), flush=True)


class HomeRunner(OnPolicyRunner):
    """``OnPolicyRunner`` with ``OneLineLogger``, CPU (gloo) multi-process training, and ``resume``."""

    def __init__(self, env, train_cfg: dict, log_dir: str | None = None, device: str = "cpu") -> None:
        super().__init__(env, train_cfg, log_dir=log_dir, device=device)
        self.logger = OneLineLogger(log_dir=log_dir, cfg=self.cfg, env_cfg=self.env.cfg, num_envs=self.env.num_envs,
                                    is_distributed=self.is_distributed, gpu_world_size=self.gpu_world_size,
                                    gpu_global_rank=self.gpu_global_rank, device=self.device)

    def _configure_multi_gpu(self) -> None:
        # rsl-rl reads WORLD_SIZE, RANK and LOCAL_RANK (torchrun sets them) and, with several
        # processes, insists on cuda:<LOCAL_RANK> and nccl. On the CPU the same protocol runs on gloo.
        world = int(os.getenv("WORLD_SIZE", "1"))
        if world <= 1 or torch.device(self.device).type != "cpu":
            super()._configure_multi_gpu()
            return
        self.gpu_world_size = world
        self.is_distributed = True
        self.gpu_local_rank = int(os.getenv("LOCAL_RANK", "0"))
        self.gpu_global_rank = int(os.getenv("RANK", "0"))
        self.cfg["multi_gpu"] = {"global_rank": self.gpu_global_rank, "local_rank": self.gpu_local_rank,
                                 "world_size": self.gpu_world_size}
        if not torch.distributed.is_initialized():
            torch.distributed.init_process_group(backend="gloo", rank=self.gpu_global_rank, world_size=world)

    def critic_first(self, updates: int) -> None:
        """Train the critic alone in the next ``updates`` PPO updates (a warm-started actor is left
        as it is until the critic values its policy: PIRLNav's critic warm-up).

        The actor's parameters get no gradient then (Adam skips them). Its KL to itself is 0, which
        would make the adaptive schedule raise the step size every mini-batch, so the step size is
        put back after each of those updates.
        """
        alg, update = self.alg, self.alg.update
        lr, left = alg.learning_rate, [updates]

        def update_critic_first():
            frozen = left[0] > 0
            alg.actor.requires_grad_(not frozen)
            out = update()
            if frozen:
                left[0] -= 1
                alg.learning_rate = lr
                for group in alg.optimizer.param_groups:
                    group["lr"] = lr
            return out

        alg.update = update_critic_first

    def resume(self, path: str) -> int:
        """Load a checkpoint through ``OnPolicyRunner.load`` and go on after its iteration.

        What the file lacks is not loaded: a warm-start file with only ``actor_state_dict`` (and
        perhaps ``critic_state_dict``) starts PPO from those weights at iteration 0. Returns the
        number of iterations already done.
        """
        state = torch.load(path, map_location="cpu", weights_only=False)
        load_cfg = {"actor": True, "critic": "critic_state_dict" in state,
                    "optimizer": "optimizer_state_dict" in state, "iteration": "iter" in state}
        if "infos" in state:  # a file rsl-rl saved
            self.load(path, load_cfg=load_cfg, map_location=self.device)
        else:  # OnPolicyRunner.load would stop on the missing key: the same load, by its parts
            self.alg.load(torch.load(path, map_location=self.device, weights_only=False), load_cfg, strict=True)
        # rsl-rl saves model_<it>.pt after iteration `it` and loads `it` back: the next one is it + 1.
        self.current_learning_iteration = int(state["iter"]) + 1 if "iter" in state else 0
        return self.current_learning_iteration

