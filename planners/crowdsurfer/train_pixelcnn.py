"""Train CrowdSurfer's perception network and conditional PixelCNN (step 2 of 2).

    python -m crowdnav_bench.planners.crowdsurfer.train_pixelcnn       # resumes if interrupted

Needs the VQ-VAE checkpoint of step 1 (``checkpoints/vqvae{vqvae_tag}.pt``), frozen here. Every
batch: unpack the occupancy maps, mirror half of the samples (y -> -y), encode the expert
trajectories to their L code indices with the VQ-VAE, and fit the PixelCNN's logits at each
position, conditioned on the perception vector, with cross-entropy. Validation (every 10th
shard): cross-entropy, per-index accuracy, and the best-of-50 error of trajectories sampled
autoregressively and decoded, against the expert's (what PRIEST gets to refine).
Writes, under ``--out-dir`` (default planners/crowdsurfer/): ``checkpoints/pixelcnn{tag}.pt``
(resumed from; both checkpoints are checked against their ``.sha256`` first),
``curves/pixelcnn{tag}.csv`` / ``.png`` and, at the end, the planner's weight file
``weights/crowdsurfer.pt`` (``--weights`` to put it elsewhere).
"""

from __future__ import annotations

import time
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np
import torch
from torch.nn import functional as F

from crowdnav_bench.repository import repo_path

from .data.dataset import keep_shard_fraction, load_shards, split
from .models import ConditionalPixelCNN, PerceptionNet, TrajectoryVQVAE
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
    tensors,
)
from .weights import DEFAULT_WEIGHTS, save_weights


@dataclass(frozen=True)
class PixelcnnSettings:
    # the repository's data, not ./data; several folders: one comma-separated string
    data: str = str(repo_path("data", "crowdsurfer_oracle"))
    out_dir: str = str(HERE)  # holds checkpoints/ and curves/
    vqvae_tag: str = ""
    tag: str = ""
    weights: str = str(DEFAULT_WEIGHTS)
    cond_features: int = 128
    channels: int = 64
    layers: int = 5
    epochs: int = 8
    batch_size: int = 128
    lr: float = 1e-3
    weight_decay: float = 1e-5
    val_best_of: int = 50
    val_scenes: int = 300
    # share of the training shards used (data.dataset.keep_shard_fraction); validation: all
    train_fraction: float = 1.0
    seed: int = 0
    threads: int = 2


def pixelcnn_sizes(s: PixelcnnSettings, vq: TrajectoryVQVAE) -> dict[str, int]:
    return {
        "num_codes": vq.num_codes, "num_latents": vq.num_latents,
        "cond_features": s.cond_features, "channels": s.channels, "layers": s.layers,
    }  # fmt: skip


def cross_entropy(prior, perception, vqvae, batch) -> tuple[torch.Tensor, torch.Tensor]:
    occ, peds, heading, coeffs = batch
    with torch.no_grad():
        target = vqvae.code_indices(coeffs)
    logits = prior(target, perception(occ, peds, heading))
    return F.cross_entropy(logits, target), (logits.argmax(1) == target).float().mean()


@torch.no_grad()
def evaluate(prior, perception, vqvae, val, s: PixelcnnSettings, P) -> dict[str, float]:
    prior.eval()
    perception.eval()
    ce = acc = 0.0
    batches = 0
    for i in range(0, len(val), 512):
        batch = tensors(val, np.arange(i, min(i + 512, len(val))))
        loss, a = cross_entropy(prior, perception, vqvae, batch)
        ce, acc, batches = ce + loss.item(), acc + a.item(), batches + 1
    rng = np.random.default_rng(s.seed)
    scenes = rng.choice(len(val), size=min(s.val_scenes, len(val)), replace=False)
    gen = torch.Generator().manual_seed(s.seed)
    best, best_independent, drawn = [], [], []
    for k in scenes:
        occ, peds, heading, coeffs = tensors(val, np.array([k]))
        cond = perception(occ, peds, heading)
        for autoregressive, out in ((True, best), (False, best_independent)):
            idx = prior.sample(cond, s.val_best_of, gen, autoregressive=autoregressive)
            err = torch.linalg.norm((vqvae.decode_indices(idx) - coeffs) @ P.T, dim=1).mean(1)
            out.append(float(err.min()))
        drawn.append(idx)
    ppl, _ = perplexity(torch.cat(drawn), vqvae.num_codes)
    n = s.val_best_of
    return {"val_ce": ce / batches, "val_acc": acc / batches,
            f"val_best_of_{n}_ade": float(np.mean(best)),
            f"val_best_of_{n}_ade_independent": float(np.mean(best_independent)),
            "sample_perplexity": ppl}  # fmt: skip


def main(argv: list[str] | None = None) -> None:
    s = parse_settings(PixelcnnSettings, argv, __doc__.split("\n")[0])
    torch.set_num_threads(s.threads)
    vq_path, _ = output_paths(s.out_dir, "vqvae", s.vqvae_tag)
    if not vq_path.is_file():
        raise SystemExit(f"no VQ-VAE checkpoint {vq_path}: run train_vqvae (step 1) first")
    vq_ckpt = load_checkpoint(vq_path, "VQ-VAE", "rerun train_vqvae (step 1)")
    vqvae = TrajectoryVQVAE(**vq_ckpt["sizes"])
    vqvae.load_state_dict(vq_ckpt["model"])
    vqvae.eval().requires_grad_(False)
    ckpt_path, curve_csv = output_paths(s.out_dir, "pixelcnn", s.tag)

    train, val = split(load_shards(s.data))
    train = keep_shard_fraction(train, s.train_fraction)
    print(f"{len(train)} training and {len(val)} validation samples")
    P = position_matrix()

    torch.manual_seed(s.seed)
    rng = np.random.default_rng(s.seed)
    perception = PerceptionNet(out=s.cond_features)
    prior = ConditionalPixelCNN(**pixelcnn_sizes(s, vqvae))
    params = [*perception.parameters(), *prior.parameters()]
    optimizer = torch.optim.AdamW(params, lr=s.lr, weight_decay=s.weight_decay)
    schedule = torch.optim.lr_scheduler.CosineAnnealingLR(optimizer, T_max=s.epochs)
    epoch, wall, row = 0, 0.0, {}
    if ckpt_path.exists():
        ckpt = load_checkpoint(ckpt_path, "PixelCNN", RESUME_ADVICE)
        perception.load_state_dict(ckpt["perception"])
        prior.load_state_dict(ckpt["prior"])
        optimizer.load_state_dict(ckpt["optimizer"])
        schedule.load_state_dict(ckpt["schedule"])
        epoch, wall, row = ckpt["epoch"], ckpt["wall"], ckpt["metrics"]
        rng.bit_generator.state = ckpt["rng"]
        torch.set_rng_state(ckpt["torch_rng"])
        print(f"resumed at epoch {epoch}")
    columns = ["epoch", "wall_s", "train_ce", "train_acc", "val_ce", "val_acc",
               f"val_best_of_{s.val_best_of}_ade", f"val_best_of_{s.val_best_of}_ade_independent",
               "sample_perplexity"]  # fmt: skip
    curve = Curve(curve_csv, columns, epoch)

    while epoch < s.epochs:
        t0 = time.perf_counter()
        perception.train()
        prior.train()
        order = rng.permutation(len(train))
        sums, batches = np.zeros(2), 0
        for i in range(0, len(order), s.batch_size):
            idx = order[i : i + s.batch_size]
            batch = tensors(train, idx, flip=rng.random(len(idx)) < 0.5)
            loss, acc = cross_entropy(prior, perception, vqvae, batch)
            optimizer.zero_grad()
            loss.backward()
            optimizer.step()
            sums += [loss.item(), acc.item()]
            batches += 1
        schedule.step()
        epoch += 1
        row = {"epoch": epoch, "train_ce": sums[0] / batches, "train_acc": sums[1] / batches,
               **evaluate(prior, perception, vqvae, val, s, P)}  # fmt: skip
        wall += time.perf_counter() - t0
        row["wall_s"] = round(wall, 1)
        curve.append(row)
        print(", ".join(f"{k} {v:.4g}" if isinstance(v, float) else f"{k} {v}"
                        for k, v in row.items()), flush=True)  # fmt: skip
        save_checkpoint(
            {"perception": perception.state_dict(), "prior": prior.state_dict(),
             "optimizer": optimizer.state_dict(), "schedule": schedule.state_dict(),
             "epoch": epoch, "wall": wall, "rng": rng.bit_generator.state,
             "torch_rng": torch.get_rng_state(), "settings": asdict(s), "metrics": row},
            ckpt_path,
        )  # fmt: skip
        curve.plot(
            curve_csv.with_suffix(".png"),
            [("cross-entropy", ["train_ce", "val_ce"]),
             ("index accuracy", ["train_acc", "val_acc"]),
             (f"best of {s.val_best_of} decoded samples, ADE (m)",
              [f"val_best_of_{s.val_best_of}_ade",
               f"val_best_of_{s.val_best_of}_ade_independent"])],
        )  # fmt: skip

    save_weights(
        Path(s.weights),
        vqvae={"sizes": vq_ckpt["sizes"], "state_dict": vqvae.state_dict()},
        perception={"sizes": {"out": s.cond_features}, "state_dict": perception.state_dict()},
        prior={"sizes": pixelcnn_sizes(s, vqvae), "state_dict": prior.state_dict()},
        meta={"vqvae": vq_ckpt["metrics"], "pixelcnn": row, "train_samples": len(train),
              "val_samples": len(val), "vqvae_settings": vq_ckpt["settings"],
              "pixelcnn_settings": asdict(s)},
    )  # fmt: skip
    print(f"wrote {s.weights}")


if __name__ == "__main__":
    main()
