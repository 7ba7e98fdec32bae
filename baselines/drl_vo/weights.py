"""Saving and safely loading the DRL-VO policy weights shipped for the planner.

The file is a plain ``torch.save`` of tensors and basic types (no pickled classes), so it loads
with ``torch.load(..., weights_only=True)``; the policy is rebuilt from the network name stored
in it and the state dict loaded strictly. Its SHA-256 is recorded beside it (``.sha256``) and
checked before loading.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

import numpy as np
import torch
from gymnasium import spaces

from crowdnav_bench.artifacts import load_weight_file, record_checksum

from .network import DrlVoPolicy, policy_kwargs
from .preprocess import observation_space

FORMAT = "crowdnav_bench.drl_vo.policy/1"
DEFAULT_WEIGHTS = Path(__file__).resolve().parent / "weights" / "drl_vo.pt"
REGENERATE = (
    "regenerate it with `python -m crowdnav_bench.baselines.drl_vo.train` (writes "
    "baselines/drl_vo/weights/drl_vo.pt) or pass weights=PATH to the drl_vo planner"
)


class DrlVoWeightsError(RuntimeError):
    """The DRL-VO weight file is missing, unreadable or does not fit the network."""


def save_policy_weights(policy, path: str | os.PathLike, network: str, meta: dict) -> None:
    """The policy's tensors, network name and mean bound, with ``meta``, written atomically."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    # No copies: tensors the policy shares (its features extractor appears under three names)
    # keep one storage, so the file holds each weight once.
    state = {k: v.detach().cpu() for k, v in policy.state_dict().items()}
    payload = {"format": FORMAT, "network": network, "state_dict": state, "meta": dict(meta),
               "bounded_mean": bool(getattr(policy, "bounded_mean", False))}  # fmt: skip
    tmp = path.with_suffix(".tmp")
    torch.save(payload, tmp)
    os.replace(tmp, path)  # a reader never sees half a file
    record_checksum(path)


def build_policy(network: str, bounded_mean: bool = False) -> DrlVoPolicy:
    """An untrained SB3 actor-critic policy with DRL-VO's spaces and heads."""
    return DrlVoPolicy(
        observation_space(),
        spaces.Box(-1.0, 1.0, (2,), np.float32),
        lr_schedule=lambda _: 0.0,
        **policy_kwargs(network, bounded_mean),
    )


def load_policy(path: str | os.PathLike | None = None) -> tuple[Any, dict]:
    """(policy in eval mode, metadata) from a weight file; clear errors if it cannot be used."""
    path = Path(path) if path is not None else DEFAULT_WEIGHTS
    payload = load_weight_file(path, "DRL-VO", DrlVoWeightsError, REGENERATE)
    if not isinstance(payload, dict) or payload.get("format") != FORMAT:
        raise DrlVoWeightsError(f"{path} is not a DRL-VO weight file ({FORMAT}); {REGENERATE}")
    try:
        # Files written before the mean bound existed have no "bounded_mean": unbounded.
        policy = build_policy(str(payload["network"]), payload.get("bounded_mean", False) is True)
        policy.load_state_dict(payload["state_dict"], strict=True)
    except (KeyError, ValueError, RuntimeError) as exc:
        raise DrlVoWeightsError(
            f"DRL-VO weight file {path} does not fit the network "
            f"({' '.join(str(exc).split()[:24])} ...); {REGENERATE}"
        ) from exc
    policy.set_training_mode(False)
    meta = dict(payload.get("meta", {}), network=payload["network"])
    return policy, {**meta, "bounded_mean": policy.bounded_mean}
