"""EnvState: everything that changes during an episode, as torch tensors (leading dim num_envs)."""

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
        step: (N,) long steps since reset.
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
    step: torch.Tensor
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
            step=torch.zeros(n, **i), collisions=torch.zeros(n, **i),
            done=torch.zeros(n, **b), success=torch.zeros(n, **b), geo_prev=torch.zeros(n, **f),
            geo_start=torch.zeros(n, **f), path_length=torch.zeros(n, **f),
        )

    def clone(self) -> EnvState:
        return EnvState(**{f.name: getattr(self, f.name).clone() for f in fields(self)})
