"""What changes per episode, as torch tensors with leading dim num_envs (Warp/Newton's State).

``EnvState`` is the robot and the people: pose, joints, what is held, step counters. It is what a
composed episode carries from one skill to the next. ``EpisodeState`` is the current skill's goal
and success tables (viewpoints, goal instances, channels, embedding, geodesic map, the person's
walk), rewritten when an episode or a stage starts. What is fixed for the homes is
``vilabot_warp.env.tables.WorldTables``.
"""

from __future__ import annotations

from dataclasses import dataclass, fields

import torch


@dataclass
class EnvState:
    """The batch's mutable state. Tensors are updated in place by the env; never reallocated.

    Attributes:
        scene: (N,) long, index of each env's home in the env's scene list.
        episode: (N,) long, episode counter of each env (seeds its next reset).
        base_xy: (N, 2) float32 base centre, world, m.
        base_yaw: (N,) float32 base heading, rad.
        start_xy, start_yaw: the base pose at reset (the pose observation is relative to it).
        head_pan, head_tilt: (N,) float32 rad (see ``vilabot_warp.robot.arm``).
        lift, extension: (N,) float32 m.
        gripper_closed: (N,) bool.
        held: (N,) long instance id of the held object, 0 = none.
        held_yaw0: (N,) float32 base yaw when the object was grasped (it turns with the base).
        object_motion: (N, 4) float32 (dx, dy, dz, dyaw) of the env's moved object (held or
            placed) from where the stage put it; ``moved_object`` its instance id (0 = none).
        moved_object: (N,) long.
        human_id: (N,) long instance id of the episode's person (0 = none).
        human_xy: (N, 2) float32 where that person is now, m; ``human_home_xy`` where the stage put them.
        human_home_xy: (N, 2) float32.
        human_yaw: (N,) float32 the person's facing at their own spot (its anchor's yaw), rad; while they
            walk, ``human_dyaw`` is their rotation from it.
        human_dyaw: (N,) float32.
        skill: (N,) long index of each env's current skill in the env's ``tasks``.
        step: (N,) long steps since the current skill started (its episode, or its stage).
        clock: (N,) long steps since the episode started (a composed episode's stages share it;
            the person's walk is timed by it).
        collisions: (N,) long blocked moves since reset.
        done: (N,) bool the episode ended on the last step (terminated or timed out).
        success: (N,) bool the skill's success test passed on the last step.
        geo_prev: (N,) float32 geodesic distance to the goal before the last step, m.
        geo_start: (N,) float32 geodesic distance from the start to the goal, m (inf: no goal map).
        path_length: (N,) float32 distance the base travelled since reset, m.
    """

    scene: torch.Tensor
    episode: torch.Tensor
    base_xy: torch.Tensor
    base_yaw: torch.Tensor
    start_xy: torch.Tensor
    start_yaw: torch.Tensor
    head_pan: torch.Tensor
    head_tilt: torch.Tensor
    lift: torch.Tensor
    extension: torch.Tensor
    gripper_closed: torch.Tensor
    held: torch.Tensor
    held_yaw0: torch.Tensor
    object_motion: torch.Tensor
    moved_object: torch.Tensor
    human_id: torch.Tensor
    human_xy: torch.Tensor
    human_home_xy: torch.Tensor
    human_yaw: torch.Tensor
    human_dyaw: torch.Tensor
    skill: torch.Tensor
    step: torch.Tensor
    clock: torch.Tensor
    collisions: torch.Tensor
    done: torch.Tensor
    success: torch.Tensor
    geo_prev: torch.Tensor
    geo_start: torch.Tensor
    path_length: torch.Tensor

    @staticmethod
    def zeros(num_envs: int, device: str = "cpu") -> EnvState:
        n = num_envs
        f = {"dtype": torch.float32, "device": device}
        i = {"dtype": torch.long, "device": device}
        b = {"dtype": torch.bool, "device": device}
        return EnvState(
            scene=torch.zeros(n, **i), episode=torch.zeros(n, **i),
            base_xy=torch.zeros(n, 2, **f), base_yaw=torch.zeros(n, **f),
            start_xy=torch.zeros(n, 2, **f), start_yaw=torch.zeros(n, **f),
            head_pan=torch.zeros(n, **f), head_tilt=torch.zeros(n, **f),
            lift=torch.zeros(n, **f), extension=torch.zeros(n, **f),
            gripper_closed=torch.zeros(n, **b), held=torch.zeros(n, **i), held_yaw0=torch.zeros(n, **f),
            object_motion=torch.zeros(n, 4, **f), moved_object=torch.zeros(n, **i),
            human_id=torch.zeros(n, **i), human_xy=torch.zeros(n, 2, **f),
            human_home_xy=torch.zeros(n, 2, **f), human_yaw=torch.zeros(n, **f),
            human_dyaw=torch.zeros(n, **f),
            skill=torch.zeros(n, **i), step=torch.zeros(n, **i), clock=torch.zeros(n, **i), collisions=torch.zeros(n, **i),
            done=torch.zeros(n, **b), success=torch.zeros(n, **b), geo_prev=torch.zeros(n, **f),
            geo_start=torch.zeros(n, **f), path_length=torch.zeros(n, **f),
        )

    def clone(self) -> EnvState:
        return EnvState(**{f.name: getattr(self, f.name).clone() for f in fields(self)})


@dataclass
class EpisodeState:
    """The current skill's goal and success tables per env. Rows are rewritten at a reset or a
    stage start; the tables widen (never truncate) when an episode brings more rows.

    Attributes:
        vp_xy: (N, K, 2) float32 success viewpoints, world, m; ``vp_valid`` (N, K) bool marks
            the real ones.
        vp_face: (N, K, 2) float32 what must be faced from each viewpoint, m (NaN: nothing).
        vp_valid: (N, K) bool.
        goal_ids: (N, M) long instance ids the success test is about (0 = padding).
        to_person: (N,) bool PlaceObj hands over to the person.
        channel_class: (N, C) long class id each semantic channel marks (-1: none).
        goal_embedding: (N, E) float32 text embeddings of the goal categories (E = 384 k).
        geo: (N, H, W) float32 geodesic distance to the goal per grid cell, m (inf: none).
        walk: (N, L, 3) float32 the person's walk, rows (x, y, yaw) one per step of ``clock``
            from ``walk_t0``; ``walk_len`` (N,) long its length (0 or 1: not walking).
        walk_len: (N,) long.
        walk_t0: (N,) long.
    """

    vp_xy: torch.Tensor
    vp_face: torch.Tensor
    vp_valid: torch.Tensor
    goal_ids: torch.Tensor
    to_person: torch.Tensor
    channel_class: torch.Tensor
    goal_embedding: torch.Tensor
    geo: torch.Tensor
    walk: torch.Tensor
    walk_len: torch.Tensor
    walk_t0: torch.Tensor

    #: Initial widths (the tables grow when an episode has more: a category on several receptacles
    #: brings every one's viewpoints, up to 1024 each).
    MAX_VIEWPOINTS = 256
    MAX_INSTANCES = 16

    @staticmethod
    def zeros(num_envs: int, num_channels: int, embedding_dim: int, grid_hw: tuple[int, int],
              device: str = "cpu") -> EpisodeState:
        n, dev = num_envs, device
        return EpisodeState(
            vp_xy=torch.zeros(n, EpisodeState.MAX_VIEWPOINTS, 2, device=dev),
            vp_face=torch.zeros(n, EpisodeState.MAX_VIEWPOINTS, 2, device=dev),
            vp_valid=torch.zeros(n, EpisodeState.MAX_VIEWPOINTS, dtype=torch.bool, device=dev),
            goal_ids=torch.zeros(n, EpisodeState.MAX_INSTANCES, dtype=torch.long, device=dev),
            to_person=torch.zeros(n, dtype=torch.bool, device=dev),
            channel_class=torch.full((n, num_channels), -1, dtype=torch.long, device=dev),
            goal_embedding=torch.zeros(n, embedding_dim, device=dev),
            geo=torch.full((n, *grid_hw), float("inf"), device=dev),
            walk=torch.zeros(n, 1, 3, device=dev),
            walk_len=torch.zeros(n, dtype=torch.long, device=dev),
            walk_t0=torch.zeros(n, dtype=torch.long, device=dev),
        )

    def grow_viewpoints(self, width: int) -> None:
        """Widen the viewpoint tables to ``width`` columns (new ones invalid)."""
        n, old = self.vp_xy.shape[:2]
        xy = self.vp_xy.new_zeros(n, width, 2)
        face = self.vp_face.new_zeros(n, width, 2)
        valid = self.vp_valid.new_zeros(n, width)
        xy[:, :old], face[:, :old], valid[:, :old] = self.vp_xy, self.vp_face, self.vp_valid
        self.vp_xy, self.vp_face, self.vp_valid = xy, face, valid

    def grow_goal_ids(self, width: int) -> None:
        """Widen ``goal_ids`` to ``width`` columns (new columns 0: no instance) rather than drop."""
        wider = self.goal_ids.new_zeros(self.goal_ids.shape[0], width)
        wider[:, : self.goal_ids.shape[1]] = self.goal_ids
        self.goal_ids = wider

    def grow_walk(self, length: int) -> None:
        """Lengthen the walk table to ``length`` rows (each env's last row repeated)."""
        grown = self.walk.new_zeros(self.walk.shape[0], length, 3)
        grown[:, : self.walk.shape[1]] = self.walk
        grown[:, self.walk.shape[1]:] = self.walk[:, -1:]
        self.walk = grown

