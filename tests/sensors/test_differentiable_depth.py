"""Differentiable depth: tape gradient vs finite differences, and pose recovery."""

import numpy as np
import pytest
import warp as wp

from vilabot_warp.errors import UserError
from vilabot_warp.sensors.box_scene import Box, box_scene, furnished_room
from vilabot_warp.sensors.caster import RayCaster
from vilabot_warp.sensors.differentiable_depth import DepthRenderer, recover_pose
from vilabot_warp.sensors.types import CameraIntrinsics, CameraPoses

INTR = CameraIntrinsics(width=48, height=36, hfov_deg=70.0)
POSE = np.array([3.0, 2.2, 1.2, 0.6, -0.35])


@pytest.fixture(scope="module")
def room():
    return furnished_room(0)


def test_depth_matches_the_ray_caster(room):
    depth = DepthRenderer(room, INTR).render(POSE)
    poses = CameraPoses(eye_w=POSE[None, :3].astype(np.float32), yaw=POSE[None, 3].astype(np.float32),
                        pitch=POSE[None, 4].astype(np.float32), scene_index=np.zeros(1, np.int32))
    ref = RayCaster([room], INTR, backend="warp").render(poses).depth[0]
    np.testing.assert_allclose(depth, ref, atol=1e-4)


def test_gradient_matches_finite_differences(room):
    renderer = DepthRenderer(room, INTR)
    target = renderer.render(POSE + np.array([0.05, -0.04, 0.03, 0.02, 0.015]))
    # Hold the visible triangles fixed: the gradient is that of the smooth piece we are on.
    face = renderer.faces(wp.array(POSE.astype(np.float32), dtype=wp.float32))
    _, grad = renderer.loss_and_grad(POSE, target, face=face)
    fd = np.zeros(5)
    for k in range(5):
        h = np.zeros(5)
        h[k] = 1e-3
        lp, _ = renderer.loss_and_grad(POSE + h, target, face=face)
        lm, _ = renderer.loss_and_grad(POSE - h, target, face=face)
        fd[k] = (lp - lm) / 2e-3
    assert np.abs(grad).max() > 1e-3
    np.testing.assert_allclose(grad, fd, rtol=2e-2, atol=2e-3 * np.abs(fd).max())


def test_gradient_of_a_wall_is_analytic():
    """Facing a wall at x = 4 from x0: every z-depth is 4 - x0, so d/dx0 of mean (depth - t)^2 = -2 (4 - x0 - t)."""
    wall = box_scene([Box("wall", (4.0, -50, -50), (4.2, 50, 50))])
    renderer = DepthRenderer(wall, CameraIntrinsics(width=16, height=12))
    target = np.full((12, 16), 3.0, np.float32)
    loss, grad = renderer.loss_and_grad([0.5, 0.0, 1.0, 0.0, 0.0], target)
    assert loss == pytest.approx(0.25, rel=1e-4)
    assert grad[0] == pytest.approx(-2 * (3.5 - 3.0), rel=1e-3)
    assert abs(grad[1]) < 1e-4 and abs(grad[2]) < 1e-4


def test_recover_perturbed_pose(room):
    target = DepthRenderer(room, INTR).render(POSE)
    start = POSE + np.array([0.12, -0.10, 0.06, 0.07, -0.05])
    fit = recover_pose(room, INTR, target, start, iterations=250, learning_rate=0.01)
    assert fit.loss_history[-1] < 1e-2 * fit.loss_history[0]
    np.testing.assert_allclose(fit.pose[:3], POSE[:3], atol=0.02)
    np.testing.assert_allclose(fit.pose[3:], POSE[3:], atol=0.01)


def test_bad_pose_is_a_user_error(room):
    with pytest.raises(UserError, match="pose"):
        DepthRenderer(room, INTR).render([0, 0, np.nan, 0, 0])
