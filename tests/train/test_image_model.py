"""The training actor's CNN input layout: channels-last images change speed, not results."""

import torch
from tensordict import TensorDict

from vilabot_warp.env.image_model import ImageCNNModel


def _model(channels_last, obs):
    torch.manual_seed(0)
    return ImageCNNModel(obs, {"actor": ["image", "proprio"]}, "actor", 4, image_hw=(24, 32),
                         channels_last=channels_last, hidden_dims=[16], activation="elu",
                         cnn_cfg={"output_channels": [8, 8], "kernel_size": [4, 3], "stride": [2, 2],
                                  "activation": "elu", "global_pool": "avg"})


def test_channels_last_gives_the_same_outputs_and_contiguous_gradients():
    g = torch.Generator().manual_seed(1)
    obs = TensorDict({"image": torch.rand(5, 3, 48, 64, generator=g), "proprio": torch.rand(5, 10, generator=g)},
                     batch_size=[5])
    fast, plain = _model(True, obs), _model(False, obs)
    plain.load_state_dict(fast.state_dict())
    out_fast, out_plain = fast.get_latent(obs), plain.get_latent(obs)
    assert out_fast.shape == out_plain.shape
    assert torch.allclose(out_fast, out_plain, atol=1e-5)
    out_fast.square().sum().backward()
    out_plain.square().sum().backward()
    cnn = [(name, p, q) for (name, p), q in zip(fast.named_parameters(), plain.parameters()) if name.startswith("cnns")]
    assert cnn
    for name, p, q in cnn:
        assert p.grad is not None, name
        # rsl-rl's multi-process all-reduce flattens gradients with view(-1).
        assert p.grad.is_contiguous(), name
        assert torch.allclose(p.grad, q.grad, atol=1e-4), name
