"""What both CrowdSurfer training scripts share: tensors, output paths, curves, checkpoints."""

from __future__ import annotations

import csv
import os
from pathlib import Path
from typing import Any

import numpy as np
import torch

from crowdnav_bench.planners.priest.bernstein import make_basis

from .data.dataset import ExpertData, batch_arrays
from .features import network_inputs

HERE = Path(__file__).resolve().parent


def output_paths(out_dir: str, name: str, tag: str) -> tuple[Path, Path]:
    """Checkpoint ``checkpoints/{name}{tag}.pt`` and curve ``curves/{name}{tag}.csv``."""
    return (Path(out_dir) / "checkpoints" / f"{name}{tag}.pt",
            Path(out_dir) / "curves" / f"{name}{tag}.csv")  # fmt: skip


def position_matrix() -> torch.Tensor:
    """P (50, 11): coefficients -> positions at PRIEST's 50 sample times over 5 s."""
    return torch.tensor(make_basis(10, 5.0, 50).P, dtype=torch.float32)


def tensors(data: ExpertData, idx: np.ndarray, flip: np.ndarray | None = None):
    """Torch tensors (occupancy (B,1,H,W), pedestrians, heading, coeffs) of samples ``idx``."""
    occ, peds, heading, coeffs = batch_arrays(data, idx, flip)
    occ, peds, heading = network_inputs(occ, peds, heading)
    return (
        torch.from_numpy(occ),
        torch.from_numpy(peds),
        torch.from_numpy(heading),
        torch.from_numpy(np.ascontiguousarray(coeffs)),
    )


def perplexity(indices: torch.Tensor, num_codes: int) -> tuple[float, int]:
    """Codebook perplexity exp(H(code usage)) and the number of codes used at all."""
    counts = torch.bincount(indices.reshape(-1), minlength=num_codes).double()
    p = counts / counts.sum()
    entropy = -(p[p > 0] * p[p > 0].log()).sum()
    return float(entropy.exp()), int((counts > 0).sum())


class Curve:
    """One CSV row per epoch; on resume, rows past the checkpoint's epoch are dropped."""

    def __init__(self, path: Path, columns: list[str], resume_epoch: int) -> None:
        self.path, self.columns = path, columns
        rows = []
        if resume_epoch > 0 and path.exists():
            with path.open() as f:
                rows = [r for r in csv.DictReader(f) if int(r["epoch"]) <= resume_epoch]
        self._write(rows)

    def _write(self, rows: list[dict]) -> None:
        self.path.parent.mkdir(parents=True, exist_ok=True)
        with self.path.open("w", newline="") as f:
            writer = csv.DictWriter(f, fieldnames=self.columns)
            writer.writeheader()
            writer.writerows(rows)

    def append(self, row: dict[str, Any]) -> None:
        with self.path.open("a", newline="") as f:
            csv.DictWriter(f, fieldnames=self.columns).writerow(row)

    def plot(self, png: Path, panels: list[tuple[str, list[str]]]) -> None:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        with self.path.open() as f:
            rows = list(csv.DictReader(f))
        if not rows:
            return
        epoch = [int(r["epoch"]) for r in rows]
        fig, axes = plt.subplots(1, len(panels), figsize=(4.5 * len(panels), 3.4))
        for ax, (title, keys) in zip(np.atleast_1d(axes), panels, strict=True):
            for key in keys:
                ax.plot(epoch, [float(r[key]) for r in rows], marker=".", label=key)
            ax.set_title(title)
            ax.set_xlabel("epoch")
            ax.legend(fontsize=8)
            ax.grid(alpha=0.3)
        fig.tight_layout()
        tmp = png.with_suffix(".tmp.png")
        fig.savefig(tmp, dpi=110)
        plt.close(fig)
        os.replace(tmp, png)


def save_atomic(payload: dict, path: Path) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_suffix(".tmp")
    torch.save(payload, tmp)
    os.replace(tmp, path)
