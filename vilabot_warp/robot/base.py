"""The Stretch-like mobile base: a round footprint driven by the paper's discrete actions.

Kinematic, batched over envs (torch, leading dim ``num_envs``). No physics engine, but no passing
through walls or furniture: a move is cut into sub-steps no longer than half a free-space cell,
and each sub-step is checked against the free-space grid of the robot *centre* (the grid is
already eroded by the base radius, so a free centre cell means the whole disc is clear). A
blocked sub-step first tries to slide along the obstacle (the x-only, then the y-only part of the
sub-step); if both are blocked the base stops there. Either way the move counts one collision.

Turning in place never collides: the base is round and turns about its centre.
"""

from __future__ import annotations

from dataclasses import dataclass

import torch

from vilabot_warp.conventions import FORWARD_STEP_M, GRID_CELL_M, TURN_STEP_RAD, wrap_angle

#: Base radius, m (HomeRobot's Stretch footprint, rounded).
BASE_RADIUS_M = 0.17


@dataclass(frozen=True)
class GridBatch:
    """Free-space grids of several homes, padded to one shape (torch).

    Attributes:
        free: (S, H, W) bool, True where the robot centre may be; padding cells are False.
        origin_w: (S, 2) float32 world (x, y) of the corner of cell (row 0, col 0), m.
            Cell (r, c) spans x in [ox + c*cell, ox + (c+1)*cell), y in [oy + r*cell, ...).
        cell_m: cell size, m.
    """

    free: torch.Tensor
    origin_w: torch.Tensor
    cell_m: float = GRID_CELL_M

    def cell_of(self, scene: torch.Tensor, xy: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
        """(row, col, inside) of world points ``xy`` (..., 2) in homes ``scene`` (...)."""
        rel = (xy - self.origin_w[scene]) / self.cell_m
        col = torch.floor(rel[..., 0]).long()
        row = torch.floor(rel[..., 1]).long()
        _, h, w = self.free.shape
        inside = (row >= 0) & (row < h) & (col >= 0) & (col < w)
        return row.clamp(0, h - 1), col.clamp(0, w - 1), inside

    def is_free(self, scene: torch.Tensor, xy: torch.Tensor) -> torch.Tensor:
        """(...) bool: robot centre at ``xy`` is collision-free; outside the grid is not."""
        row, col, inside = self.cell_of(scene, xy)
        return self.free[scene, row, col] & inside


def heading(yaw: torch.Tensor) -> torch.Tensor:
    """(N, 2) unit forward vectors for yaws (N,) rad."""
    return torch.stack([torch.cos(yaw), torch.sin(yaw)], dim=-1)


def move_base(
    grids: GridBatch,
    scene: torch.Tensor,
    xy: torch.Tensor,
    delta_xy: torch.Tensor,
    blockers_xy: torch.Tensor | None = None,
    blocker_radius_m: float = 0.0,
) -> tuple[torch.Tensor, torch.Tensor]:
    """Move base centres ``xy`` (N, 2) by ``delta_xy`` (N, 2), m, without entering obstacles.

    Args:
        grids: the homes' free-space grids.
        scene: (N,) long, each env's home.
        xy, delta_xy: (N, 2) float32 start centres and requested displacement, m.
        blockers_xy: optional (N, K, 2) centres of moving discs (walking people) that also block,
            NaN rows are ignored.
        blocker_radius_m: their radius plus the base radius, m.

    Returns:
        new_xy: (N, 2) where each base ended; always a free cell if the start was.
        collided: (N,) bool, a sub-step was blocked (the base slid or stopped).
    """
    length = torch.linalg.norm(delta_xy, dim=-1)
    num_sub = max(1, int(torch.ceil(length.max() / (0.5 * grids.cell_m)).item())) if length.numel() else 1
    step = delta_xy / num_sub
    pos = xy.clone()
    collided = torch.zeros(xy.shape[0], dtype=torch.bool, device=xy.device)
    stopped = torch.zeros_like(collided)

    # The three candidates of a sub-step (the full step, and sliding along x or along y) are
    # tested in one call on (3, N) points: a third of the small torch ops of testing each.
    scene3 = scene.repeat(3)
    blockers3 = None
    if blockers_xy is not None and blockers_xy.shape[1] > 0:
        blockers3 = blockers_xy.repeat(3, 1, 1)

    def ok(p: torch.Tensor) -> torch.Tensor:
        good = grids.is_free(scene3, p)
        if blockers3 is not None:
            d = torch.linalg.norm(blockers3 - p[:, None, :], dim=-1)
            good &= ~torch.nan_to_num(d < blocker_radius_m, nan=False).any(dim=1)
        return good

    zero = torch.zeros_like(step[:, 0])
    step_x = torch.stack([step[:, 0], zero], dim=-1)
    step_y = torch.stack([zero, step[:, 1]], dim=-1)
    for _ in range(num_sub):
        full, slide_x, slide_y = pos + step, pos + step_x, pos + step_y
        ok_full, ok_x, ok_y = ok(torch.cat([full, slide_x, slide_y])).view(3, -1)
        nxt = torch.where(ok_full[:, None], full,
                          torch.where(ok_x[:, None], slide_x, torch.where(ok_y[:, None], slide_y, pos)))
        moving = ~stopped
        blocked = moving & ~ok_full
        collided |= blocked
        # A base that could neither move nor slide stops for the rest of this move.
        stopped |= moving & ~(ok_full | ok_x | ok_y)
        pos = torch.where(moving[:, None], nxt, pos)
    return pos, collided


def forward_delta(yaw: torch.Tensor, distance_m: float = FORWARD_STEP_M) -> torch.Tensor:
    """(N, 2) displacement of a move_forward of ``distance_m`` at yaws (N,)."""
    return heading(yaw) * distance_m


def turn(yaw: torch.Tensor, direction: torch.Tensor, step_rad: float = TURN_STEP_RAD) -> torch.Tensor:
    """Yaws after turning ``direction`` (N,) (+1 left / CCW, -1 right, 0 none) by ``step_rad``."""
    return wrap_angle(yaw + direction.to(yaw.dtype) * step_rad)
