"""A compact U-Net: RGB + depth (+ the height above the floor it gives) -> per-pixel class logits.

The first convolution has stride 2 (``stem_stride``), so the network thinks at half resolution
(80x60 for the policy's 160x120) and the logits are upsampled bilinearly at the end: a pickable
object 1.5 m away still covers about 5x5 cells there, and a training step costs 0.4 of a
stride-1 one, inference 0.37 (README, "Perception", has the measurements that chose this).
"""

from __future__ import annotations

import math

import torch
from torch import nn
from torch.nn import functional as F

from vilabot_warp.conventions import CAMERA_HEIGHT_M, CAMERA_HFOV_DEG

#: Depth is divided by this before it enters the network (m).
DEPTH_SCALE_M = 5.0


def _block(cin: int, cout: int, stride: int = 1) -> nn.Sequential:
    return nn.Sequential(
        nn.Conv2d(cin, cout, 3, stride=stride, padding=1, bias=False), nn.BatchNorm2d(cout), nn.ReLU(inplace=True),
        nn.Conv2d(cout, cout, 3, padding=1, bias=False), nn.BatchNorm2d(cout), nn.ReLU(inplace=True))


class CompactUNet(nn.Module):
    """(N, C, H, W) float (``to_input``) -> (N, num_classes, H, W) logits.

    Args:
        num_classes: output classes (the caster's class vocabulary).
        width: channels of the first level; levels double it (w, 2w, 4w, 4w).
        in_channels: 5 (RGB, depth, height above the floor) or 3 (RGB only).
        stem_stride: the first convolution's stride: 2 thinks at half resolution, 1 at full.
    """

    def __init__(self, num_classes: int, width: int = 16, in_channels: int = 5, stem_stride: int = 2):
        super().__init__()
        w = width
        self.enc1 = _block(in_channels, w, stride=stem_stride)
        self.enc2 = _block(w, 2 * w)
        self.enc3 = _block(2 * w, 4 * w)
        self.mid = _block(4 * w, 4 * w)
        self.dec3 = _block(8 * w, 4 * w)
        self.dec2 = _block(6 * w, 2 * w)
        self.dec1 = _block(3 * w, w)
        self.head = nn.Conv2d(w, num_classes, 1)

    @staticmethod
    def _up(x: torch.Tensor, like: torch.Tensor) -> torch.Tensor:
        return F.interpolate(x, size=like.shape[-2:], mode="bilinear", align_corners=False)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return self._up(self.low_logits(x), x)

    def low_logits(self, x: torch.Tensor) -> torch.Tensor:
        """The logits before their upsampling to the input's size: at the first block's resolution
        (a quarter of the pixels with ``stem_stride`` 2)."""
        e1 = self.enc1(x)
        e2 = self.enc2(F.max_pool2d(e1, 2, ceil_mode=True))
        e3 = self.enc3(F.max_pool2d(e2, 2, ceil_mode=True))
        m = self.mid(F.max_pool2d(e3, 2, ceil_mode=True))
        d3 = self.dec3(torch.cat([self._up(m, e3), e3], 1))
        d2 = self.dec2(torch.cat([self._up(d3, e2), e2], 1))
        d1 = self.dec1(torch.cat([self._up(d2, e1), e1], 1))
        return self.head(d1)


def height_above_floor(depth: torch.Tensor, pitch: torch.Tensor, hfov_deg: float) -> torch.Tensor:
    """(N, H, W) height of each pixel's hit point above the floor, m, from z-depth (N, H, W) m and
    the camera's pitch (N,) rad, with the eye at ``CAMERA_HEIGHT_M`` (as ``robot.arm`` puts it).

    A pixel's ray is (1, -x, -y) in the camera's (forward, left, up) frame, y its row's offset
    from the centre over the focal length; at z-depth d it rises d (sin p - y cos p).
    """
    h, w = depth.shape[-2:]
    f = 0.5 * w / math.tan(0.5 * math.radians(hfov_deg))
    y = (torch.arange(h, dtype=torch.float32, device=depth.device) + 0.5 - 0.5 * h) / f
    p = pitch.float()[:, None, None]
    rise = depth.float() * (torch.sin(p) - y[None, :, None] * torch.cos(p))
    return torch.where(depth > 0, CAMERA_HEIGHT_M + rise, torch.zeros_like(rise))


def to_input(rgb: torch.Tensor, depth: torch.Tensor, pitch: torch.Tensor | None = None,
             use_depth: bool = True, hfov_deg: float = CAMERA_HFOV_DEG) -> torch.Tensor:
    """(N, H, W, 3) uint8, (N, H, W) m and (N,) rad -> the network's (N, C, H, W) float32 input:
    RGB in [0, 1], then (``use_depth``) depth / DEPTH_SCALE_M and height above the floor / 2 m."""
    x = rgb.permute(0, 3, 1, 2).float() / 255.0
    if use_depth:
        if pitch is None:
            raise ValueError("this segmenter reads the camera's pitch with the depth; pass pitch")
        height = height_above_floor(depth, pitch, hfov_deg)
        x = torch.cat([x, (depth.float() / DEPTH_SCALE_M)[:, None], (height / 2.0)[:, None]], 1)
    return x
