"""HomeEnv: num_envs Stretch-like robots in several homes, one skill, one ray cast per step.

IsaacLab-direct style: ``step`` applies the actions, evaluates the skill's success test, computes
the reward terms and the dones, resets the finished envs (``_reset_idx``), then renders every
camera of the batch in one ``RayCaster.render`` call and builds the observations. Resets are
partial: each env draws its next episode from ``rng_for(cfg.seed, home, skill, episode)``, so an
env's stream of episodes does not depend on what the other envs do.

Usage::

    env = HomeEnv(EnvConfig(num_envs=16, scenes=("train_000",), skill="find_per"))
    obs = env.reset()                      # TensorDict: image (N, 1+C, H, W), proprio (N, 10)[, goal]
    obs, reward, dones, extras = env.step(actions)   # actions (N,) ints; rsl-rl's step signature

The observations are described in ``vilabot_warp.skills.base``; ``env.action_names`` and
``env.channel_names`` name the action indices and the semantic channels. ``extras["log"]`` holds
each raw reward term per step and, for the envs that finished, ``/success/<skill>``,
``/spl/<skill>`` and ``/episode_steps/<skill>``. Per env (N,) tensors for evaluators, describing
the step just taken (before any auto-reset): ``time_outs`` (truncated), ``terminated``,
``success``, ``episode_steps``, ``final_base_xy`` (N, 2), and ``episode_stats`` (a dict with
``done``, ``success``, ``spl``, ``steps``, ``episode``, ``scene``, ``collisions``). After the step,
finished envs have already started their next episode (``state.geo_start`` is its shortest path).
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np
import torch
from tensordict import TensorDict

from vilabot_warp.conventions import rng_for
from vilabot_warp.env.config import EnvConfig
from vilabot_warp.env.humans import PERSON_RADIUS_M, own_anchor, plan_walk
from vilabot_warp.env.scene_index import SceneIndex
from vilabot_warp.env.state import EnvState
from vilabot_warp.errors import UserError
from vilabot_warp.robot import arm
from vilabot_warp.robot.base import BASE_RADIUS_M, GridBatch, forward_delta, move_base, turn, wrap_angle
from vilabot_warp.scene.catalog import CLASS_NAMES
from vilabot_warp.sensors.types import CameraPoses, DynamicInstances
from vilabot_warp.skills.base import ACTION_CODE, CHANNELS, EpisodeSpec, NoEpisode, ring_points

#: Initial width of the per-episode viewpoint tables (they grow when an episode has more: a
#: category on several receptacles brings every one's viewpoints, up to 1024 each).
MAX_VIEWPOINTS = 256
MAX_INSTANCES = 16  # initial width of goal_ids (it grows like the viewpoint tables)
PROPRIO_DIM = 10

#: A segmenter maps rgb (N, H, W, 3) uint8 and depth (N, H, W) m to class ids (N, H, W) int, indices
#: into the caster's ``class_names`` (the catalogue's ``CLASS_NAMES`` for generated homes).
Segmenter = Callable[[np.ndarray, np.ndarray], np.ndarray]


class HomeEnv:
    """The batched env. See the module docstring.

    Args:
        cfg: what to simulate.
        world: prebuilt homes, grids and caster (``vilabot_warp.env.world.build_world(cfg)`` if None).
        segmenter: the class-id predictor used when ``cfg.segmentation == "predicted"``.
    """

    def __init__(self, cfg: EnvConfig, world=None, segmenter: Segmenter | None = None):
        from vilabot_warp.skills.registry import make_skill

        self.cfg = cfg
        #: Mixed into every episode seed (``cfg.seed``; the Gymnasium wrapper's ``reset(seed=...)`` sets it).
        self.seed = int(cfg.seed)
        self.skill = make_skill(cfg.skill)
        if cfg.segmentation == "predicted" and segmenter is None:
            raise UserError("segmentation='predicted' needs a segmentation model and none is available yet; "
                            "use segmentation='gt'")
        self.segmenter = segmenter
        if world is None:
            from vilabot_warp.env.world import build_world
            world = build_world(cfg)
        self.world = world
        self.device = cfg.device
        self.num_envs = int(cfg.num_envs)
        self.action_names = self.skill.action_names
        self.num_actions = len(self.action_names)
        self.channel_names = self.skill.channels
        self._person_channel = self.channel_names.index("person") if "person" in self.channel_names else None
        self.max_episode_length = int(cfg.max_episode_steps)
        self.half_fov = math.radians(cfg.hfov_deg) / 2.0
        self.scenes = tuple(SceneIndex(s, g, k) for k, (s, g) in enumerate(zip(world.scenes, world.grids)))
        self._build_tables()
        dev = self.device
        n = self.num_envs
        self._codes = torch.tensor([ACTION_CODE[a] for a in self.action_names], dtype=torch.long, device=dev)
        self._terminal_code = ACTION_CODE[self.skill.terminal_action]
        self.state = EnvState.zeros(n, dev)
        self.state.scene[:] = torch.arange(n, device=dev) % len(self.scenes)
        self.state.episode[:] = torch.arange(n, device=dev) // len(self.scenes)
        self._episode_stride = math.ceil(n / len(self.scenes))
        # Per-episode success tables (padded).
        self.vp_xy = torch.zeros(n, MAX_VIEWPOINTS, 2, device=dev)
        self.vp_face = torch.zeros(n, MAX_VIEWPOINTS, 2, device=dev)
        self.vp_valid = torch.zeros(n, MAX_VIEWPOINTS, dtype=torch.bool, device=dev)
        self.goal_ids = torch.zeros(n, MAX_INSTANCES, dtype=torch.long, device=dev)
        self.to_person = torch.zeros(n, dtype=torch.bool, device=dev)
        self.channel_class = torch.full((n, len(self.channel_names)), -1, dtype=torch.long, device=dev)
        self.goal_embedding = torch.zeros(n, 384 * len(self.skill.embeddings), device=dev)
        h, w = self.grids.free.shape[1:]
        self.geo = torch.full((n, h, w), float("inf"), device=dev)
        self.walk = torch.zeros(n, 1, 3, device=dev)
        self.walk_len = torch.zeros(n, dtype=torch.long, device=dev)
        self.walk_t0 = torch.zeros(n, dtype=torch.long, device=dev)
        self.images = None
        self._ran = torch.arange(n, device=dev)
        self._reset_idx(torch.arange(n, device=dev))
        self._render()

    # ---- public API ------------------------------------------------------------------------------
    @property
    def episode_length_buf(self) -> torch.Tensor:
        return self.state.step

    @episode_length_buf.setter
    def episode_length_buf(self, value: torch.Tensor) -> None:
        self.state.step[:] = value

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

    def set_episode(self, env_id: int, spec: EpisodeSpec) -> TensorDict:
        """Start env ``env_id`` on a hand-made episode (scripted checks, demos); re-renders."""
        self._write_spec(int(env_id), self.scenes[int(self.state.scene[env_id])], spec)
        self._render()
        return self._get_observations()

    def draw_episode(self, env_id: int, episode: int) -> EpisodeSpec:
        """The episode the skill draws for env ``env_id``'s home at episode number ``episode``."""
        scene = self.scenes[int(self.state.scene[env_id])]
        return self.skill.sample_episode(scene, rng_for(self.seed, scene.scene.name, self.skill.name,
                                                        int(episode), 0))

    def refresh(self) -> TensorDict:
        """Re-render after the state was edited by hand (tests, scripted checks)."""
        self._update_held()
        self._render()
        return self._get_observations()

    def action_index(self, name: str) -> int:
        """The action index of a named action in this skill's action set."""
        if name not in self.action_names:
            raise UserError(f"skill {self.skill.name} has no action {name!r}; it has {self.action_names}")
        return self.action_names.index(name)

    @property
    def task(self):
        """The skill task (alias of ``skill``)."""
        return self.skill

    def step(self, actions) -> tuple[TensorDict, torch.Tensor, torch.Tensor, dict]:
        """Advance every env one step.

        Args:
            actions: (N,) or (N, 1) action indices into ``action_names`` (ints, or integral floats).

        Returns:
            obs, reward (N,), dones (N,) bool (terminated or timed out; those envs are reset), extras.
        """
        code = self._validate_actions(actions)
        s = self.state
        collided = self._apply_actions(code)
        ended = code == self._terminal_code
        success = self.skill.evaluate(self, ended) & ended
        geo_now = self._geodesic_now()
        terms = self._get_rewards(success, collided, geo_now)
        reward = sum(getattr(self.cfg.rewards, k) * v for k, v in terms.items())
        s.step += 1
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
        self._update_humans()
        self._render()
        return self._get_observations(), reward, done, extras

    # ---- step pieces -----------------------------------------------------------------------------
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
        if (a < 0).any() or (a >= self.num_actions).any():
            raise UserError(f"actions must be in 0..{self.num_actions - 1} for skill {self.skill.name} "
                            f"({', '.join(self.action_names)}); got {a.min().item()}..{a.max().item()}")
        return self._codes[a]

    def _apply_actions(self, code: torch.Tensor) -> torch.Tensor:
        s = self.state
        fwd = code == ACTION_CODE["move_forward"]
        delta = forward_delta(s.base_yaw) * fwd[:, None]
        blockers = None
        if (self.walk_len > 1).any():
            walking = (self.walk_len > 1)[:, None]
            blockers = torch.where(walking, s.human_xy, torch.full_like(s.human_xy, float("nan")))[:, None, :]
        new_xy, hit = move_base(self.grids, s.scene, s.base_xy, delta, blockers, PERSON_RADIUS_M + BASE_RADIUS_M)
        direction = (code == ACTION_CODE["turn_left"]).long() - (code == ACTION_CODE["turn_right"]).long()
        new_yaw = turn(s.base_yaw, direction)
        # An extended arm moves with the base: a drive or turn that would push the gripper into
        # furniture or a person is refused.
        moving = fwd | (direction != 0)
        arm_hit = moving & self._gripper_blocked(new_xy, new_yaw, s.lift, s.extension)
        new_xy = torch.where(arm_hit[:, None], s.base_xy, new_xy)
        new_yaw = torch.where(arm_hit, s.base_yaw, new_yaw)
        self.state.path_length += torch.linalg.norm(new_xy - s.base_xy, dim=-1)
        s.base_xy[:] = new_xy
        s.base_yaw[:] = new_yaw
        collided = (hit & fwd) | arm_hit
        tilt = (code == ACTION_CODE["tilt_up"]).float() - (code == ACTION_CODE["tilt_down"]).float()
        pan = (code == ACTION_CODE["pan_left"]).float() - (code == ACTION_CODE["pan_right"]).float()
        lift = (code == ACTION_CODE["lift_up"]).float() - (code == ACTION_CODE["lift_down"]).float()
        ext = (code == ACTION_CODE["extend"]).float() - (code == ACTION_CODE["retract"]).float()
        p, t, new_lift, new_ext = arm.clamp_joints(s.head_pan + pan * arm.PAN_STEP_RAD,
                                                   s.head_tilt + tilt * arm.TILT_STEP_RAD,
                                                   s.lift + lift * arm.LIFT_STEP_M,
                                                   s.extension + ext * arm.EXTEND_STEP_M)
        s.head_pan[:], s.head_tilt[:] = p, t
        arm_moved = (lift != 0) | (ext != 0)
        if arm_moved.any():
            blocked = arm_moved & self._gripper_blocked(s.base_xy, s.base_yaw, new_lift, new_ext)
            s.lift[:] = torch.where(blocked, s.lift, new_lift)
            s.extension[:] = torch.where(blocked, s.extension, new_ext)
            collided = collided | blocked
        s.collisions += collided.long()
        self._update_held()
        return collided

    def _gripper_blocked(self, base_xy: torch.Tensor, base_yaw: torch.Tensor, lift: torch.Tensor,
                         extension: torch.Tensor) -> torch.Tensor:
        """(N,) bool: at this pose and these joints the gripper point would be inside furniture or a
        person. A retracted arm (extension 0) is tucked over the base and never collides."""
        s = self.state
        g = arm.gripper_point_w(base_xy, base_yaw, lift, extension)
        box = self.arm_boxes[s.scene]  # (N, K, 2, 3): furniture boxes, people's body-part boxes
        inside = ((g[:, None, :] >= box[:, :, 0]) & (g[:, None, :] <= box[:, :, 1])).all(dim=-1)
        return inside.any(dim=1) & (extension > 1e-6)

    def _update_held(self) -> None:
        """Carry the held object with the gripper (its aabb centre sits on the gripper point)."""
        s = self.state
        holding = s.held > 0
        if not holding.any():
            return
        g = arm.gripper_point_w(s.base_xy, s.base_yaw, s.lift, s.extension)
        c = self.inst_center[s.scene, s.held]
        motion = torch.cat([g - c, wrap_angle(s.base_yaw - s.held_yaw0)[:, None]], dim=-1)
        s.object_motion[:] = torch.where(holding[:, None], motion, s.object_motion)
        s.moved_object[:] = torch.where(holding, s.held, s.moved_object)

    def attach(self, mask: torch.Tensor, instance: torch.Tensor) -> None:
        """Grasp: envs in ``mask`` (N,) now hold ``instance`` (N,)."""
        s = self.state
        s.held[:] = torch.where(mask, instance, s.held)
        s.gripper_closed |= mask
        s.held_yaw0[:] = torch.where(mask, s.base_yaw, s.held_yaw0)
        self._update_held()

    def release(self, mask: torch.Tensor, onto_z: torch.Tensor | None = None) -> None:
        """Open the gripper in ``mask``; the object rests with its bottom at ``onto_z`` (N,) m under
        the gripper, or is taken away (moved out of view) where ``onto_z`` is NaN or None."""
        s = self.state
        holding = mask & (s.held > 0)
        if holding.any():
            half = 0.5 * (self.inst_aabb[s.scene, s.held, 1, 2] - self.inst_aabb[s.scene, s.held, 0, 2])
            z = onto_z if onto_z is not None else torch.full_like(half, float("nan"))
            target_dz = torch.where(torch.isnan(z), torch.full_like(z, -100.0),
                                    z + half - self.inst_center[s.scene, s.held, 2])
            placed = s.object_motion.clone()
            placed[:, 2] = target_dz
            s.object_motion[:] = torch.where(holding[:, None], placed, s.object_motion)
            s.held[:] = torch.where(holding, torch.zeros_like(s.held), s.held)
        s.gripper_closed &= ~mask

    def _geodesic_now(self) -> torch.Tensor:
        s = self.state
        row, col, inside = self.grids.cell_of(s.scene, s.base_xy)
        d = self.geo[self._ran, row, col]
        return torch.where(inside, d, torch.full_like(d, float("inf")))

    def _get_rewards(self, success, collided, geo_now) -> dict[str, torch.Tensor]:
        s = self.state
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
        name = self.skill.name
        log = {f"/reward/{k}": v.clone() for k, v in terms.items()}
        spl = torch.where(success, self.state.geo_start / torch.maximum(self.state.path_length, self.state.geo_start).clamp_min(1e-6),
                          torch.zeros_like(self.state.geo_start))
        spl = torch.where(torch.isfinite(spl), spl, torch.zeros_like(spl))
        if done.any():
            log[f"/success/{name}"] = success[done].float()
            log[f"/spl/{name}"] = spl[done]
            log[f"/episode_steps/{name}"] = self.state.step[done].float()
        episode = {"done": done.clone(), "success": success.clone(), "spl": spl,
                   "steps": self.state.step.clone(), "episode": self.state.episode.clone(),
                   "scene": self.state.scene.clone(), "collisions": self.state.collisions.clone()}
        return {"time_outs": truncated.clone(), "log": log, "episode_stats": episode,
                "success": success.clone(), "episode_steps": self.state.step.clone()}

    # ---- resets ----------------------------------------------------------------------------------
    def _reset_idx(self, env_ids: torch.Tensor, advance: bool = True) -> None:
        """Draw new episodes for ``env_ids`` only; every other env keeps its state bit for bit."""
        s = self.state
        if advance and s.step[env_ids].gt(0).any():
            # Each home hands its envs disjoint episode numbers.
            moved = env_ids[s.step[env_ids] > 0]
            s.episode[moved] += self._episode_stride
        for i in env_ids.tolist():
            self._reset_one(i)

    def _reset_one(self, i: int) -> None:
        s = self.state
        scene = self.scenes[int(s.scene[i])]
        spec = None
        for attempt in range(20):
            rng = rng_for(self.seed, scene.scene.name, self.skill.name, int(s.episode[i]), attempt)
            try:
                spec = self.skill.sample_episode(scene, rng)
            except NoEpisode as error:
                last = error
                continue
            if self.cfg.humans_walk and spec.person and rng.uniform() < self.cfg.human_walk_prob:
                spec.walk_path = plan_walk(scene, spec.person, rng, self.cfg.human_speed_m_per_step)
                if spec.walk_path is not None and self.skill.name == "find_per":
                    end = spec.walk_path[-1, :2]
                    goals = ring_points(end)
                    spec.geo_goals = goals[scene.is_free(goals)]
                    spec.geo_key = f"person_walk:{end[0]:.3f},{end[1]:.3f}"
            break
        if spec is None:
            raise UserError(f"home {scene.scene.name!r} cannot host skill {self.skill.name}: {last}")
        self._write_spec(i, scene, spec)

    def _write_spec(self, i: int, scene: SceneIndex, spec: EpisodeSpec) -> None:
        s, dev = self.state, self.device
        t = lambda x, dt=torch.float32: torch.as_tensor(np.asarray(x), dtype=dt, device=dev)
        s.base_xy[i] = t(spec.start_xy)
        s.base_yaw[i] = float(wrap_angle(torch.tensor(spec.start_yaw)))
        s.start_xy[i] = s.base_xy[i]
        s.start_yaw[i] = s.base_yaw[i]
        pan, tilt, lift, ext = arm.clamp_joints(*(torch.tensor(float(v)) for v in
                                                  (spec.head_pan, spec.head_tilt, spec.lift, spec.extension)))
        s.head_pan[i], s.head_tilt[i], s.lift[i], s.extension[i] = pan, tilt, lift, ext
        s.step[i] = 0
        s.collisions[i] = 0
        s.held[i] = 0
        s.gripper_closed[i] = False
        s.object_motion[i] = 0.0
        s.moved_object[i] = 0
        s.human_id[i] = spec.person
        home = t(scene.center[spec.person, :2]) if spec.person else torch.zeros(2, device=dev)
        s.human_home_xy[i] = home
        s.human_xy[i] = home
        s.human_dyaw[i] = 0.0
        anchor = own_anchor(scene, spec.person) if spec.person else -1
        s.human_yaw[i] = float(scene.anchors[anchor, 2]) if anchor >= 0 else 0.0
        self.state.path_length[i] = 0.0
        self._set_walk(i, spec.walk_path, 0)
        # Success tables.
        vp = np.asarray(spec.viewpoints, np.float32).reshape(-1, 2)
        face = np.asarray(spec.face, np.float32).reshape(-1, 2)[: len(vp)]
        if len(vp) > self.vp_xy.shape[1]:
            self._grow_viewpoint_tables(len(vp))
        if len(face) < len(vp):
            face = np.concatenate([face, np.full((len(vp) - len(face), 2), np.nan, np.float32)])
        self.vp_valid[i] = False
        self.vp_xy[i, : len(vp)] = t(vp)
        self.vp_face[i, : len(vp)] = t(face)
        self.vp_valid[i, : len(vp)] = True
        ids = np.asarray(spec.instances, np.int64)
        if len(ids) > self.goal_ids.shape[1]:  # widen (new columns 0: no instance) rather than drop
            wider = torch.zeros(self.num_envs, len(ids), dtype=torch.long, device=self.device)
            wider[:, : self.goal_ids.shape[1]] = self.goal_ids
            self.goal_ids = wider
        self.goal_ids[i] = 0
        self.goal_ids[i, : len(ids)] = t(ids, torch.long)
        self.to_person[i] = bool(spec.to_person)
        for k, ch in enumerate(self.channel_names):
            name = spec.classes.get(ch)
            self.channel_class[i, k] = self._class_ids.get(name, -1) if name else -1
        if self.skill.embeddings:
            from vilabot_warp.planner.text_embedding import category_embedding
            vec = np.concatenate([category_embedding(n) for n in spec.embed_names])
            self.goal_embedding[i] = t(vec)
        if spec.held:
            self.attach(self._onehot(i), torch.full((self.num_envs,), spec.held, dtype=torch.long, device=dev))
        # Geodesic shaping map.
        if len(spec.geo_goals):
            g = scene.geodesic(spec.geo_goals, f"{self.skill.name}:{spec.geo_key}")
            self.geo[i] = float("inf")
            self.geo[i, : g.shape[0], : g.shape[1]] = t(g)
        else:
            self.geo[i] = float("inf")
        row, col, inside = self.grids.cell_of(s.scene[i: i + 1], s.base_xy[i: i + 1])
        d0 = self.geo[i, row[0], col[0]] if bool(inside[0]) else torch.tensor(float("inf"))
        s.geo_prev[i] = d0
        self.state.geo_start[i] = d0

    def _onehot(self, i: int) -> torch.Tensor:
        m = torch.zeros(self.num_envs, dtype=torch.bool, device=self.device)
        m[i] = True
        return m

    # ---- humans ----------------------------------------------------------------------------------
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
            rng = rng_for(self.seed, scene.scene.name, self.skill.name, int(self.state.episode[i]), "walk",
                          int(self.state.step[i]))
            path = plan_walk(scene, person, rng, self.cfg.human_speed_m_per_step)
            self._set_walk(i, path, int(self.state.step[i]))
            started[k] = path is not None and len(path) > 1
        return started

    def _grow_viewpoint_tables(self, width: int) -> None:
        """Widen ``vp_xy``, ``vp_face`` and ``vp_valid`` to ``width`` columns (new ones invalid)."""
        n, old = self.num_envs, self.vp_xy.shape[1]
        dev = self.device
        xy = torch.zeros(n, width, 2, device=dev)
        face = torch.zeros(n, width, 2, device=dev)
        valid = torch.zeros(n, width, dtype=torch.bool, device=dev)
        xy[:, :old], face[:, :old], valid[:, :old] = self.vp_xy, self.vp_face, self.vp_valid
        self.vp_xy, self.vp_face, self.vp_valid = xy, face, valid

    def _set_walk(self, i: int, path, t0: int) -> None:
        """Env ``i``'s person follows ``path`` (L, 3) rows (x, y, yaw), one per step from step ``t0``."""
        if path is None or len(path) < 2:
            self.walk_len[i] = 0
            return
        path = torch.as_tensor(np.asarray(path), dtype=torch.float32, device=self.device)
        if path.shape[0] > self.walk.shape[1]:
            grown = torch.zeros(self.num_envs, path.shape[0], 3, device=self.device)
            grown[:, : self.walk.shape[1]] = self.walk
            grown[:, self.walk.shape[1]:] = self.walk[:, -1:]
            self.walk = grown
        self.walk[i, : path.shape[0]] = path
        self.walk[i, path.shape[0]:] = path[-1]
        self.walk_len[i] = path.shape[0]
        self.walk_t0[i] = t0

    def _update_humans(self) -> None:
        s = self.state
        walking = self.walk_len > 1
        if not walking.any():
            return
        k = torch.minimum((s.step - self.walk_t0).clamp_min(0), (self.walk_len - 1).clamp_min(0))
        row = self.walk[self._ran, k]
        s.human_xy[:] = torch.where(walking[:, None], row[:, :2], s.human_xy)
        s.human_dyaw[:] = torch.where(walking, wrap_angle(row[:, 2] - s.human_yaw), s.human_dyaw)

    # ---- sensing ---------------------------------------------------------------------------------
    def camera_yaw(self) -> torch.Tensor:
        return wrap_angle(self.state.base_yaw + self.state.head_pan)

    def _render(self) -> None:
        s = self.state
        eye = arm.camera_eye_w(s.base_xy)
        poses = CameraPoses(eye_w=eye.cpu().numpy().astype(np.float32),
                            yaw=self.camera_yaw().cpu().numpy().astype(np.float32),
                            pitch=s.head_tilt.cpu().numpy().astype(np.float32),
                            scene_index=s.scene.cpu().numpy().astype(np.int32))
        ids = torch.zeros(self.num_envs, 2, dtype=torch.long, device=self.device)
        motion = torch.zeros(self.num_envs, 2, 4, device=self.device)
        ids[:, 0] = s.moved_object
        motion[:, 0] = s.object_motion
        walking = self.walk_len > 1
        ids[:, 1] = torch.where(walking, s.human_id, torch.zeros_like(s.human_id))
        motion[:, 1, :2] = s.human_xy - s.human_home_xy
        motion[:, 1, 3] = s.human_dyaw
        dyn = DynamicInstances(instance_id=ids.cpu().numpy().astype(np.int32),
                               motion=motion.cpu().numpy().astype(np.float32))
        predicted = self.cfg.segmentation == "predicted"
        self.images = self.world.caster.render(poses, dyn, rgb=predicted)
        self.depth = torch.from_numpy(self.images.depth).to(self.device)
        if predicted:
            cls = np.asarray(self.segmenter(self.images.rgb, self.images.depth))
            if cls.shape != self.images.depth.shape:
                raise UserError(f"segmenter returned shape {cls.shape}, expected {self.images.depth.shape}")
        else:
            cls = self.images.class_id
        # int32 as the caster returns them: no widening copy of every frame.
        self.class_image = torch.from_numpy(np.asarray(cls, np.int32)).to(self.device)
        self.instance_image = torch.from_numpy(np.asarray(self.images.instance_id, np.int32)).to(self.device)

    def _get_observations(self) -> TensorDict:
        s = self.state
        n = self.num_envs
        h, w = self.depth.shape[1:]
        image = torch.empty(n, 1 + len(self.channel_names), h, w, device=self.device)
        image[:, 0] = self.depth
        for k in range(len(self.channel_names)):
            image[:, 1 + k] = self.class_image == self.channel_class[:, k, None, None]
        if self._person_channel is not None and self.cfg.segmentation == "gt":
            # "The person" is the episode's person (the one who asks), not anyone in view: a home
            # has up to three people and nothing else in the observation says which one to find.
            k = self._person_channel
            image[:, 1 + k] *= self.instance_image == s.human_id[:, None, None]
        d = s.base_xy - s.start_xy
        c, sn = torch.cos(s.start_yaw), torch.sin(s.start_yaw)
        dyaw = wrap_angle(s.base_yaw - s.start_yaw)
        proprio = torch.stack([c * d[:, 0] + sn * d[:, 1], -sn * d[:, 0] + c * d[:, 1],
                               torch.sin(dyaw), torch.cos(dyaw), s.head_pan, s.head_tilt, s.lift,
                               s.extension, s.gripper_closed.float(), (s.held > 0).float()], dim=-1)
        groups = {"image": image, "proprio": proprio}
        if self.skill.embeddings:
            groups["goal"] = self.goal_embedding.clone()
        return TensorDict(groups, batch_size=[n], device=self.device)

    # ---- tables ----------------------------------------------------------------------------------
    def _build_tables(self) -> None:
        dev = self.device
        shapes = np.array([sc.free.shape for sc in self.scenes])
        h, w = shapes.max(axis=0)
        cells = {sc.cell_m for sc in self.scenes}
        if len(cells) != 1:
            raise UserError(f"homes of one batch need one free-space cell size, got {sorted(cells)}")
        free = np.zeros((len(self.scenes), h, w), bool)
        for k, sc in enumerate(self.scenes):
            free[k, : sc.free.shape[0], : sc.free.shape[1]] = sc.free
        origin = np.stack([sc.origin for sc in self.scenes]).astype(np.float32)
        self.grids = GridBatch(free=torch.from_numpy(free).to(dev), origin_w=torch.from_numpy(origin).to(dev),
                               cell_m=cells.pop())
        m = max(len(sc.center) for sc in self.scenes)
        center = np.zeros((len(self.scenes), m, 3), np.float32)
        aabb = np.zeros((len(self.scenes), m, 2, 3), np.float32)
        aabb[:, :, 0] = np.inf  # padding boxes contain nothing
        aabb[:, :, 1] = -np.inf
        blocking = np.zeros((len(self.scenes), m), bool)
        for k, sc in enumerate(self.scenes):
            n = len(sc.center)
            center[k, :n], aabb[k, :n], blocking[k, :n] = sc.center, sc.aabb, sc.arm_blocking
        self.inst_center = torch.from_numpy(center).to(dev)
        self.inst_aabb = torch.from_numpy(aabb).to(dev)
        self.arm_blocking = torch.from_numpy(blocking).to(dev)
        k = max(1, max(len(sc.arm_boxes) for sc in self.scenes))
        arm_boxes = np.zeros((len(self.scenes), k, 2, 3), np.float32)
        arm_boxes[:, :, 0], arm_boxes[:, :, 1] = np.inf, -np.inf  # padding contains nothing
        for j, sc in enumerate(self.scenes):
            arm_boxes[j, : len(sc.arm_boxes)] = sc.arm_boxes
        self.arm_boxes = torch.from_numpy(arm_boxes).to(dev)
        names = tuple(getattr(self.world.caster, "class_names", CLASS_NAMES))
        self._class_ids = {name: k for k, name in enumerate(names)}
        assert set(self.skill.channels) <= set(CHANNELS)
