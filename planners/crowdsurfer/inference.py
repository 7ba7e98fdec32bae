"""CrowdSurfer's run-time inference on `exact_nn`'s kernels: the same bits on every CPU.

Built from the loaded torch networks (training keeps torch): `ExactPerception` is
`PerceptionNet.forward`, `ExactSampler` is `ConditionalPixelCNN.sample` with the draws taken
from numpy's PCG64 stream instead of torch's multinomial, `ExactDecoder` is
`TrajectoryVQVAE.decode_indices`. All three compute in float64 and match torch's float32
forward to about 1e-5 (tests/planners/test_crowdsurfer_exact.py).

Sampling keeps the PixelCNN's causal structure explicit: the activations at position i depend
on the indices before i only, so each pass computes position i alone (the earlier positions
are kept from the passes before), and samples whose drawn prefixes agree share that work.
"""

from __future__ import annotations

import numpy as np

from . import exact_nn as nn
from .features import network_inputs
from .models import ConditionalPixelCNN, PerceptionNet, TrajectoryVQVAE
from .models.vqvae import COEFF_SCALE


class ExactPerception:
    """Occupancy map, pedestrian history and heading of one step -> conditioning vector (C,)."""

    def __init__(self, net: PerceptionNet) -> None:
        occ = net.occupancy  # conv, bn, relu x 3, adaptive pool, flatten, linear, relu
        self.convs = [nn.conv_weights(occ[i], occ[i + 1]) for i in (0, 3, 6)]
        self.strides = [occ[i].stride[0] for i in (0, 3, 6)]
        self.pads = [occ[i].padding[0] for i in (0, 3, 6)]
        self.pool = int(occ[9].output_size)
        channels = occ[6].out_channels
        self.occ_fc = nn.linear_weights(occ[11], chw=(channels, self.pool, self.pool))
        self.ped_convs = [nn.conv_weights(net.ped_conv[i]) for i in (0, 2)]
        self.ped_pads = [net.ped_conv[i].padding[0] for i in (0, 2)]
        lstm = net.ped_lstm
        self.lstm = (
            np.ascontiguousarray(nn.as_f64(lstm.weight_ih_l0).T),
            np.ascontiguousarray(nn.as_f64(lstm.weight_hh_l0).T),
            nn.as_f64(lstm.bias_ih_l0) + nn.as_f64(lstm.bias_hh_l0),
        )
        self.ped_fc = nn.linear_weights(net.ped_fc[0])
        self.heading = nn.linear_weights(net.heading[0])
        self.fuse = [nn.linear_weights(net.fuse[0]), nn.linear_weights(net.fuse[2])]

    def __call__(self, occupancy, pedestrians, heading) -> np.ndarray:
        occ, peds, head = (np.asarray(a, np.float64) for a in network_inputs(
            occupancy, pedestrians, heading))  # fmt: skip
        x = np.ascontiguousarray(occ[0, 0][:, :, None])  # (H, W, 1)
        for (w, b), s, p in zip(self.convs, self.strides, self.pads, strict=True):
            x = nn.conv2d(x, w, b, s, p, p, True)
        x = nn.adaptive_avg_pool2d(x, self.pool, self.pool).reshape(1, -1)
        occ_features = nn.linear(x, *self.occ_fc, True)[0]
        # 1D convolutions across the M pedestrians of each step, channel-last (1, M, F).
        steps = []
        for t in range(peds.shape[1]):
            y = np.ascontiguousarray(peds[0, t][None])
            for (w, b), p in zip(self.ped_convs, self.ped_pads, strict=True):
                y = nn.conv2d(y, w, b, 1, 0, p, True)
            steps.append(y[0].max(axis=0))  # max over pedestrians (exact in any order)
        h = nn.lstm_last_hidden(np.stack(steps), *self.lstm)
        ped_features = nn.linear(h[None], *self.ped_fc, True)[0]
        head_features = nn.linear(head, *self.heading, True)[0]
        fused = np.concatenate([occ_features, ped_features, head_features])[None]
        return nn.linear(nn.linear(fused, *self.fuse[0], True), *self.fuse[1], False)[0]


class ExactSampler:
    """The PixelCNN's code-index sequences for one conditioning vector."""

    def __init__(self, net: ConditionalPixelCNN) -> None:
        self.num_codes, self.num_latents = net.num_codes, net.num_latents
        self.embed = nn.as_f64(net.embed.weight)
        self.position = np.ascontiguousarray(nn.as_f64(net.position)[0])
        self.kernel = net.layers[0].conv.kernel
        conv_w, conv_b, out_w, out_b, self.cond = [], [], [], [], []
        for layer in net.layers:
            w = nn.as_f64(layer.conv.linear.weight)  # (2C, C * kernel), column c * kernel + k
            w = w.reshape(w.shape[0], -1, self.kernel).transpose(2, 1, 0)  # (kernel, C, 2C)
            conv_w.append(w)
            conv_b.append(nn.as_f64(layer.conv.linear.bias))
            ow, ob = nn.linear_weights(layer.out)
            out_w.append(ow)
            out_b.append(ob)
            self.cond.append(nn.linear_weights(layer.cond))
        self.conv_w = np.ascontiguousarray(np.stack(conv_w))
        self.conv_b, self.out_w, self.out_b = np.stack(conv_b), np.stack(out_w), np.stack(out_b)
        self.head = [nn.linear_weights(net.head[1]), nn.linear_weights(net.head[3])]

    def __call__(
        self, cond: np.ndarray, num: int, rng: np.random.Generator, temperature: float = 1.0,
        autoregressive: bool = True,
    ) -> np.ndarray:  # fmt: skip
        """(num, L) int64 indices; ``rng`` gives one uniform per index, drawn as (num, L)."""
        c = np.asarray(cond, np.float64).reshape(1, -1)
        cond_bias = np.stack([nn.linear(c, w, b, False)[0] for w, b in self.cond])
        uniforms = rng.random((num, self.num_latents))
        net = (self.embed, self.position, self.conv_w, self.conv_b, cond_bias, self.out_w,
               self.out_b, *self.head[0], *self.head[1])  # fmt: skip
        return nn.pixelcnn_sample(net, uniforms, float(temperature), bool(autoregressive))


class ExactDecoder:
    """Code indices (N, L) -> (N, 2, n) Bernstein coefficients in metres."""

    def __init__(self, net: TrajectoryVQVAE) -> None:
        self.codebook = nn.as_f64(net.quantizer.codebook.weight)
        fc = net.decoder_fc[0]
        w, b = nn.as_f64(fc.weight), nn.as_f64(fc.bias)  # output row h * n + j
        n, hidden = net.num_coeffs, net.hidden
        # Rows reordered to j * hidden + h: the fc's output is then the (n, hidden) map.
        w = w.reshape(hidden, n, -1).transpose(1, 0, 2).reshape(hidden * n, -1)
        b = b.reshape(hidden, n).T.reshape(-1)
        self.fc = (np.ascontiguousarray(w.T), np.ascontiguousarray(b))
        self.convs = [nn.conv_weights(net.decoder_conv[i]) for i in (0, 2)]
        self.pads = [net.decoder_conv[i].padding[0] for i in (0, 2)]
        self.shape = (n, hidden)

    def __call__(self, idx: np.ndarray) -> np.ndarray:
        idx = np.asarray(idx, np.int64)
        # Identical index rows decode identically: decode each distinct row once.
        _, first, inverse = np.unique(idx, axis=0, return_index=True, return_inverse=True)
        codes = self.codebook[idx[first]].reshape(len(first), -1)
        (w0, b0), (w1, b1) = self.convs
        out = nn.vqvae_decode(codes, *self.fc, w0, b0, w1, b1, self.shape[0], *self.pads)
        return out.transpose(0, 2, 1)[inverse.reshape(-1)] * COEFF_SCALE
