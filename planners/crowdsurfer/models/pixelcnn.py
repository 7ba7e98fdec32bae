"""Conditional gated PixelCNN over the VQ-VAE's L code indices (a 1D sequence).

Causal ("masked") 1D convolutions: the first layer sees only indices before position i (mask
A), later layers also position i of the layer below (mask B), so the logits at i depend on
indices < i and on the conditioning vector. Each layer is gated, tanh(.) * sigmoid(.), with the
conditioning added to both halves (van den Oord et al., 2016) and a residual connection.
Sampling is autoregressive: L forward passes, index i drawn from the logits at i given the
indices drawn before it.
"""

from __future__ import annotations

import torch
from torch import nn
from torch.nn import functional as F


class CausalConv1d(nn.Module):
    """1D convolution over a channel-last sequence (B, L, C) that sees positions <= i (mask B)
    or < i (mask A, ``exclude_current``).

    Written as windows + one matrix product: for sequences of a few positions this is ~20x
    faster on CPU than ``nn.Conv1d``, whose oneDNN call costs ~0.25 ms however small the input.
    """

    def __init__(self, cin: int, cout: int, kernel: int, exclude_current: bool = False) -> None:
        super().__init__()
        self.kernel = kernel
        self.left = kernel - 1 + int(exclude_current)
        self.exclude_current = exclude_current
        self.linear = nn.Linear(cin * kernel, cout)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        x = F.pad(x, (0, 0, self.left, 0))
        if self.exclude_current:
            x = x[:, :-1]
        windows = x.unfold(1, self.kernel, 1)  # (B, L, C, kernel)
        return self.linear(windows.reshape(*windows.shape[:2], -1))


class GatedLayer(nn.Module):
    def __init__(self, channels: int, cond: int, kernel: int, first: bool) -> None:
        super().__init__()
        self.conv = CausalConv1d(channels, 2 * channels, kernel, exclude_current=first)
        self.cond = nn.Linear(cond, 2 * channels)
        self.out = nn.Linear(channels, channels)
        self.first = first

    def forward(self, x: torch.Tensor, bias: torch.Tensor) -> torch.Tensor:
        """``bias`` is ``self.cond`` of the conditioning vector, (B or 1, 2 channels)."""
        h = self.conv(x) + bias.unsqueeze(1)
        a, g = h.chunk(2, dim=-1)
        h = self.out(torch.tanh(a) * torch.sigmoid(g))
        return h if self.first else x + h  # the first layer must not pass position i through


class ConditionalPixelCNN(nn.Module):
    def __init__(
        self,
        num_codes: int = 64,
        num_latents: int = 2,
        cond_features: int = 128,
        channels: int = 64,
        layers: int = 5,
        kernel: int = 3,
    ) -> None:
        super().__init__()
        self.num_codes, self.num_latents = num_codes, num_latents
        self.embed = nn.Embedding(num_codes, channels)
        self.position = nn.Parameter(torch.zeros(1, num_latents, channels))
        self.layers = nn.ModuleList(
            GatedLayer(channels, cond_features, kernel, first=(i == 0)) for i in range(layers)
        )
        self.head = nn.Sequential(
            nn.ReLU(), nn.Linear(channels, channels), nn.ReLU(),
            nn.Linear(channels, num_codes),
        )  # fmt: skip

    def forward(self, idx: torch.Tensor, cond: torch.Tensor) -> torch.Tensor:
        """(B, L) indices, (B, C) conditioning -> (B, K, L) logits; logits at i see idx[:, :i].

        The position embedding joins after the first (mask A) layer, where the features at i
        already depend on idx[:, :i] only, so it tells later layers where they are without
        leaking idx[:, i].
        """
        biases = [layer.cond(cond) for layer in self.layers]
        return self._logits(idx, biases).transpose(1, 2)

    def _logits(self, idx: torch.Tensor, biases: list[torch.Tensor]) -> torch.Tensor:
        """Channel-last logits (B, L, K)."""
        x = self.embed(idx)
        for k, (layer, bias) in enumerate(zip(self.layers, biases, strict=True)):
            x = layer(x, bias)
            if k == 0:
                x = x + self.position[:, : x.shape[1]]
        return self.head(x)

    @torch.no_grad()
    def sample(
        self, cond: torch.Tensor, num: int, generator: torch.Generator | None = None,
        temperature: float = 1.0, autoregressive: bool = True,
    ) -> torch.Tensor:  # fmt: skip
        """``num`` index sequences (num, L) for one conditioning vector (1, C), drawn
        autoregressively: L passes, each index given the ones drawn before it.

        ``autoregressive=False`` is the public CrowdSurfer code's shortcut, kept to measure the
        difference: one pass over an all-zero sequence, every index drawn independently from
        its logits there.
        """
        # The conditioning is the same for every sample and every pass: project it once.
        biases = [layer.cond(cond) for layer in self.layers]
        idx = torch.zeros(num, self.num_latents, dtype=torch.long, device=cond.device)
        if not autoregressive:
            probs = torch.softmax(self._logits(idx, biases) / temperature, dim=-1)
            flat = torch.multinomial(probs.reshape(-1, self.num_codes), 1, generator=generator)
            return flat.reshape(num, self.num_latents)
        for i in range(self.num_latents):
            # Causal layers: the logits at i need only the indices up to i.
            logits = self._logits(idx[:, : i + 1], biases)[:, i] / temperature
            probs = torch.softmax(logits, dim=1)
            idx[:, i] = torch.multinomial(probs, 1, generator=generator).squeeze(1)
        return idx
