"""Train CrowdSurfer's VQ-VAE on the expert trajectories (step 1 of 2; PixelCNN is step 2).

    python -m crowdnav_bench.planners.crowdsurfer.train_vqvae          # resumes if interrupted
    python -m crowdnav_bench.planners.crowdsurfer.train_vqvae --num-latents 8 --tag _L8

Reads the expert shards, holds out every 10th shard for validation, trains with the trajectory
reconstruction loss (mean squared position error over PRIEST's 50 sample times) plus the
codebook loss and beta times the commitment loss, mirrors half of every batch (y -> -y), and
restarts codes that no training sample used in an epoch at randomly chosen encoder outputs.
Writes, under ``--out-dir`` (default planners/crowdsurfer/): ``checkpoints/vqvae{tag}.pt``
(model, optimizer, epoch, RNG state; resumed from, after its ``.sha256`` checksum is checked),
``curves/vqvae{tag}.csv`` and ``.png``.
"""

from __future__ import annotations

import time
from dataclasses import asdict, dataclass

import numpy as np
import torch
from torch.nn import functional as F

from crowdnav_bench.repository import repo_path

from .data.dataset import keep_shard_fraction, load_shards, split
from .models import TrajectoryVQVAE
from .options import parse_settings
from .training import (
    HERE,
    RESUME_ADVICE,
    Curve,
    load_checkpoint,
    output_paths,
    perplexity,
    position_matrix,
    save_checkpoint,
)


@dataclass(frozen=True)
class VqvaeSettings:
    # the repository's data, not ./data; several folders: one comma-separated string
    data: str = str(repo_path("data", "crowdsurfer_oracle"))
    out_dir: str = str(HERE)  # holds checkpoints/ and curves/
    tag: str = ""
    num_latents: int = 4
    code_dim: int = 4
    num_codes: int = 64
    hidden: int = 64
    epochs: int = 40
    batch_size: int = 256
    lr: float = 1e-3
    beta: float = 0.25
    # share of the training shards used (data.dataset.keep_shard_fraction); validation: all
    train_fraction: float = 1.0
    seed: int = 0
    threads: int = 2


def sizes(s: VqvaeSettings) -> dict[str, int]:
    return {"num_latents": s.num_latents, "code_dim": s.code_dim, "num_codes": s.num_codes,
            "hidden": s.hidden}  # fmt: skip


def coefficient_batches(coeffs: np.ndarray, batch: int, rng: np.random.Generator):
    """Shuffled batches of coefficients, half of each mirrored across the robot's x axis."""
    order = rng.permutation(len(coeffs))
    for i in range(0, len(order), batch):
        c = coeffs[order[i : i + batch]].copy()
        flip = rng.random(len(c)) < 0.5
        c[flip, 1] *= -1.0
        yield torch.from_numpy(c)


@torch.no_grad()
def evaluate(model: TrajectoryVQVAE, coeffs: np.ndarray, P: torch.Tensor) -> dict[str, float]:
    c = torch.from_numpy(coeffs)
    recon, idx, _ = model(c)
    err = torch.linalg.norm((recon - c) @ P.T, dim=1)  # (N, 50) position error in metres
    ppl, used = perplexity(idx, model.num_codes)
    return {"val_ade": float(err.mean()), "val_fde": float(err[:, -1].mean()),
            "val_perplexity": ppl, "val_codes_used": used}  # fmt: skip


@torch.no_grad()
def restart_dead_codes(model, used: torch.Tensor, coeffs: np.ndarray, rng) -> int:
    dead = torch.nonzero(used == 0).squeeze(1)
    if len(dead):
        pick = rng.choice(len(coeffs), size=len(dead), replace=False)
        z = model.encode(torch.from_numpy(coeffs[pick]))
        slot = torch.from_numpy(rng.integers(0, z.shape[1], len(dead)))
        model.quantizer.codebook.weight[dead] = z[torch.arange(len(dead)), slot]
    return len(dead)


def main(argv: list[str] | None = None) -> None:
    s = parse_settings(VqvaeSettings, argv, __doc__.split("\n")[0])
    torch.set_num_threads(s.threads)
    ckpt_path, curve_csv = output_paths(s.out_dir, "vqvae", s.tag)

    train, val = split(load_shards(s.data))
    train = keep_shard_fraction(train, s.train_fraction)
    print(f"{len(train)} training and {len(val)} validation samples")
    P = position_matrix()

    torch.manual_seed(s.seed)
    rng = np.random.default_rng(s.seed)
    model = TrajectoryVQVAE(**sizes(s))
    optimizer = torch.optim.Adam(model.parameters(), lr=s.lr)
    epoch, wall = 0, 0.0
    if ckpt_path.exists():
        ckpt = load_checkpoint(ckpt_path, "VQ-VAE", RESUME_ADVICE)
        model.load_state_dict(ckpt["model"])
        optimizer.load_state_dict(ckpt["optimizer"])
        epoch, wall = ckpt["epoch"], ckpt["wall"]
        rng.bit_generator.state = ckpt["rng"]
        torch.set_rng_state(ckpt["torch_rng"])
        print(f"resumed at epoch {epoch}")
    columns = ["epoch", "wall_s", "train_recon", "train_commit", "restarted", "val_ade",
               "val_fde", "val_perplexity", "val_codes_used"]  # fmt: skip
    curve = Curve(curve_csv, columns, epoch)

    while epoch < s.epochs:
        t0 = time.perf_counter()
        model.train()
        used = torch.zeros(s.num_codes, dtype=torch.long)
        sums, batches = np.zeros(2), 0
        for c in coefficient_batches(train.coeffs, s.batch_size, rng):
            recon, idx, (codebook, commitment) = model(c)
            recon_loss = F.mse_loss(recon @ P.T, c @ P.T)
            loss = recon_loss + codebook + s.beta * commitment
            optimizer.zero_grad()
            loss.backward()
            optimizer.step()
            used += torch.bincount(idx.reshape(-1), minlength=s.num_codes)
            sums += [recon_loss.item(), commitment.item()]
            batches += 1
        late = epoch >= s.epochs - 5  # the last epochs settle the codebook undisturbed
        restarted = 0 if late else restart_dead_codes(model, used, train.coeffs, rng)
        model.eval()
        epoch += 1
        wall += time.perf_counter() - t0
        row = {"epoch": epoch, "wall_s": round(wall, 1), "train_recon": sums[0] / batches,
               "train_commit": sums[1] / batches, "restarted": restarted,
               **evaluate(model, val.coeffs, P)}  # fmt: skip
        curve.append(row)
        print(", ".join(f"{k} {v:.4g}" if isinstance(v, float) else f"{k} {v}"
                        for k, v in row.items()))  # fmt: skip
        save_checkpoint(
            {"model": model.state_dict(), "optimizer": optimizer.state_dict(), "epoch": epoch,
             "wall": wall, "rng": rng.bit_generator.state, "torch_rng": torch.get_rng_state(),
             "sizes": sizes(s), "settings": asdict(s), "metrics": row},
            ckpt_path,
        )  # fmt: skip
    curve.plot(
        curve_csv.with_suffix(".png"),
        [("reconstruction (m²)", ["train_recon"]), ("validation error (m)", ["val_ade", "val_fde"]),
         ("code usage", ["val_perplexity", "val_codes_used"])],
    )  # fmt: skip


if __name__ == "__main__":
    main()
