"""rsl-rl's ``CNNModel`` that sees its images at the resolution it was trained at, whatever the env renders.

Training renders small images (``train.config``: the ray caster is the bottleneck on a CPU),
while the evaluations render 160x120 for every skill and the classical controllers at once. The
actor therefore carries its training size (``image_hw``) and resamples any other size to it
before the CNN, nearest-exact, so that a resampled 160x120 frame has what a small render has:
point samples of depth and hard 0/1 semantic masks, not blurred edges. Named by ``class_name``
in the actor's config (``train.config.ActorConfig``); ``load_policy`` rebuilds it from there.

Its CNN is fed its images in the channels-last memory layout: on the CPU, oneDNN's backward pass
of these strided convolutions is then about three times faster than in the default layout
(``kernels/bench_train.py``'s ``channels-first`` row keeps the default to show it). The weights
keep the default layout, so their gradients stay contiguous: rsl-rl's multi-process gradient
all-reduce flattens them with ``view(-1)``, which a channels-last gradient refuses.
"""

from __future__ import annotations

import torch
import torch.nn.functional as F
from rsl_rl.models import CNNModel
from tensordict import TensorDict


class ImageCNNModel(CNNModel):
    """``CNNModel`` plus ``image_hw``: (height, width) its 2-D groups are resampled to (None: as
    given), and ``channels_last``: the layout its images are fed in (see the module docstring)."""

    def __init__(self, obs: TensorDict, obs_groups, obs_set, output_dim, image_hw=None, channels_last=True,
                 **kwargs):
        self.image_hw = tuple(int(v) for v in image_hw) if image_hw else None
        self.channels_last = bool(channels_last)
        super().__init__(self._resized(obs), obs_groups, obs_set, output_dim, **kwargs)

    def _resized(self, obs: TensorDict) -> TensorDict:
        """``obs`` with its 2-D groups at ``image_hw`` (and channels-last if ``channels_last``)."""
        def wants_work(x):
            if x.ndim != 4:
                return False
            resize = self.image_hw is not None and tuple(x.shape[2:]) != self.image_hw
            return resize or (self.channels_last and not x.is_contiguous(memory_format=torch.channels_last))

        if not any(wants_work(obs[k]) for k in obs.keys()):  # noqa: SIM118 (iterating a TensorDict walks its batch)
            return obs
        out = {}
        for key in obs.keys():  # noqa: SIM118 (iterating a TensorDict walks its batch)
            x = obs[key]
            if x.ndim == 4 and self.image_hw is not None and tuple(x.shape[2:]) != self.image_hw:
                x = F.interpolate(x, size=self.image_hw, mode="nearest-exact")
            if x.ndim == 4 and self.channels_last:
                x = x.contiguous(memory_format=torch.channels_last)
            out[key] = x
        return TensorDict(out, batch_size=obs.batch_size, device=obs.device)

    def get_latent(self, obs: TensorDict, masks: torch.Tensor | None = None, hidden_state=None) -> torch.Tensor:
        return super().get_latent(self._resized(obs), masks, hidden_state)
