"""The shipped CrowdSurfer weights: one file with the VQ-VAE, perception net and PixelCNN.

The file holds only tensors and basic types, so it loads with ``torch.load(...,
weights_only=True)``; the networks are rebuilt from the sizes stored beside their state dicts.
Its SHA-256 is recorded beside it (``crowdsurfer.pt.sha256``) and checked before loading.
"""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Any

import torch

from crowdnav_bench.artifacts import load_weight_file, record_checksum

from .models import ConditionalPixelCNN, PerceptionNet, TrajectoryVQVAE
from .training import save_atomic

FORMAT = "crowdnav_bench.crowdsurfer/1"
DEFAULT_WEIGHTS = Path(__file__).resolve().parent / "weights" / "crowdsurfer.pt"
REGENERATE = (
    "regenerate it with `python -m crowdnav_bench.planners.crowdsurfer.train_vqvae` then "
    "`python -m crowdnav_bench.planners.crowdsurfer.train_pixelcnn` (see docs/crowdsurfer.md), "
    "or pass weights=PATH to the crowdsurfer planner"
)


class CrowdSurferWeightsError(RuntimeError):
    """The CrowdSurfer weight file is missing, unreadable or does not fit the networks."""


def save_weights(path: Path, vqvae: dict, perception: dict, prior: dict, meta: dict) -> None:
    """Each of vqvae / perception / prior (the PixelCNN) is {"sizes": ..., "state_dict": ...}."""
    payload = {
        "format": FORMAT,
        "vqvae": vqvae,
        "perception": perception,
        "pixelcnn": prior,
        # Plain JSON types only: a numpy scalar in here would need a pickle global to load.
        "meta": json.loads(json.dumps(meta, default=lambda x: x.item())),
    }
    save_atomic(payload, Path(path))
    record_checksum(path)


def _build(cls, part: dict) -> torch.nn.Module:
    net = cls(**part["sizes"])
    net.load_state_dict(part["state_dict"], strict=True)
    return net.eval()


def load_models(
    path: str | os.PathLike | None = None,
) -> tuple[TrajectoryVQVAE, PerceptionNet, ConditionalPixelCNN, dict[str, Any]]:
    path = Path(path) if path is not None else DEFAULT_WEIGHTS
    payload = load_weight_file(path, "CrowdSurfer", CrowdSurferWeightsError, REGENERATE)
    if not isinstance(payload, dict) or payload.get("format") != FORMAT:
        raise CrowdSurferWeightsError(
            f"{path} is not a CrowdSurfer weight file ({FORMAT}); {REGENERATE}"
        )
    try:
        vqvae = _build(TrajectoryVQVAE, payload["vqvae"])
        perception = _build(PerceptionNet, payload["perception"])
        pixelcnn = _build(ConditionalPixelCNN, payload["pixelcnn"])
    except (KeyError, TypeError, ValueError, RuntimeError) as exc:
        raise CrowdSurferWeightsError(
            f"CrowdSurfer weight file {path} does not fit the networks "
            f"({' '.join(str(exc).split()[:24])} ...); {REGENERATE}"
        ) from exc
    return vqvae, perception, pixelcnn, dict(payload.get("meta", {}))
