"""A categorical action distribution for rsl-rl's PPO (which ships only Gaussian and Beta ones).

Plugged in through the actor's ``distribution_cfg``::

    "distribution_cfg": {"class_name": "vilabot_warp.env.categorical:CategoricalDistribution",
                         "num_categories": 4}

The actor's output dimension is the env's ``num_actions`` (1: one discrete choice per step); the
MLP outputs ``num_categories`` logits. Samples are the chosen index as a float (N, 1), which is
what rsl-rl's rollout storage keeps and what ``HomeEnv.step`` accepts.
"""

from __future__ import annotations

import torch
from rsl_rl.modules.distribution import Distribution
from torch import nn
from torch.distributions import Categorical


class CategoricalDistribution(Distribution):
    """One categorical choice per action dimension (``output_dim`` must be 1)."""

    def __init__(self, output_dim: int, num_categories: int) -> None:
        super().__init__(output_dim)
        if output_dim != 1:
            raise ValueError(f"CategoricalDistribution draws one discrete action; output_dim={output_dim}")
        self.num_categories = int(num_categories)
        self._distribution: Categorical | None = None
        Categorical.set_default_validate_args(False)

    def update(self, mlp_output: torch.Tensor) -> None:
        self._distribution = Categorical(logits=mlp_output)

    def sample(self) -> torch.Tensor:
        return self._distribution.sample().unsqueeze(-1).float()  # type: ignore[union-attr]

    def deterministic_output(self, mlp_output: torch.Tensor) -> torch.Tensor:
        return mlp_output.argmax(dim=-1, keepdim=True).float()

    def as_deterministic_output_module(self) -> nn.Module:
        return _ArgmaxOutput()

    @property
    def input_dim(self) -> int:
        return self.num_categories

    @property
    def mean(self) -> torch.Tensor:
        return self._distribution.probs.argmax(dim=-1, keepdim=True).float()  # type: ignore[union-attr]

    @property
    def std(self) -> torch.Tensor:
        # No standard deviation for a categorical: report the spread of the probabilities (1 - max p),
        # which rsl-rl only logs.
        return 1.0 - self._distribution.probs.max(dim=-1, keepdim=True).values  # type: ignore[union-attr]

    @property
    def entropy(self) -> torch.Tensor:
        return self._distribution.entropy()  # type: ignore[union-attr]

    @property
    def params(self) -> tuple[torch.Tensor, ...]:
        return (self._distribution.logits,)  # type: ignore[union-attr]

    def log_prob(self, outputs: torch.Tensor) -> torch.Tensor:
        return self._distribution.log_prob(outputs[..., 0].long())  # type: ignore[union-attr]

    def kl_divergence(self, old_params, new_params) -> torch.Tensor:
        return torch.distributions.kl_divergence(Categorical(logits=old_params[0]), Categorical(logits=new_params[0]))

    def init_mlp_weights(self, mlp: nn.Module) -> None:
        # Small last layer: start near the uniform policy.
        last = [m for m in mlp.modules() if isinstance(m, nn.Linear)][-1]
        nn.init.orthogonal_(last.weight, gain=0.01)
        nn.init.zeros_(last.bias)


class _ArgmaxOutput(nn.Module):
    def forward(self, mlp_output: torch.Tensor) -> torch.Tensor:
        return mlp_output.argmax(dim=-1, keepdim=True).float()
