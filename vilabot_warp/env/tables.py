"""WorldTables: what is fixed for a batch of homes (Warp/Newton's Model), as padded torch tables.

Built once per env from the homes' ``SceneIndex`` lookups; never written after. Home ``k`` of the
batch is row ``k`` of every table; env ``i`` reads row ``state.scene[i]``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import torch

from vilabot_warp.env.scene_index import SceneIndex
from vilabot_warp.errors import UserError
from vilabot_warp.robot.base import GridBatch
from vilabot_warp.scene.catalog import RECEPTACLE_BY_NAME


@dataclass(frozen=True)
class WorldTables:
    """Attributes:
        grids: the homes' free-space grids for the robot centre, padded to one (S, H, W) batch.
        inst_center: (S, M, 3) float32 instance box centres, m (padding rows 0).
        inst_aabb: (S, M, 2, 3) float32 instance boxes (min, max corners), m (padding boxes are
            empty: min +inf, max -inf).
        arm_blocking: (S, M) bool instances an arm motion may not push the gripper into.
        arm_boxes: (S, K, 2, 3) float32 the boxes the gripper point may not enter: furniture by
            its box, people by their body parts' boxes (padding empty).
        class_ids: class name -> class id in the caster's images.
        receptacle_class: (K,) bool, class id k is a receptacle class (what a channel of
            ``ANY_RECEPTACLE_CLASS`` marks).
    """

    grids: GridBatch
    inst_center: torch.Tensor
    inst_aabb: torch.Tensor
    arm_blocking: torch.Tensor
    arm_boxes: torch.Tensor
    class_ids: dict
    receptacle_class: torch.Tensor


def _empty_boxes(*shape: int) -> np.ndarray:
    boxes = np.zeros((*shape, 2, 3), np.float32)
    boxes[..., 0, :], boxes[..., 1, :] = np.inf, -np.inf  # contain nothing
    return boxes


def build_world_tables(scenes: tuple[SceneIndex, ...], class_names: tuple[str, ...], device: str) -> WorldTables:
    """Pad the homes' tables to common shapes; every home of a batch needs one grid cell size."""
    shapes = np.array([sc.free.shape for sc in scenes])
    h, w = shapes.max(axis=0)
    cells = {sc.cell_m for sc in scenes}
    if len(cells) != 1:
        raise UserError(f"homes of one batch need one free-space cell size, got {sorted(cells)}")
    free = np.zeros((len(scenes), h, w), bool)
    for k, sc in enumerate(scenes):
        free[k, : sc.free.shape[0], : sc.free.shape[1]] = sc.free
    origin = np.stack([sc.origin for sc in scenes]).astype(np.float32)
    grids = GridBatch(free=torch.from_numpy(free).to(device), origin_w=torch.from_numpy(origin).to(device),
                      cell_m=cells.pop())
    m = max(len(sc.center) for sc in scenes)
    center = np.zeros((len(scenes), m, 3), np.float32)
    aabb = _empty_boxes(len(scenes), m)
    blocking = np.zeros((len(scenes), m), bool)
    for k, sc in enumerate(scenes):
        n = len(sc.center)
        center[k, :n], aabb[k, :n], blocking[k, :n] = sc.center, sc.aabb, sc.arm_blocking
    arm_boxes = _empty_boxes(len(scenes), max(1, max(len(sc.arm_boxes) for sc in scenes)))
    for k, sc in enumerate(scenes):
        arm_boxes[k, : len(sc.arm_boxes)] = sc.arm_boxes
    t = lambda a: torch.from_numpy(a).to(device)
    receptacle = np.array([name in RECEPTACLE_BY_NAME for name in class_names], bool)
    return WorldTables(grids=grids, inst_center=t(center), inst_aabb=t(aabb), arm_blocking=t(blocking),
                       arm_boxes=t(arm_boxes), class_ids={name: k for k, name in enumerate(class_names)},
                       receptacle_class=t(receptacle))
