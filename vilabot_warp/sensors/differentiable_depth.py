"""Differentiable depth: the gradient of a depth-image loss with respect to the camera pose.

The pose is ``(x, y, z, yaw, pitch)`` (m, m, m, rad, rad; the camera model of ``camera.py``) in a
``wp.array`` with ``requires_grad``. Rendering is split in two kernels:

1. ``hit_face_kernel`` (not differentiated): ``wp.mesh_query_ray`` finds the triangle each pixel
   sees. Which triangle is seen is piecewise constant in the pose.
2. ``depth_kernel`` (recorded on a ``wp.Tape``): the z-depth of that triangle's plane along the
   pixel's ray, in plain differentiable arithmetic: ``t = n.(v0 - o) / n.d``, ``depth = t cos``.

So ``tape.backward`` gives the exact gradient of the depth image within the current visibility
(silhouette pixels that would switch triangles are not differentiated through; they drop out of
the robust loss below). ``recover_pose`` uses it: gradient descent (Adam) on the depth residual
against a target depth image, re-finding the visible triangles at every step.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import warp as wp

from vilabot_warp.errors import UserError
from vilabot_warp.scene.geometry import SceneGeometry
from vilabot_warp.sensors.camera import pixel_rays_c, validate_intrinsics
from vilabot_warp.sensors.types import CameraIntrinsics
from vilabot_warp.sensors.warp_backend import init_warp


@wp.func
def ray_dir(pose: wp.array(dtype=wp.float32), dc: wp.vec3):
    cy = wp.cos(pose[3])
    sy = wp.sin(pose[3])
    cp = wp.cos(pose[4])
    sp = wp.sin(pose[4])
    fwd = wp.vec3(cy * cp, sy * cp, sp)
    left = wp.vec3(-sy, cy, 0.0)
    up = wp.vec3(-cy * sp, -sy * sp, cp)
    return dc[0] * fwd + dc[1] * left + dc[2] * up


@wp.kernel
def hit_face_kernel(mesh: wp.uint64, pose: wp.array(dtype=wp.float32), rays_c: wp.array2d(dtype=wp.vec3),
                    max_range: float, face: wp.array2d(dtype=wp.int32)):
    r, c = wp.tid()
    dc = rays_c[r, c]
    d = ray_dir(pose, dc)
    o = wp.vec3(pose[0], pose[1], pose[2])
    q = wp.mesh_query_ray(mesh, o, d, max_range / dc[0])
    if q.result:
        face[r, c] = q.face
    else:
        face[r, c] = -1


@wp.kernel
def depth_kernel(points: wp.array(dtype=wp.vec3), indices: wp.array(dtype=wp.int32),
                 pose: wp.array(dtype=wp.float32), rays_c: wp.array2d(dtype=wp.vec3),
                 face: wp.array2d(dtype=wp.int32), depth: wp.array2d(dtype=wp.float32)):
    r, c = wp.tid()
    f = face[r, c]
    if f >= 0:
        dc = rays_c[r, c]
        d = ray_dir(pose, dc)
        o = wp.vec3(pose[0], pose[1], pose[2])
        v0 = points[indices[3 * f]]
        n = wp.cross(points[indices[3 * f + 1]] - v0, points[indices[3 * f + 2]] - v0)
        t = wp.dot(n, v0 - o) / wp.dot(n, d)
        depth[r, c] = t * dc[0]
    else:
        depth[r, c] = 0.0


@wp.kernel
def residual_loss_kernel(depth: wp.array2d(dtype=wp.float32), target: wp.array2d(dtype=wp.float32),
                         face: wp.array2d(dtype=wp.int32), max_residual: float, scale: float,
                         loss: wp.array(dtype=wp.float32)):
    """loss += scale * sum of squared residuals, over pixels where both images have a return and
    the residual is under max_residual (a silhouette mismatch is an outlier, not a signal)."""
    r, c = wp.tid()
    if face[r, c] >= 0 and target[r, c] > 0.0:
        e = depth[r, c] - target[r, c]
        if wp.abs(e) < max_residual:
            wp.atomic_add(loss, 0, scale * e * e)


def _pose_array(pose, device: str) -> wp.array:
    pose = np.asarray(pose, np.float32).reshape(-1)
    if pose.shape != (5,) or not np.isfinite(pose).all():
        raise UserError(f"a pose is 5 finite numbers (x, y, z, yaw, pitch), got {pose}")
    return wp.array(pose, dtype=wp.float32, device=device, requires_grad=True)


class DepthRenderer:
    """One home's mesh and one camera model, for differentiable depth."""

    def __init__(self, scene: SceneGeometry, intrinsics: CameraIntrinsics, device: str = "cpu"):
        validate_intrinsics(intrinsics)
        if scene.num_triangles == 0:
            raise UserError(f"scene {scene.name!r} has no triangles")
        init_warp()
        self.device = device
        self.intrinsics = intrinsics
        self.points = wp.array(scene.vertices_w.astype(np.float32), dtype=wp.vec3, device=device)
        self.indices = wp.array(scene.triangles.reshape(-1).astype(np.int32), dtype=wp.int32, device=device)
        self.mesh = wp.Mesh(points=self.points, indices=self.indices)
        self.rays_c = wp.array(pixel_rays_c(intrinsics), dtype=wp.vec3, device=device)
        self.shape = (intrinsics.height, intrinsics.width)

    def faces(self, pose: wp.array) -> wp.array:
        """(H, W) int32 triangle seen by each pixel (-1 = none), not differentiated."""
        face = wp.zeros(self.shape, dtype=wp.int32, device=self.device)
        wp.launch(hit_face_kernel, dim=self.shape, inputs=[self.mesh.id, pose, self.rays_c,
                                                           float(self.intrinsics.max_range_m)],
                  outputs=[face], device=self.device)
        return face

    def depth(self, pose: wp.array, face: wp.array) -> wp.array:
        """(H, W) float32 z-depth of the given faces; differentiable in ``pose`` on a tape."""
        depth = wp.zeros(self.shape, dtype=wp.float32, device=self.device, requires_grad=True)
        wp.launch(depth_kernel, dim=self.shape, inputs=[self.points, self.indices, pose, self.rays_c, face],
                  outputs=[depth], device=self.device)
        return depth

    def render(self, pose) -> np.ndarray:
        """(H, W) float32 depth image at a numpy pose (x, y, z, yaw, pitch)."""
        p = _pose_array(pose, self.device)
        return self.depth(p, self.faces(p)).numpy()

    def loss_and_grad(self, pose, target: np.ndarray, max_residual: float = np.inf,
                      face: wp.array | None = None) -> tuple[float, np.ndarray]:
        """Mean squared depth residual against ``target`` (H, W) and its gradient wrt the pose (5,).

        ``face`` fixes the visible triangles (default: those seen from ``pose``).
        """
        target = np.asarray(target, np.float32)
        if target.shape != self.shape:
            raise UserError(f"target depth must be {self.shape}, got {target.shape}")
        p = _pose_array(pose, self.device)
        if face is None:
            face = self.faces(p)
        target_wp = wp.array(target, dtype=wp.float32, device=self.device)
        loss = wp.zeros(1, dtype=wp.float32, device=self.device, requires_grad=True)
        tape = wp.Tape()
        with tape:
            depth = self.depth(p, face)
            wp.launch(residual_loss_kernel, dim=self.shape,
                      inputs=[depth, target_wp, face, float(min(max_residual, 1e30)), 1.0 / target.size],
                      outputs=[loss], device=self.device)
        tape.backward(loss)
        grad = p.grad.numpy().astype(np.float64).copy()
        value = float(loss.numpy()[0])
        tape.zero()
        return value, grad


@dataclass(frozen=True)
class PoseFit:
    """What ``recover_pose`` found.

    Attributes:
        pose: (5,) float64 (x, y, z, yaw, pitch), m and rad.
        loss_history: (iterations,) float64 mean squared residual per step, m^2.
    """

    pose: np.ndarray
    loss_history: np.ndarray


def recover_pose(scene: SceneGeometry, intrinsics: CameraIntrinsics, target_depth: np.ndarray, initial_pose,
                 iterations: int = 300, learning_rate: float = 0.01, max_residual: float = 0.25,
                 device: str = "cpu") -> PoseFit:
    """Find the pose whose depth image matches ``target_depth`` by Adam on the depth residual.

    Starts from ``initial_pose`` (x, y, z, yaw, pitch); each step re-finds the visible triangles,
    then follows the tape's gradient. Residuals above ``max_residual`` m (silhouettes that do not
    line up yet) are left out of the loss.
    """
    renderer = DepthRenderer(scene, intrinsics, device)
    pose = np.asarray(initial_pose, np.float64).copy()
    m = np.zeros(5)
    v = np.zeros(5)
    b1, b2, eps = 0.9, 0.999, 1e-8
    history = []
    for step in range(1, iterations + 1):
        loss, grad = renderer.loss_and_grad(pose, target_depth, max_residual)
        history.append(loss)
        m = b1 * m + (1 - b1) * grad
        v = b2 * v + (1 - b2) * grad * grad
        lr = learning_rate * (0.1 ** (step / iterations))  # decay tenfold over the run
        pose -= lr * (m / (1 - b1 ** step)) / (np.sqrt(v / (1 - b2 ** step)) + eps)
    return PoseFit(pose=pose, loss_history=np.asarray(history))
