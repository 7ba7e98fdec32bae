"""DRL-VO's deterministic action on fixed-order float64 numba kernels: the same bits on every CPU.

torch runs the policy's convolutions on oneDNN and its linear layers on MKL, both of which pick
vector code for the processor (``ONEDNN_MAX_CPU_ISA`` and ``MKL_CBWR`` move the shipped policy's
actions), so the same weights steer differently on another machine (issue 19). `ExactPolicy`
is the policy's mean action, ``policy._predict(obs, deterministic=True)``, rebuilt from the
loaded SB3 policy on the kernels of `crowdnav_bench.planners.crowdsurfer.exact_nn` (one set of
kernels serves both learned planners); it matches torch's float32 forward to about 1e-5
(tests/baselines/test_drl_vo_exact.py). Training keeps torch.
"""

from __future__ import annotations

import numpy as np
from torch import nn as tnn

from crowdnav_bench.planners.crowdsurfer import exact_nn as nn

from .network import Bottleneck, DrlVoLight, DrlVoResNet


def _conv_bn(seq: tnn.Sequential) -> tuple:
    conv, bn = seq[0], seq[1]
    return (*nn.conv_weights(conv, bn), conv.stride[0], conv.padding[0])


def _apply(x: np.ndarray, layer: tuple, relu: bool) -> np.ndarray:
    w, b, stride, pad = layer
    return nn.conv2d(x, w, b, stride, pad, pad, relu)


class _Bottleneck:
    def __init__(self, block: Bottleneck) -> None:
        self.body = [_conv_bn(block.body[i]) for i in (0, 2, 4)]
        identity = isinstance(block.shortcut, tnn.Identity)
        self.shortcut = None if identity else _conv_bn(block.shortcut)

    def __call__(self, x: np.ndarray) -> np.ndarray:
        y = _apply(_apply(x, self.body[0], True), self.body[1], True)
        y = _apply(y, self.body[2], False)
        short = x if self.shortcut is None else _apply(x, self.shortcut, False)
        return nn.relu_(y + short)  # elementwise: exact on any vector unit


class _Light:
    def __init__(self, net: DrlVoLight) -> None:
        convs = [m for m in net.cnn if isinstance(m, tnn.Conv2d)]
        self.convs = [(*nn.conv_weights(c), c.stride[0], c.padding[0]) for c in convs]
        size = net.image_fc[0].in_features // convs[-1].out_channels
        side = int(round(size**0.5))
        self.image_fc = nn.linear_weights(net.image_fc[0], chw=(convs[-1].out_channels, side, side))

    def __call__(self, image: np.ndarray) -> np.ndarray:
        for layer in self.convs:
            image = _apply(image, layer, True)
        return nn.linear(image.reshape(1, -1), *self.image_fc, True)[0]


class _Paper:
    def __init__(self, net: DrlVoResNet) -> None:
        self.stem = _conv_bn(net.stem[0])
        pool = net.stem[2]
        self.pool = (pool.kernel_size, pool.stride, pool.padding)
        self.blocks = [_Bottleneck(b) for b in (*net.stage1, net.stage2, net.stage3)]
        self.skip = _conv_bn(net.skip)

    def __call__(self, image: np.ndarray) -> np.ndarray:
        stem = nn.max_pool2d(_apply(image, self.stem, True), *self.pool)
        x = stem
        for block in self.blocks:
            x = block(x)
        x = nn.relu_(x + _apply(stem, self.skip, False))
        return nn.adaptive_avg_pool2d(x, 1, 1).reshape(-1)


class ExactPolicy:
    """The loaded policy's mean action in [-1, 1] units (before clipping), float64."""

    def __init__(self, policy) -> None:
        extractor = policy.pi_features_extractor
        if isinstance(extractor, DrlVoLight):
            self.image = _Light(extractor)
        elif isinstance(extractor, DrlVoResNet):
            self.image = _Paper(extractor)
        else:
            raise TypeError(f"drl_vo: no exact inference for {type(extractor).__name__}")
        self.fusion = nn.linear_weights(extractor.fusion.fc[0])
        self.mlp: list[tuple[np.ndarray, np.ndarray, bool]] = []
        for m in policy.mlp_extractor.policy_net:
            if isinstance(m, tnn.Linear):
                self.mlp.append((*nn.linear_weights(m), False))
            elif isinstance(m, tnn.ReLU) and self.mlp:
                self.mlp[-1] = (*self.mlp[-1][:2], True)
            else:
                raise TypeError(f"drl_vo: no exact inference for a {type(m).__name__} layer")
        self.action = nn.linear_weights(policy.action_net)
        self.bounded_mean = bool(policy.bounded_mean)

    def __call__(self, image: np.ndarray, goal: np.ndarray) -> np.ndarray:
        """(C, H, W) image and (2,) goal, as the preprocessor gives them -> (2,) mean."""
        chw = np.asarray(image, np.float64)
        x = self.image(np.ascontiguousarray(chw.transpose(1, 2, 0)))
        x = np.concatenate([x, np.asarray(goal, np.float64).reshape(-1)])[None]
        x = nn.linear(x, *self.fusion, True)
        for w, b, relu in self.mlp:
            x = nn.linear(x, w, b, relu)
        mean = nn.linear(x, *self.action, False)[0]
        if self.bounded_mean:
            mean = np.array([nn.tanh(v) for v in mean])
        return mean
