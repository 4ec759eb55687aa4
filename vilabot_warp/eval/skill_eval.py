"""One skill's success rate, SPL and episode length over a split's homes (``vilabot skill-eval``).

Episodes are spread evenly over the homes (11 test homes: episode k runs in home k mod 11, seeded
from (home, episode) by the env). ``policy="heuristic"`` runs the classical controller
(``vilabot_warp.skills.classical``); ``policy="do-nothing"`` takes the skill's terminal action at
step 0 (the baseline a skill's starts must defeat); ``policy="field-teacher"`` runs the DAgger
teacher that decides from the learned policy's own memory (the Find skills' field teacher,
``skills.learned.field_teacher``; GazeAtObj's aim teacher, ``skills.learned.aim_teacher``); a path runs an rsl-rl checkpoint
(``eval.checkpoints``).
Everything a user can get wrong is checked before the homes are built (``check_request``).
"""

from __future__ import annotations

import inspect
import sys
import time
from pathlib import Path

import numpy as np
import torch
from tqdm import tqdm

from vilabot_warp.errors import UserError

#: Policies named by a word instead of a checkpoint path.
NAMED_POLICIES = ("heuristic", "do-nothing", "field-teacher")

#: The segmentation sources (``--seg``): the ray cast's labels, or the learned segmenter's.
SEG_MODES = ("gt", "pred")


def check_request(skill: str, policy: str, segmentation: str, caster_backend: str, segmenter: str | None = None):
    """Validate a skill-eval request without loading anything heavy; the checked checkpoint (or None)."""
    from vilabot_warp.sensors.caster import BACKENDS
    from vilabot_warp.skills.registry import SKILLS

    if skill not in SKILLS:
        raise UserError(f"unknown skill {skill!r}; choose one of {', '.join(SKILLS)}")
    if caster_backend not in BACKENDS:
        raise UserError(f"unknown ray-cast backend {caster_backend!r}; choose one of {', '.join(BACKENDS)}")
    if segmentation not in SEG_MODES:
        raise UserError(f"--seg must be gt or pred, got {segmentation!r}")
    if segmentation == "pred":
        from vilabot_warp.perception.segmenter import check_checkpoint

        check_checkpoint(segmenter)
    from vilabot_warp.skills.learned.teachers import MEMORY_TEACHER_SKILLS

    if policy == "field-teacher" and skill not in MEMORY_TEACHER_SKILLS:
        raise UserError(f"--policy field-teacher drives {', '.join(MEMORY_TEACHER_SKILLS)} only, not {skill}")
    if policy in NAMED_POLICIES:
        return None
    if "/" not in policy and not policy.endswith(".pt") and not Path(policy).exists():
        raise UserError(f"unknown policy {policy!r}; choose {' or '.join(NAMED_POLICIES)}, or give a checkpoint path")
    from vilabot_warp.eval.checkpoints import read_checkpoint

    return read_checkpoint(policy, skill)


def make_eval_env(skill, scenes, num_envs, segmentation="gt", scenes_dir=None, max_steps=None, seed=0,
                  home_seed=None, caster_backend="auto", skills=None, progress=True, use_home_cache=True, **cfg_kw):
    """The batched env over ``scenes``: generated (and cached) from ``home_seed``, or loaded by name."""
    from vilabot_warp.env.config import EnvConfig
    from vilabot_warp.skills.registry import make_env

    kw = {"num_envs": num_envs, "scenes": tuple(scenes), "skill": skill, "segmentation": segmentation,
          "seed": seed, "caster_backend": caster_backend, **cfg_kw}
    if scenes_dir is not None:
        kw["scenes_dir"] = scenes_dir
    if max_steps is not None:
        kw["max_episode_steps"] = max_steps
    cfg = EnvConfig(**kw)
    world = None
    if scenes_dir is None and home_seed is not None:
        from vilabot_warp.env.world import build_world
        from vilabot_warp.eval.homes import generated_homes

        world = build_world(cfg, scenes=generated_homes(scenes, home_seed, use_home_cache, progress))
    return make_env(cfg, world=world, skills=skills)


#: ``NavConfig.verify_stop_px`` of the classical Find skills with ``--seg pred``: the pixels of
#: the target a stop's frame must show, a tenth of the fewest a right stop's frame shows with gt
#: labels on the validation homes (``python -m vilabot_warp.eval.stop_frames --skill S``, 44
#: episodes each, 2026-12-22: the person 3,180, the goal object 76, the target receptacle 2,713).
PRED_VERIFY_STOP_PX = {"find_per": 318, "find_obj": 7, "find_tar": 271}

#: ``NavConfig.min_label_share`` of the classical Find skills with ``--seg pred``: a map cell is
#: the target only where at least this share of its points were labelled so over the episode.
#: Chosen on the 12 holdout homes, never the test homes (``vilabot skill-eval --skill find_tar
#: --seg pred --split holdout --episodes 48``, 2026-12-25): FindTar 47.9% -> 68.8% at 0.5, as the
#: twin a segmenter split a piece of furniture with no longer stays a target for good; FindObj,
#: whose goal's label flickers from frame to frame, keeps every labelled cell (README, "Perception").
PRED_MIN_LABEL_SHARE = {"find_tar": 0.5}


def make_policy(policy, env, skill: str | None = None):
    """(act(obs[, active]) -> actions, reset(env_ids)) for a named policy or a (checked) checkpoint."""
    task = env.tasks[env.task_index(skill)] if skill else env.task
    if policy == "do-nothing":
        return do_nothing_policy(task, env.num_envs)
    if policy == "heuristic":
        from vilabot_warp.env.world import intrinsics_of
        from vilabot_warp.skills.classical import make_controller

        # With a segmenter a stop is looked at again (``NavConfig.verify_stop_px``); gt labels do not err.
        nav = None
        if env.cfg.segmentation == "pred" and task.name in PRED_VERIFY_STOP_PX:
            nav = {"verify_stop_px": PRED_VERIFY_STOP_PX[task.name],
                   "min_label_share": PRED_MIN_LABEL_SHARE.get(task.name, 0.0)}
        ctrl = make_controller(task.name, env.num_envs, task.channels, task.action_names,
                               intrinsics_of(env.cfg), terminal_action=task.terminal_action, nav_overrides=nav)
        return ctrl.act, ctrl.reset
    if policy == "field-teacher":
        from vilabot_warp.env.world import intrinsics_of
        from vilabot_warp.skills.learned.field_teacher import FieldTeacherPolicy

        follower = FieldTeacherPolicy(task.name, env.num_envs, task.channels, task.action_names,
                                      intrinsics_of(env.cfg))
        return follower, follower.reset
    from vilabot_warp.eval.checkpoints import load_policy

    act = load_policy(policy, env, task.name)
    return act, act.reset  # a learned policy's memory restarts with each episode


def do_nothing_policy(task, num_envs: int):
    """(act, reset) that takes ``task``'s terminal action (stop, grasp, release) in every env at once."""
    terminal = torch.full((num_envs,), task.action_names.index(task.terminal_action), dtype=torch.long)
    return (lambda obs: terminal.clone()), (lambda env_ids: None)


def run_episodes(env, act, reset, episodes: int, desc: str, progress: bool = True,
                 before_step=None, episode_done=None, past_share=None) -> None:
    """Step ``env``'s K envs with ``act`` until each has run its share of ``episodes`` (env i the
    episodes i, i + K, ...), with a tqdm bar named ``desc``. The env starts a done env's next
    episode itself; ``reset(ids)`` is the policy's (its memory of those envs).

    Hooks: ``before_step(obs)`` runs after the actions are chosen and before the step, and what
    it returns is handed to ``episode_done(i, that, extras)`` for each env i that ends one of its
    episodes in that step; ``past_share(i)`` for an env that ends one beyond its share.
    """
    k = env.num_envs
    quota = np.array([len(range(i, episodes, k)) for i in range(k)], np.int64)
    finished = np.zeros(k, np.int64)
    reset(torch.arange(k))
    obs = env.get_observations()
    # The heuristic controllers can skip the envs that have run their share of episodes.
    takes_active = "active" in inspect.signature(act).parameters
    bar = tqdm(total=episodes, desc=desc, unit="ep", disable=not progress, file=sys.stderr)
    with torch.inference_mode():
        while (finished < quota).any():
            actions = act(obs, finished < quota) if takes_active else act(obs)
            seen = before_step(obs) if before_step is not None else None
            obs, _, dones, extras = env.step(actions)
            ids = torch.nonzero(dones).flatten().tolist()
            for i in ids:
                if finished[i] < quota[i]:
                    if episode_done is not None:
                        episode_done(i, seen, extras)
                    finished[i] += 1
                    bar.update(1)
                elif past_share is not None:
                    past_share(i)
            if ids:
                reset(torch.as_tensor(ids))
    bar.close()


def skill_eval(skill: str, policy: str, scenes, episodes: int, num_envs=None, segmentation="gt",
               scenes_dir=None, max_steps=None, seed=0, home_seed=None, caster_backend="auto",
               progress=True, trace_dir=None, trace_all=False, use_home_cache=True, segmenter=None) -> dict:
    """Run ``episodes`` episodes of ``skill`` spread over ``scenes``; the summary dict.

    ``home_seed`` given: the homes are generated (or taken from the cache) from (name, home_seed);
    else the env loads or makes them by name. Env ``i`` lives in home ``i mod len(scenes)``; each
    env runs its share of episodes (env i gets the episodes k = i, i + K, ...), so home h runs
    episodes h, h + H, ... whatever K is when K is a multiple of the number of homes (the default,
    K = number of homes). ``segmentation`` "pred" runs the segmenter of checkpoint folder
    ``segmenter`` (None: ``checkpoints/perception/``). ``trace_dir``: write ``episodes.jsonl`` and a picture of every failed
    episode (every one with ``trace_all``) there (``eval.trace``).
    """
    if episodes < 1:
        raise UserError(f"--episodes must be >= 1, got {episodes}")
    checked = check_request(skill, policy, segmentation, caster_backend, segmenter)
    k = num_envs or min(len(scenes), episodes) or 1
    tracer = None
    if trace_dir is not None:  # before the homes are built: a bad folder fails fast
        from vilabot_warp.eval.trace import EpisodeTracer

        tracer = EpisodeTracer(trace_dir, k, draw_all=trace_all)
    env = make_eval_env(skill, scenes, k, segmentation, scenes_dir, max_steps, seed, home_seed, caster_backend,
                        progress=progress, use_home_cache=use_home_cache, segmenter_path=segmenter)
    act, reset = make_policy(checked or policy, env)
    successes, spls, lengths = [], [], []
    t0 = time.time()

    def before_step(obs):
        if tracer is None:
            return None
        tracer.before_step(env)
        return env.state.scene.tolist(), env.state.episode.tolist()

    def episode_done(i, seen, extras):
        stats = extras["episode_stats"]
        if tracer is not None:
            scene_of, episode_of = seen
            tracer.episode_done(env, i, scene_of[i], episode_of[i], stats,
                                extras["final_base_xy"][i].cpu().numpy(), bool(extras["time_outs"][i]))
        successes.append(bool(stats["success"][i]))
        spls.append(float(stats["spl"][i]))
        lengths.append(int(stats["steps"][i]))

    def past_share(i):
        if tracer is not None:
            tracer.paths[i] = []  # past its share: not recorded

    run_episodes(env, act, reset, episodes, f"skill-eval {skill}", progress, before_step, episode_done, past_share)
    if progress:
        print(f"skill-eval: {len(successes)} episodes in {time.time() - t0:.1f} s", file=sys.stderr)
    return {
        "skill": skill,
        "policy": policy,
        "episodes": len(successes),
        "success_rate": round(float(np.mean(successes)), 4),
        "spl": round(float(np.mean(spls)), 4) if env.task.navigates else None,
        "mean_steps": round(float(np.mean(lengths)), 2),
    }
