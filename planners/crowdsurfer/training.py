"""What both CrowdSurfer training scripts share: tensors, output paths, curves, checkpoints.

Checkpoints hold only tensors and basic Python types (numbers, strings, lists, dicts; the RNG
states as a ByteTensor and a dict of ints), so they load with ``torch.load(...,
weights_only=True)``, and each has a ``.sha256`` sidecar that is checked before loading.
"""

from __future__ import annotations

import csv
import os
from pathlib import Path
from typing import Any

import numpy as np
import torch

from crowdnav_bench.artifacts import load_weight_file, record_checksum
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


class CheckpointError(RuntimeError):
    """A CrowdSurfer training checkpoint is missing, unrecorded, altered or unreadable."""


RESUME_ADVICE = (
    "delete it to train from scratch (a checkpoint of your own from before checkpoints held only "
    "tensors and basic types: convert it once with "
    "crowdnav_bench.planners.crowdsurfer.training.upgrade_checkpoint(PATH))"
)


def _plain(obj: Any, where: str) -> Any:
    """``obj`` with numpy scalars as Python numbers, containers converted in place (a state
    dict stays the OrderedDict it is); TypeError for anything weights_only could not load."""
    if isinstance(obj, np.generic):
        return obj.item()
    if isinstance(obj, dict):
        for key, value in list(obj.items()):
            obj[key] = _plain(value, f"{where}[{key!r}]")
        return obj
    if type(obj) in (list, tuple):
        return type(obj)(_plain(v, f"{where}[{i}]") for i, v in enumerate(obj))
    if isinstance(obj, torch.Tensor) or type(obj) in (bool, int, float, str, type(None)):
        return obj
    raise TypeError(f"{where} is a {type(obj).__name__}: a checkpoint holds tensors and basic "
                    "types only, so that it loads with weights_only=True")  # fmt: skip


def save_checkpoint(payload: dict, path: Path) -> None:
    """Write a training checkpoint atomically, then its checksum sidecar."""
    save_atomic(_plain(payload, "checkpoint"), path)
    record_checksum(path)


def load_checkpoint(path: Path, what: str, advice: str) -> dict:
    """A checkpoint written by `save_checkpoint`: checksum verified, then loaded with
    ``weights_only=True``; CheckpointError naming ``what`` and the file otherwise."""
    payload = load_weight_file(path, f"CrowdSurfer {what}", CheckpointError, advice, "checkpoint")
    if not isinstance(payload, dict) or "epoch" not in payload:
        raise CheckpointError(f"{path} is not a CrowdSurfer {what} checkpoint; {advice}")
    return payload


def upgrade_checkpoint(path: Path) -> None:
    """Re-save a checkpoint written before checkpoints were weights_only-loadable (numpy
    scalars in its metrics, no sidecar) in the current form, with its sidecar.

    This unpickles the file (``weights_only=False``): use it only on checkpoints you wrote.
    """
    payload = torch.load(path, map_location="cpu", weights_only=False)
    save_checkpoint(payload, Path(path))
