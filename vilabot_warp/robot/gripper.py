"""The gripper's mechanics: arm collisions, grasp, carrying and release (batched torch).

What the env does with a skill's outcome lives here, not in the skills: a skill's success test
only reports which object to grasp or where a released one lands, and these functions move the
state. They read and write the env's ``EnvState`` fields named in each docstring (duck-typed: the
robot layer does not import the env).

Carrying: a held object's axis-aligned box centre sits on the gripper point and it turns with
the base; ``object_motion`` (dx, dy, dz, dyaw) from its stage pose is what the ray caster applies.
"""

from __future__ import annotations

import torch

from vilabot_warp.conventions import wrap_angle
from vilabot_warp.robot.arm import gripper_point_w

#: A released object that a person takes is moved this far down (out of every view), m.
TAKEN_AWAY_DZ_M = -100.0


def gripper_blocked(arm_boxes: torch.Tensor, scene: torch.Tensor, base_xy: torch.Tensor,
                    base_yaw: torch.Tensor, lift: torch.Tensor, extension: torch.Tensor) -> torch.Tensor:
    """(N,) bool: at this pose and these joints the gripper point would be inside a box.

    ``arm_boxes`` (S, K, 2, 3) holds per home the furniture boxes and the people's body-part boxes
    (min, max corners, m); ``scene`` (N,) picks each env's home. A retracted arm (extension 0) is
    tucked over the base and never collides.
    """
    g = gripper_point_w(base_xy, base_yaw, lift, extension)
    box = arm_boxes[scene]  # (N, K, 2, 3)
    inside = ((g[:, None, :] >= box[:, :, 0]) & (g[:, None, :] <= box[:, :, 1])).all(dim=-1)
    return inside.any(dim=1) & (extension > 1e-6)


def carry(state, inst_center: torch.Tensor) -> None:
    """Move each held object with the gripper: writes ``state.object_motion`` and ``moved_object``.

    ``inst_center`` (S, M, 3): instance box centres per home, m.
    """
    s = state
    holding = s.held > 0
    if not holding.any():
        return
    g = gripper_point_w(s.base_xy, s.base_yaw, s.lift, s.extension)
    c = inst_center[s.scene, s.held]
    motion = torch.cat([g - c, wrap_angle(s.base_yaw - s.held_yaw0)[:, None]], dim=-1)
    s.object_motion[:] = torch.where(holding[:, None], motion, s.object_motion)
    s.moved_object[:] = torch.where(holding, s.held, s.moved_object)


def attach(state, inst_center: torch.Tensor, mask: torch.Tensor, instance: torch.Tensor) -> None:
    """Grasp: envs in ``mask`` (N,) now hold ``instance`` (N,); the gripper closes."""
    s = state
    s.held[:] = torch.where(mask, instance, s.held)
    s.gripper_closed |= mask
    s.held_yaw0[:] = torch.where(mask, s.base_yaw, s.held_yaw0)
    carry(state, inst_center)


def release(state, inst_center: torch.Tensor, inst_aabb: torch.Tensor, mask: torch.Tensor,
            onto_z: torch.Tensor | None = None) -> None:
    """Open the gripper in ``mask`` (N,); the held object rests with its bottom at ``onto_z`` (N,)
    m under the gripper, or is taken away (out of view) where ``onto_z`` is NaN or None.

    ``inst_aabb`` (S, M, 2, 3): instance boxes per home (min, max corners), m.
    """
    s = state
    holding = mask & (s.held > 0)
    if holding.any():
        half = 0.5 * (inst_aabb[s.scene, s.held, 1, 2] - inst_aabb[s.scene, s.held, 0, 2])
        z = onto_z if onto_z is not None else torch.full_like(half, float("nan"))
        target_dz = torch.where(torch.isnan(z), torch.full_like(z, TAKEN_AWAY_DZ_M),
                                z + half - inst_center[s.scene, s.held, 2])
        placed = s.object_motion.clone()
        placed[:, 2] = target_dz
        s.object_motion[:] = torch.where(holding[:, None], placed, s.object_motion)
        s.held[:] = torch.where(holding, torch.zeros_like(s.held), s.held)
    s.gripper_closed &= ~mask
