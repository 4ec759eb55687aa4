"""HomeEnv: num_envs Stretch-like robots in several homes, one ray cast per step.

IsaacLab-direct style: ``step`` is a loop of small hooks. It applies the actions
(``_apply_actions``: the base and the arm, ``vilabot_warp.robot``), asks each env's skill what
happened (``SkillTask.evaluate`` only reports), applies the outcome (grasp, release), computes the
reward terms (``_get_rewards``) and the dones (``_get_dones``), resets the finished envs
(``_reset_idx``), moves the people, renders every camera of the batch in one ``RayCaster.render``
call and builds the observations (``_get_observations``).

What is fixed for the homes is ``self.tables`` (``WorldTables``); what changes is ``self.state``
(``EnvState``: the robot and the people) and ``self.episode`` (``EpisodeState``: the current
skill's goal tables); what is applied is the action vector given to ``step``.

Usage::

    env = make_env(EnvConfig(num_envs=16, scenes=("train_000",), skill="find_per"))  # vilabot_warp.skills
    obs = env.reset()                      # TensorDict: image (N, 1+C, H, W), proprio (N, 10)[, goal]
    obs, reward, dones, extras = env.step(actions)   # actions (N,) ints; rsl-rl's step signature

Several skills, one robot each (composed episodes). Given several tasks, each env is in one of
them at a time (``state.skill``), and ``begin_stage`` switches an env to another skill with a new
goal without resetting it: pose, joints, what it holds and where the people are carry over. The
observation then holds the union of the tasks' channels (``channel_names``) and ``view_for``
slices out what one skill's policy sees; actions index the env's current skill's actions.

Resets are partial: each env draws its next episode from ``rng_for(cfg.seed, home, skill,
episode)``, so an env's stream of episodes does not depend on what the other envs do.
``extras["log"]`` holds each raw reward term per step and, for the envs that finished,
``/success/<skill>``, ``/spl/<skill>`` and ``/episode_steps/<skill>``. Per env (N,) tensors for
evaluators, describing the step just taken (before any auto-reset): ``time_outs`` (truncated),
``terminated``, ``success``, ``episode_steps``, ``final_base_xy`` (N, 2), and ``episode_stats``
(a dict with ``done``, ``success``, ``spl``, ``steps``, ``episode``, ``scene``, ``collisions``).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Sequence

import torch
from tensordict import TensorDict

from vilabot_warp.conventions import rng_for, wrap_angle
from vilabot_warp.env import humans
from vilabot_warp.env.config import EnvConfig
from vilabot_warp.env.episodes import write_geodesics, write_goals, write_starts
from vilabot_warp.env.scene_index import SceneIndex
from vilabot_warp.env.sensing import observations, render_batch
from vilabot_warp.env.state import EnvState, EpisodeState
from vilabot_warp.env.tables import build_world_tables
from vilabot_warp.env.task import (
    ACTION_CODE,
    CHANNELS,
    EMBEDDING_DIM,
    EpisodeSpec,
    NoEpisode,
    Outcome,
    SkillTask,
)
from vilabot_warp.errors import UserError
from vilabot_warp.perception.segmenter import Segmenter
from vilabot_warp.robot import arm, gripper
from vilabot_warp.robot.base import BASE_RADIUS_M, forward_delta, move_base, turn
from vilabot_warp.scene.catalog import CLASS_NAMES

PROPRIO_DIM = 10
#: Draws of an episode before a home is declared unable to host the skill.
MAX_EPISODE_DRAWS = 20



class HomeEnv:
    """The batched env. See the module docstring.

    Args:
        cfg: what to simulate.
        tasks: the skill tasks the envs run (``vilabot_warp.skills.make_env`` builds them from
            ``cfg.skill``); every env starts in ``tasks[0]``.
        world: prebuilt homes, grids and caster (``vilabot_warp.env.world.build_world(cfg)`` if None).
        segmenter: the class-id predictor used when ``cfg.segmentation == "pred"`` (None: the
            checkpoint ``cfg.segmenter_path``, or the shipped one, is loaded).
    """

    def __init__(self, cfg: EnvConfig, tasks: Sequence[SkillTask], world=None, segmenter: Segmenter | None = None):
        if not tasks:
            raise UserError("HomeEnv needs at least one skill task")
        self.cfg = cfg
        #: Mixed into every episode seed (``cfg.seed``; the Gymnasium wrapper's ``reset(seed=...)`` sets it).
        self.seed = int(cfg.seed)
        self.tasks = tuple(tasks)
        self.skill = self.tasks[0]
        if cfg.segmentation == "pred" and segmenter is None:
            from vilabot_warp.perception.segmenter import check_checkpoint
            check_checkpoint(cfg.segmenter_path)  # a missing model fails before the homes are built
        if world is None:
            from vilabot_warp.env.world import build_world
            world = build_world(cfg)
        self.world = world
        if cfg.segmentation == "pred" and segmenter is None:
            from vilabot_warp.perception.segmenter import load_segmenter
            segmenter = load_segmenter(cfg.segmenter_path, tuple(world.caster.class_names), cfg.device)
        self.segmenter = segmenter
        # The classes each home may be segmented into (its object and receptacle lists, as the
        # planner is given them); the segmenter reads them only where its config says so.
        self.segmenter_vocabulary = None
        if cfg.segmentation == "pred":
            from vilabot_warp.perception.vocabulary import scene_vocabulary_masks
            # Over the segmenter's classes: a home from outside may have more (its own labels).
            names = tuple(getattr(segmenter, "class_names", None) or getattr(world.caster, "class_names", CLASS_NAMES))
            self.segmenter_vocabulary = scene_vocabulary_masks(world.scenes, names)
        self.device = cfg.device
        self.num_envs = n = int(cfg.num_envs)
        self.action_names = self.skill.action_names
        self.num_actions = max(len(t.action_names) for t in self.tasks)
        used = set().union(*(t.channels for t in self.tasks))
        assert used <= set(CHANNELS), f"unknown channels {used - set(CHANNELS)}"
        self.channel_names = tuple(c for c in CHANNELS if c in used)
        self.max_episode_length = int(cfg.max_episode_steps)
        self.half_fov = math.radians(cfg.hfov_deg) / 2.0
        self.scenes = tuple(SceneIndex(s, g, k) for k, (s, g) in enumerate(zip(world.scenes, world.grids)))
        names = tuple(getattr(world.caster, "class_names", CLASS_NAMES))
        self.tables = build_world_tables(self.scenes, names, self.device)
        self.grids = self.tables.grids
        self._build_action_tables()
        self.state = EnvState.zeros(n, self.device)
        self.state.scene[:] = torch.arange(n, device=self.device) % len(self.scenes)
        self.state.episode[:] = torch.arange(n, device=self.device) // len(self.scenes)
        self._episode_stride = math.ceil(n / len(self.scenes))
        embed = EMBEDDING_DIM * max(len(t.embeddings) for t in self.tasks)
        self.episode = EpisodeState.zeros(n, len(self.channel_names), embed, tuple(self.grids.free.shape[1:]),
                                          self.device)
        self.images = None
        # Envs whose observation somebody reads (None: all); see ``set_live``.
        self.live: torch.Tensor | None = None
        self._ran = torch.arange(n, device=self.device)
        self._reset_idx(self._ran)
        self._render()

    def _build_action_tables(self) -> None:
        """Per task, the action codes of its action indices (padded with -1) and its terminal code."""
        codes = torch.full((len(self.tasks), self.num_actions), -1, dtype=torch.long)
        for k, t in enumerate(self.tasks):
            codes[k, : len(t.action_names)] = torch.tensor([ACTION_CODE[a] for a in t.action_names])
        self._codes = codes.to(self.device)
        self._num_actions_of = torch.tensor([len(t.action_names) for t in self.tasks], device=self.device)
        self._terminal_code = torch.tensor([ACTION_CODE[t.terminal_action] for t in self.tasks], device=self.device)

    # ---- views of the tables (read by the skills' success tests) --------------------------------
    @property
    def inst_center(self) -> torch.Tensor:
        return self.tables.inst_center

    @property
    def inst_aabb(self) -> torch.Tensor:
        return self.tables.inst_aabb

    @property
    def arm_boxes(self) -> torch.Tensor:
        return self.tables.arm_boxes

    @property
    def vp_xy(self) -> torch.Tensor:
        return self.episode.vp_xy

    @property
    def vp_face(self) -> torch.Tensor:
        return self.episode.vp_face

    @property
    def vp_valid(self) -> torch.Tensor:
        return self.episode.vp_valid

    @property
    def goal_ids(self) -> torch.Tensor:
        return self.episode.goal_ids

    @property
    def to_person(self) -> torch.Tensor:
        return self.episode.to_person

    @property
    def task(self) -> SkillTask:
        """The first (for a one-skill env, the only) skill task."""
        return self.skill

    @property
    def episode_length_buf(self) -> torch.Tensor:
        return self.state.step

    @episode_length_buf.setter
    def episode_length_buf(self, value: torch.Tensor) -> None:
        self.state.step[:] = value

    def camera_yaw(self) -> torch.Tensor:
        return wrap_angle(self.state.base_yaw + self.state.head_pan)

    def task_index(self, name: str) -> int:
        """Index of the named skill in ``tasks``."""
        for k, t in enumerate(self.tasks):
            if t.name == name:
                return k
        raise UserError(f"this env runs skills {[t.name for t in self.tasks]}, not {name!r}")

    def task_of(self, i: int) -> SkillTask:
        """The skill env ``i`` is in now."""
        return self.tasks[int(self.state.skill[i])]

    # ---- public API ------------------------------------------------------------------------------
    def reset(self) -> TensorDict:
        """Reset every env (their next episodes) and return the observations."""
        self._reset_idx(self._ran)
        self._render()
        return self._get_observations()

    def reset_idx(self, env_ids) -> TensorDict:
        """Start the next episode of ``env_ids`` only (needed when ``cfg.auto_reset`` is off)."""
        self._reset_idx(torch.as_tensor(env_ids, dtype=torch.long, device=self.device).reshape(-1))
        self._render()
        return self._get_observations()

    def reset_to(self, env_ids, episodes) -> TensorDict:
        """Reset ``env_ids`` to the given episode numbers (for evaluation over fixed episodes)."""
        ids = torch.as_tensor(env_ids, dtype=torch.long, device=self.device).reshape(-1)
        self.state.episode[ids] = torch.as_tensor(episodes, dtype=torch.long, device=self.device).reshape(-1)
        self._reset_idx(ids, advance=False)
        self._render()
        return self._get_observations()

    def get_observations(self) -> TensorDict:
        return self._get_observations()

    def set_episode(self, env_id: int, spec: EpisodeSpec, render: bool = True) -> TensorDict | None:
        """Start env ``env_id`` on a hand-made episode of its current skill (scripted checks, the
        composed evaluation's first stage); re-renders unless ``render`` is False."""
        self._write_specs([int(env_id)], [spec])
        if render:
            self._render()
            return self._get_observations()
        return None

    def begin_stage(self, env_id: int, task: str, spec: EpisodeSpec, render: bool = True) -> TensorDict | None:
        """Switch env ``env_id`` to skill ``task`` with the goal of ``spec`` (its start fields are
        ignored): the robot, what it holds and the people carry over; the skill's step counter,
        collisions and path restart. The composed evaluation calls this between stages."""
        i = int(env_id)
        s = self.state
        k = self.task_index(task)
        s.skill[i] = k
        s.step[i] = 0
        s.collisions[i] = 0
        s.path_length[i] = 0.0
        s.start_xy[i] = s.base_xy[i]
        s.start_yaw[i] = s.base_yaw[i]
        write_goals(self.episode, [i], [spec], self.channel_names, self.tables.class_ids, [bool(self.tasks[k].embeddings)])
        write_geodesics(s, self.episode, self.grids, [i], [self.scenes[int(s.scene[i])]], [spec], [task])
        if render:
            self._render()
            return self._get_observations()
        return None

    def draw_episode(self, env_id: int, episode: int) -> EpisodeSpec:
        """The episode env ``env_id``'s skill draws for its home at episode number ``episode``."""
        scene = self.scenes[int(self.state.scene[env_id])]
        task = self.task_of(env_id)
        return task.sample_episode(scene, rng_for(self.seed, scene.scene.name, task.name, int(episode), 0))

    def refresh(self, env_ids=None) -> TensorDict:
        """Re-render after the state was edited by hand (tests, scripted checks, a composed run's
        next stage); with ``env_ids``, only those envs (the others' state is as last rendered)."""
        gripper.carry(self.state, self.tables.inst_center)
        self._render(env_ids)
        return self._get_observations()

    def set_live(self, live) -> None:
        """Say which envs' observations will be read ((N,) bool; None: all). With ground-truth
        segmentation, ``step`` then casts only those cameras and keeps the others' last images:
        a composed run's envs that have run out of episodes idle for the batch's last few hundred
        steps, and casting them was most of those steps. Each camera's image depends on its own
        pose only, so the live envs see the very same pixels. With predicted segmentation every
        camera is still cast (a network's outputs need not be the same for a smaller batch)."""
        self.live = None if live is None else torch.as_tensor(live, dtype=torch.bool, device=self.device).clone()

    def action_index(self, name: str, env_id: int = 0) -> int:
        """The action index of a named action in env ``env_id``'s current skill's action set."""
        names = self.task_of(env_id).action_names
        if name not in names:
            raise UserError(f"skill {self.task_of(env_id).name} has no action {name!r}; it has {names}")
        return names.index(name)

    def view_for(self, obs: TensorDict, task: SkillTask) -> TensorDict:
        """The observation groups one skill's policy sees: its own channels and goal width."""
        if self.channel_names == task.channels and len(self.tasks) == 1:
            return obs
        keep = [0] + [1 + self.channel_names.index(c) for c in task.channels]
        groups = {"image": obs["image"][:, keep], "proprio": obs["proprio"]}
        if task.embeddings:
            groups["goal"] = obs["goal"][:, : EMBEDDING_DIM * len(task.embeddings)]
        return TensorDict(groups, batch_size=obs.batch_size, device=obs.device)

    def step(self, actions) -> tuple[TensorDict, torch.Tensor, torch.Tensor, dict]:
        """Advance every env one step.

        Args:
            actions: (N,) or (N, 1) action indices into each env's current skill's ``action_names``
                (ints, or integral floats).

        Returns:
            obs, reward (N,), dones (N,) bool (terminated or timed out; those envs are reset), extras.
        """
        code = self._validate_actions(actions)
        s = self.state
        collided = self._apply_actions(code)
        ended = code == self._terminal_code[s.skill]
        success = self._evaluate(ended) & ended
        terms = self._get_rewards(success, collided)
        reward = sum(getattr(self.cfg.rewards, k) * v for k, v in terms.items())
        s.step += 1
        s.clock += 1
        terminated, truncated = self._get_dones(ended)
        done = terminated | truncated
        s.done[:] = done
        s.success[:] = success
        extras = self._extras(terms, done, truncated, success)
        extras["terminated"] = terminated
        extras["final_base_xy"] = s.base_xy.clone()
        ids = torch.nonzero(done).flatten()
        if len(ids) and self.cfg.auto_reset:
            self._reset_idx(ids)
        humans.update_humans(s, self.episode)
        self._render(None if self.live is None else torch.nonzero(self.live).flatten())
        return self._get_observations(), reward, done, extras

    # ---- step hooks ------------------------------------------------------------------------------
    def _validate_actions(self, actions) -> torch.Tensor:
        a = torch.as_tensor(actions, device=self.device)
        if a.ndim == 2 and a.shape[1] == 1:
            a = a[:, 0]
        if a.shape != (self.num_envs,):
            raise UserError(f"actions must have shape ({self.num_envs},) or ({self.num_envs}, 1), "
                            f"got {tuple(a.shape)}")
        if a.is_floating_point():
            if not torch.isfinite(a).all():
                raise UserError("actions contain NaN or inf")
            if not (a == torch.round(a)).all():
                raise UserError("actions must be integer action indices")
        a = a.long()
        limit = self._num_actions_of[self.state.skill]
        if (a < 0).any() or (a >= limit).any():
            bad = int(torch.nonzero((a < 0) | (a >= limit))[0])
            task = self.task_of(bad)
            raise UserError(f"actions must be in 0..{len(task.action_names) - 1} for skill {task.name} "
                            f"({', '.join(task.action_names)}); got {a.min().item()}..{a.max().item()}")
        return self._codes[self.state.skill, a]

    def _apply_actions(self, code: torch.Tensor) -> torch.Tensor:
        """Move the base and the joints by the action codes; (N,) bool the move was blocked."""
        s, boxes = self.state, self.tables.arm_boxes
        fwd = code == ACTION_CODE["move_forward"]
        delta = forward_delta(s.base_yaw) * fwd[:, None]
        blockers = humans.walking_blockers(s, self.episode)
        new_xy, hit = move_base(self.grids, s.scene, s.base_xy, delta, blockers,
                                humans.PERSON_RADIUS_M + BASE_RADIUS_M)
        direction = (code == ACTION_CODE["turn_left"]).long() - (code == ACTION_CODE["turn_right"]).long()
        new_yaw = turn(s.base_yaw, direction)
        # An extended arm moves with the base: a drive or turn that would push the gripper into
        # furniture or a person is refused.
        moving = fwd | (direction != 0)
        arm_hit = moving & gripper.gripper_blocked(boxes, s.scene, new_xy, new_yaw, s.lift, s.extension)
        new_xy = torch.where(arm_hit[:, None], s.base_xy, new_xy)
        new_yaw = torch.where(arm_hit, s.base_yaw, new_yaw)
        s.path_length += torch.linalg.norm(new_xy - s.base_xy, dim=-1)
        s.base_xy[:] = new_xy
        s.base_yaw[:] = new_yaw
        collided = (hit & fwd) | arm_hit
        signed = lambda up, down: (code == ACTION_CODE[up]).float() - (code == ACTION_CODE[down]).float()
        tilt, pan = signed("tilt_up", "tilt_down"), signed("pan_left", "pan_right")
        lift, ext = signed("lift_up", "lift_down"), signed("extend", "retract")
        p, t, new_lift, new_ext = arm.clamp_joints(s.head_pan + pan * arm.PAN_STEP_RAD,
                                                   s.head_tilt + tilt * arm.TILT_STEP_RAD,
                                                   s.lift + lift * arm.LIFT_STEP_M,
                                                   s.extension + ext * arm.EXTEND_STEP_M)
        s.head_pan[:], s.head_tilt[:] = p, t
        arm_moved = (lift != 0) | (ext != 0)
        if arm_moved.any():
            blocked = arm_moved & gripper.gripper_blocked(boxes, s.scene, s.base_xy, s.base_yaw, new_lift, new_ext)
            s.lift[:] = torch.where(blocked, s.lift, new_lift)
            s.extension[:] = torch.where(blocked, s.extension, new_ext)
            collided = collided | blocked
        s.collisions += collided.long()
        gripper.carry(s, self.tables.inst_center)
        return collided

    def _evaluate(self, ended: torch.Tensor) -> torch.Tensor:
        """Each env's skill's success test; the env applies what the outcomes ask (grasp, release)."""
        s = self.state
        success = torch.zeros_like(ended)
        for k, task in enumerate(self.tasks):
            mine = s.skill == k if len(self.tasks) > 1 else torch.ones_like(ended)
            if not mine.any():
                continue
            out: Outcome = task.evaluate(self, ended & mine)
            success |= out.success & mine
            if out.grasp is not None:
                gripper.attach(s, self.tables.inst_center, ended & mine & (out.grasp > 0), out.grasp)
            if out.release is not None:
                gripper.release(s, self.tables.inst_center, self.tables.inst_aabb, out.release & mine, out.release_z)
        return success

    def _geodesic_now(self) -> torch.Tensor:
        s = self.state
        row, col, inside = self.grids.cell_of(s.scene, s.base_xy)
        d = self.episode.geo[self._ran, row, col]
        return torch.where(inside, d, torch.full_like(d, float("inf")))

    def _get_rewards(self, success, collided) -> dict[str, torch.Tensor]:
        s = self.state
        geo_now = self._geodesic_now()
        both = torch.isfinite(geo_now) & torch.isfinite(s.geo_prev)
        shaping = torch.where(both, s.geo_prev - geo_now, torch.zeros_like(geo_now))
        s.geo_prev[:] = geo_now
        return {
            "slack": torch.ones(self.num_envs, device=self.device),
            "success": success.float(),
            "geodesic": shaping,
            "collision": collided.float(),
        }

    def _get_dones(self, ended: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        truncated = (self.state.step >= self.max_episode_length) & ~ended
        return ended.clone(), truncated

    def _extras(self, terms, done, truncated, success) -> dict:
        s = self.state
        log = {f"/reward/{k}": v.clone() for k, v in terms.items()}
        spl = torch.where(success, s.geo_start / torch.maximum(s.path_length, s.geo_start).clamp_min(1e-6),
                          torch.zeros_like(s.geo_start))
        spl = torch.where(torch.isfinite(spl), spl, torch.zeros_like(spl))
        for k, task in enumerate(self.tasks):
            mine = done & (s.skill == k)
            if mine.any():
                log[f"/success/{task.name}"] = success[mine].float()
                log[f"/spl/{task.name}"] = spl[mine]
                log[f"/episode_steps/{task.name}"] = s.step[mine].float()
        episode = {"done": done.clone(), "success": success.clone(), "spl": spl,
                   "steps": s.step.clone(), "episode": s.episode.clone(),
                   "scene": s.scene.clone(), "collisions": s.collisions.clone()}
        return {"time_outs": truncated.clone(), "log": log, "episode_stats": episode,
                "success": success.clone(), "episode_steps": s.step.clone()}

    # ---- resets ----------------------------------------------------------------------------------
    def _reset_idx(self, env_ids: torch.Tensor, advance: bool = True) -> None:
        """Draw new episodes for ``env_ids`` only; every other env keeps its state bit for bit."""
        s = self.state
        if advance and s.step[env_ids].gt(0).any():
            # Each home hands its envs disjoint episode numbers.
            moved = env_ids[s.step[env_ids] > 0]
            s.episode[moved] += self._episode_stride
        ids = env_ids.tolist()
        self._write_specs(ids, [self._draw_spec(i) for i in ids])

    def _draw_spec(self, i: int) -> EpisodeSpec:
        """Env ``i``'s next episode: its skill's draw for its home and episode number (redrawn
        when a draw finds no episode), with the person's walk where people walk."""
        s = self.state
        scene = self.scenes[int(s.scene[i])]
        task = self.task_of(i)
        last = None
        for attempt in range(MAX_EPISODE_DRAWS):
            rng = rng_for(self.seed, scene.scene.name, task.name, int(s.episode[i]), attempt)
            try:
                spec = task.sample_episode(scene, rng)
            except NoEpisode as error:
                last = error
                continue
            if self.cfg.humans_walk and spec.person and rng.uniform() < self.cfg.human_walk_prob:
                spec.walk_path = humans.plan_walk(scene, spec.person, rng, self.cfg.human_speed_m_per_step)
                if spec.walk_path is not None:
                    spec = task.on_person_walk(spec, scene)
            return spec
        raise UserError(f"home {scene.scene.name!r} cannot host skill {task.name}: {last}")

    def _write_specs(self, ids: list[int], specs: list[EpisodeSpec]) -> None:
        """Envs ``ids`` start ``specs``: the robots' starts, then their current skills' goals."""
        if not ids:
            return
        scenes = [self.scenes[k] for k in self.state.scene[ids].tolist()]
        tasks = [self.task_of(i) for i in ids]
        write_starts(self.state, self.episode, ids, scenes, specs)
        write_goals(self.episode, ids, specs, self.channel_names, self.tables.class_ids,
                    [bool(t.embeddings) for t in tasks])
        holding = [(i, sp.held) for i, sp in zip(ids, specs) if sp.held]
        if holding:
            mask = torch.zeros(self.num_envs, dtype=torch.bool, device=self.device)
            held = torch.zeros(self.num_envs, dtype=torch.long, device=self.device)
            for i, instance in holding:
                mask[i], held[i] = True, int(instance)
            gripper.attach(self.state, self.tables.inst_center, mask, held)
        write_geodesics(self.state, self.episode, self.grids, ids, scenes, specs, [t.name for t in tasks])

    # ---- people ----------------------------------------------------------------------------------
    def start_walk(self, env_ids) -> torch.Tensor:
        """V2: the person of each env in ``env_ids`` sets off now to another activity spot (e.g.
        right after giving the request); (len,) bool which of them have somewhere to go."""
        ids = torch.as_tensor(env_ids, dtype=torch.long, device=self.device).reshape(-1)
        started = torch.zeros(len(ids), dtype=torch.bool)
        for k, i in enumerate(ids.tolist()):
            person = int(self.state.human_id[i])
            if not person:
                continue
            scene = self.scenes[int(self.state.scene[i])]
            rng = rng_for(self.seed, scene.scene.name, self.task_of(i).name, int(self.state.episode[i]), "walk",
                          int(self.state.clock[i]))
            path = humans.plan_walk(scene, person, rng, self.cfg.human_speed_m_per_step)
            humans.set_walk(self.episode, i, path, int(self.state.clock[i]))
            started[k] = path is not None and len(path) > 1
        return started

    # ---- sensing ---------------------------------------------------------------------------------
    def _render(self, env_ids=None) -> None:
        """Ray-cast every camera of the batch in one call, or only ``env_ids``'s (gt segmentation:
        the others keep their last images); keeps depth, class and instance images."""
        ids = None if env_ids is None else torch.as_tensor(env_ids, dtype=torch.long, device=self.device).reshape(-1)
        if ids is None or self.images is None or self.cfg.segmentation != "gt":
            self.images, self.depth, self.class_image, self.instance_image = render_batch(self)
            return
        if len(ids) == 0:
            return
        images, depth, class_image, instance_image = render_batch(self, ids)
        # New arrays, not writes into the old ones: a caller may still hold the last frame.
        self.depth, self.class_image, self.instance_image = (
            _with_rows(old, ids, new) for old, new in ((self.depth, depth), (self.class_image, class_image),
                                                       (self.instance_image, instance_image)))
        self.images = dataclasses.replace(self.images, depth=self.depth.cpu().numpy(),
                                          class_id=self.class_image.cpu().numpy(),
                                          instance_id=self.instance_image.cpu().numpy(), rgb=None)

    def _get_observations(self) -> TensorDict:
        return observations(self)


def _with_rows(old: torch.Tensor, ids: torch.Tensor, rows: torch.Tensor) -> torch.Tensor:
    """A copy of ``old`` with rows ``ids`` replaced by ``rows``."""
    out = old.clone()
    out[ids] = rows
    return out
