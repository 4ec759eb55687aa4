"""A compact U-Net: RGB + depth at the policy resolution -> per-pixel class logits.

The first convolution has stride 2, so the network thinks at half resolution (80x60 for the
policy's 160x120) and the logits are upsampled bilinearly at the end: a pickable object 1.5 m
away still covers about 5x5 cells there, and the step costs a quarter of a full-resolution one
(README, "Perception", has the measurements that chose this).
"""

from __future__ import annotations

import torch
from torch import nn
from torch.nn import functional as F

#: Depth is divided by this before it enters the network (m).
DEPTH_SCALE_M = 5.0


def _block(cin: int, cout: int, stride: int = 1) -> nn.Sequential:
    return nn.Sequential(
        nn.Conv2d(cin, cout, 3, stride=stride, padding=1, bias=False), nn.BatchNorm2d(cout), nn.ReLU(inplace=True),
        nn.Conv2d(cout, cout, 3, padding=1, bias=False), nn.BatchNorm2d(cout), nn.ReLU(inplace=True))


class CompactUNet(nn.Module):
    """(N, 4, H, W) float (rgb in [0, 1], depth / DEPTH_SCALE_M) -> (N, num_classes, H, W) logits.

    Args:
        num_classes: output classes (the caster's class vocabulary).
        width: channels of the first level; levels double it (w, 2w, 4w, 4w).
        in_channels: 4 (RGB + depth) or 3 (RGB only).
    """

    def __init__(self, num_classes: int, width: int = 24, in_channels: int = 4):
        super().__init__()
        w = width
        self.enc1 = _block(in_channels, w, stride=2)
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
        e1 = self.enc1(x)
        e2 = self.enc2(F.max_pool2d(e1, 2, ceil_mode=True))
        e3 = self.enc3(F.max_pool2d(e2, 2, ceil_mode=True))
        m = self.mid(F.max_pool2d(e3, 2, ceil_mode=True))
        d3 = self.dec3(torch.cat([self._up(m, e3), e3], 1))
        d2 = self.dec2(torch.cat([self._up(d3, e2), e2], 1))
        d1 = self.dec1(torch.cat([self._up(d2, e1), e1], 1))
        return self._up(self.head(d1), x)


def to_input(rgb: torch.Tensor, depth: torch.Tensor, use_depth: bool = True) -> torch.Tensor:
    """(N, H, W, 3) uint8 and (N, H, W) m -> the network's (N, 4 or 3, H, W) float32 input."""
    x = rgb.permute(0, 3, 1, 2).float() / 255.0
    if use_depth:
        x = torch.cat([x, (depth.float() / DEPTH_SCALE_M)[:, None]], 1)
    return x
