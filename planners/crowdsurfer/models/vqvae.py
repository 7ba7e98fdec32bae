"""VQ-VAE over Bernstein trajectory coefficients (2 axes x 11 coefficients, robot frame).

Encoder: 1D convolutions along the coefficient index -> L latent vectors of size D. Each is
replaced by its nearest codebook vector (K of them) with the straight-through gradient; the
decoder maps the L quantised vectors back to coefficients. Coefficients are divided by
`COEFF_SCALE` on the way in and multiplied back on the way out, so the networks see O(1) values.
"""

from __future__ import annotations

import torch
from torch import nn
from torch.nn import functional as F

COEFF_SCALE = 2.5  # m; 5 s at 1 m/s ends 5 m away, so scaled coefficients lie within about 2


class VectorQuantizer(nn.Module):
    def __init__(self, num_codes: int, code_dim: int) -> None:
        super().__init__()
        self.codebook = nn.Embedding(num_codes, code_dim)
        nn.init.uniform_(self.codebook.weight, -1.0 / num_codes, 1.0 / num_codes)

    def indices(self, z: torch.Tensor) -> torch.Tensor:
        """(B, L, D) -> (B, L) nearest code indices."""
        flat = z.reshape(-1, z.shape[-1])
        dist = torch.cdist(flat, self.codebook.weight)
        return dist.argmin(dim=1).reshape(z.shape[:-1])

    def forward(self, z: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
        """Quantised z (straight-through), indices, and (codebook loss, commitment loss)."""
        idx = self.indices(z)
        q = self.codebook(idx)
        codebook_loss = F.mse_loss(q, z.detach())
        commitment = F.mse_loss(z, q.detach())
        q_st = z + (q - z).detach()
        return q_st, idx, torch.stack([codebook_loss, commitment])


class TrajectoryVQVAE(nn.Module):
    def __init__(
        self,
        num_latents: int = 2,
        code_dim: int = 4,
        num_codes: int = 64,
        num_coeffs: int = 11,
        hidden: int = 64,
    ) -> None:
        super().__init__()
        self.num_latents, self.code_dim, self.num_codes = num_latents, code_dim, num_codes
        self.num_coeffs = num_coeffs
        self.encoder = nn.Sequential(
            nn.Conv1d(2, hidden, 3, padding=1), nn.ReLU(),
            nn.Conv1d(hidden, hidden, 3, padding=1), nn.ReLU(),
            nn.Flatten(), nn.Linear(hidden * num_coeffs, num_latents * code_dim),
        )  # fmt: skip
        self.quantizer = VectorQuantizer(num_codes, code_dim)
        self.decoder_fc = nn.Sequential(
            nn.Linear(num_latents * code_dim, hidden * num_coeffs), nn.ReLU()
        )
        self.decoder_conv = nn.Sequential(
            nn.Conv1d(hidden, hidden, 3, padding=1), nn.ReLU(),
            nn.Conv1d(hidden, 2, 3, padding=1),
        )  # fmt: skip
        self.hidden = hidden

    def encode(self, coeffs: torch.Tensor) -> torch.Tensor:
        """(B, 2, n) coefficients in metres -> (B, L, D) continuous latents."""
        z = self.encoder(coeffs / COEFF_SCALE)
        return z.reshape(-1, self.num_latents, self.code_dim)

    def decode(self, q: torch.Tensor) -> torch.Tensor:
        """(B, L, D) quantised latents -> (B, 2, n) coefficients in metres."""
        h = self.decoder_fc(q.reshape(q.shape[0], -1)).reshape(-1, self.hidden, self.num_coeffs)
        return self.decoder_conv(h) * COEFF_SCALE

    def decode_indices(self, idx: torch.Tensor) -> torch.Tensor:
        """(B, L) code indices -> (B, 2, n) coefficients in metres."""
        return self.decode(self.quantizer.codebook(idx))

    def code_indices(self, coeffs: torch.Tensor) -> torch.Tensor:
        return self.quantizer.indices(self.encode(coeffs))

    def forward(self, coeffs: torch.Tensor):
        """Reconstructed coefficients, indices, and the (codebook, commitment) losses."""
        q, idx, vq_losses = self.quantizer(self.encode(coeffs))
        return self.decode(q), idx, vq_losses
