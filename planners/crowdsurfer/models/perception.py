"""Perception network: occupancy map, pedestrian history and heading -> conditioning vector."""

from __future__ import annotations

import torch
from torch import nn


class PerceptionNet(nn.Module):
    """Three branches as in the paper, concatenated and fused by a small MLP.

    * occupancy (B, 1, 100, 100): strided 2D convolutions with batch norm, adaptive pooling, FC;
    * pedestrians (B, T, M, F): a 1D convolution across the M nearest pedestrians of each step,
      max-pooled over them, then an LSTM over the T steps and an FC on its last state;
    * heading (B, 5): FC.
    """

    def __init__(self, ped_features: int = 5, heading_features: int = 5, out: int = 128) -> None:
        super().__init__()

        def conv(cin: int, cout: int, k: int) -> list[nn.Module]:
            return [nn.Conv2d(cin, cout, k, stride=2, padding=k // 2), nn.BatchNorm2d(cout),
                    nn.ReLU()]  # fmt: skip

        self.occupancy = nn.Sequential(
            *conv(1, 16, 5), *conv(16, 32, 3), *conv(32, 32, 3),
            nn.AdaptiveAvgPool2d(4), nn.Flatten(), nn.Linear(32 * 16, 128), nn.ReLU(),
        )  # fmt: skip
        self.ped_conv = nn.Sequential(
            nn.Conv1d(ped_features, 32, 3, padding=1), nn.ReLU(),
            nn.Conv1d(32, 32, 3, padding=1), nn.ReLU(),
        )  # fmt: skip
        self.ped_lstm = nn.LSTM(32, 64, batch_first=True)
        self.ped_fc = nn.Sequential(nn.Linear(64, 64), nn.ReLU())
        self.heading = nn.Sequential(nn.Linear(heading_features, 32), nn.ReLU())
        self.fuse = nn.Sequential(nn.Linear(128 + 64 + 32, out), nn.ReLU(), nn.Linear(out, out))
        self.out_features = out

    def forward(
        self, occupancy: torch.Tensor, pedestrians: torch.Tensor, heading: torch.Tensor
    ) -> torch.Tensor:
        b, t, m, f = pedestrians.shape
        per_step = self.ped_conv(pedestrians.reshape(b * t, m, f).transpose(1, 2))
        per_step = per_step.amax(dim=2).reshape(b, t, -1)
        _, (h, _) = self.ped_lstm(per_step)
        parts = [self.occupancy(occupancy), self.ped_fc(h[-1]), self.heading(heading)]
        return self.fuse(torch.cat(parts, dim=1))
