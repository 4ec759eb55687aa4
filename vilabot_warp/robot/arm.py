"""The Stretch-like head camera, lift, telescoping arm and gripper: limits and kinematics.

Joint conventions (all batched torch tensors, leading dim ``num_envs``):

- head pan, rad, about +Z relative to the base heading, CCW positive, in [HEAD_PAN_MIN, HEAD_PAN_MAX].
  The camera's world yaw is ``base_yaw + pan``.
- head tilt, rad, positive looking up, in [HEAD_TILT_MIN, HEAD_TILT_MAX]; the camera's pitch.
- lift, m: height of the gripper point above the floor, in [LIFT_MIN_M, LIFT_MAX_M].
- arm extension, m: telescope length, in [0, ARM_EXTENSION_MAX_M].
- gripper: 0 open, 1 closed.

Simplification (documented, as HomeRobot's skills do it for you): Stretch's arm telescopes out
of the mast sideways and HomeRobot turns the base 90 degrees before manipulating. Here the arm
points along the base heading, so a robot that faces an object can reach it without that turn.
The gripper point in the base frame is
``(ARM_ROOT_FORWARD_M + extension + GRIPPER_LENGTH_M, 0, lift)``; reach from the base centre is
therefore 0.28 .. 0.80 m. Collisions of the arm are checked at the gripper point only, and only
while the arm is extended (extension > 0): retracted, it counts as tucked over the base.

The head camera's optical centre sits over the base centre at CAMERA_HEIGHT_M (1.31 m).
"""

from __future__ import annotations

import numpy as np
import torch

from vilabot_warp.conventions import CAMERA_HEIGHT_M

HEAD_PAN_MIN = float(np.deg2rad(-90.0))
HEAD_PAN_MAX = float(np.deg2rad(90.0))
HEAD_TILT_MIN = float(np.deg2rad(-90.0))
HEAD_TILT_MAX = float(np.deg2rad(30.0))
LIFT_MIN_M = 0.2
LIFT_MAX_M = 1.1
ARM_EXTENSION_MAX_M = 0.52
ARM_ROOT_FORWARD_M = 0.13
GRIPPER_LENGTH_M = 0.15
#: Farthest the gripper point gets from the base centre, horizontally, m.
ARM_REACH_M = ARM_ROOT_FORWARD_M + ARM_EXTENSION_MAX_M + GRIPPER_LENGTH_M

#: Manipulation action step sizes.
TILT_STEP_RAD = float(np.deg2rad(10.0))
PAN_STEP_RAD = float(np.deg2rad(10.0))
LIFT_STEP_M = 0.1
EXTEND_STEP_M = 0.1

#: Stowed joint values an episode starts from unless a skill says otherwise.
STOW_TILT_RAD = float(np.deg2rad(-30.0))
STOW_LIFT_M = 0.6


def clamp_joints(pan, tilt, lift, extension):
    """The four joints clamped to their limits (tensors of any equal shape)."""
    return (pan.clamp(HEAD_PAN_MIN, HEAD_PAN_MAX), tilt.clamp(HEAD_TILT_MIN, HEAD_TILT_MAX),
            lift.clamp(LIFT_MIN_M, LIFT_MAX_M), extension.clamp(0.0, ARM_EXTENSION_MAX_M))


def gripper_point_w(base_xy: torch.Tensor, base_yaw: torch.Tensor, lift: torch.Tensor,
                    extension: torch.Tensor) -> torch.Tensor:
    """(N, 3) world position of the gripper point (forward kinematics), m."""
    reach = ARM_ROOT_FORWARD_M + extension + GRIPPER_LENGTH_M
    x = base_xy[:, 0] + reach * torch.cos(base_yaw)
    y = base_xy[:, 1] + reach * torch.sin(base_yaw)
    return torch.stack([x, y, lift], dim=-1)


def camera_eye_w(base_xy: torch.Tensor) -> torch.Tensor:
    """(N, 3) head camera optical centres, m."""
    z = torch.full_like(base_xy[:, :1], CAMERA_HEIGHT_M)
    return torch.cat([base_xy, z], dim=-1)


def camera_forward_w(yaw: torch.Tensor, pitch: torch.Tensor) -> torch.Tensor:
    """(N, 3) unit optical axes: (cos yaw cos pitch, sin yaw cos pitch, sin pitch)."""
    return torch.stack([torch.cos(yaw) * torch.cos(pitch), torch.sin(yaw) * torch.cos(pitch),
                        torch.sin(pitch)], dim=-1)
