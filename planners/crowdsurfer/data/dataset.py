"""Expert shards -> in-memory arrays -> training batches (with the robot-frame mirror)."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..features import MAP_CELL, MAP_RADIUS, MAP_SIZE


@dataclass
class ExpertData:
    occupancy: np.ndarray  # (N, MAP_SIZE**2 / 8) uint8, bit-packed
    pedestrians: np.ndarray  # (N, T, M, F) float32
    heading: np.ndarray  # (N, 5) float32
    coeffs: np.ndarray  # (N, 2, 11) float32, metres, robot frame
    shard: np.ndarray  # (N,) int, shard of each sample

    def __len__(self) -> int:
        return len(self.coeffs)

    def subset(self, idx: np.ndarray) -> ExpertData:
        return ExpertData(*(getattr(self, k)[idx] for k in self.__dataclass_fields__))


# Shard ids of the k-th folder given to `load_shards` start at k x this stride: a multiple of
# `split`'s 10, so each folder keeps its own every-10th validation shards.
FOLDER_STRIDE = 100_000


def load_shards(directories: str | Path) -> ExpertData:
    """The shards of one folder, or of several given as one comma-separated string (say the
    35- and 55-pedestrian collections), in folder then shard order."""
    folders = [Path(d.strip()) for d in str(directories).split(",") if d.strip()]
    if not folders:
        raise FileNotFoundError(f"no data folder named in {str(directories)!r}")
    parts: dict[str, list[np.ndarray]] = {k: [] for k in ExpertData.__dataclass_fields__}
    for k, folder in enumerate(folders):
        paths = sorted(folder.glob("shard_*.npz"))
        if not paths:
            raise FileNotFoundError(
                f"no expert shards (shard_*.npz) in {folder}; collect them with "
                f"`python -m crowdnav_bench.planners.crowdsurfer.data.collect --out {folder}`"
            )
        for path in paths:
            with np.load(path, allow_pickle=False) as data:  # plain arrays only
                n = len(data["coeffs"])
                for key in ("occupancy", "pedestrians", "heading", "coeffs"):
                    parts[key].append(data[key])
            parts["shard"].append(np.full(n, k * FOLDER_STRIDE + int(path.stem.split("_")[1])))
    return ExpertData(**{k: np.concatenate(v) for k, v in parts.items()})


def split(data: ExpertData, val_every: int = 10) -> tuple[ExpertData, ExpertData]:
    """Train / validation by whole shards (every ``val_every``-th), so that the strongly
    correlated neighbouring windows of one drive never sit on both sides."""
    val = data.shard % val_every == 0
    return data.subset(np.flatnonzero(~val)), data.subset(np.flatnonzero(val))


def keep_shard_fraction(data: ExpertData, fraction: float) -> ExpertData:
    """The samples of about ``fraction`` of ``data``'s shards, spread evenly over the shard ids
    (so plain, obstacle and sparse shards keep their shares), for measuring what more data buys.
    The k-th shard (in id order) is kept when ``floor((k + 1) * fraction)`` steps up."""
    if not 0.0 < fraction <= 1.0:
        raise ValueError(f"train_fraction must be in (0, 1], got {fraction!r}")
    shards = np.unique(data.shard)
    k = np.arange(len(shards))
    kept = shards[np.floor((k + 1) * fraction) > np.floor(k * fraction)]
    return data.subset(np.flatnonzero(np.isin(data.shard, kept)))


def _cells(lo: float, hi: float) -> slice:
    """Map rows (robot-frame x) or columns (y) covering [lo, hi) metres."""
    return slice(int(round((lo + MAP_RADIUS) / MAP_CELL)), int(round((hi + MAP_RADIUS) / MAP_CELL)))


def obstacle_ahead(occupancy: np.ndarray, chunk: int = 4096) -> np.ndarray:
    """(N,) bool: something occupies the robot's way 1.5-3.5 m ahead (within 0.3 m of its axis)
    while a band 0.8-1.6 m to at least one side stays clear 1-4 m ahead: an obstacle the expert
    has to pass on one side. ``occupancy`` is bit-packed as in `ExpertData`."""
    out = np.zeros(len(occupancy), bool)
    for i in range(0, len(occupancy), chunk):
        occ = np.unpackbits(occupancy[i : i + chunk], axis=1)[:, : MAP_SIZE * MAP_SIZE]
        occ = occ.reshape(-1, MAP_SIZE, MAP_SIZE).astype(bool)
        way = occ[:, _cells(1.5, 3.5), _cells(-0.3, 0.3)].any(axis=(1, 2))
        left = occ[:, _cells(1.0, 4.0), _cells(0.8, 1.6)].any(axis=(1, 2))
        right = occ[:, _cells(1.0, 4.0), _cells(-1.6, -0.8)].any(axis=(1, 2))
        out[i : i + chunk] = way & ~(left & right)
    return out


def mirror(occupancy, pedestrians, heading, coeffs):
    """The same scene reflected across the robot's x axis (y -> -y): a second valid sample.

    Unpacked occupancy (B, H, W) flips along its y (column) axis; pedestrian y, vy, heading
    y and ω, and the trajectory's y coefficients change sign.
    """
    occupancy = occupancy[:, :, ::-1]
    pedestrians = pedestrians.copy()
    pedestrians[..., 1] *= -1.0
    pedestrians[..., 3] *= -1.0
    heading = heading.copy()
    heading[:, 1] *= -1.0
    heading[:, 4] *= -1.0
    coeffs = coeffs.copy()
    coeffs[:, 1] *= -1.0
    return occupancy, pedestrians, heading, coeffs


def batch_arrays(data: ExpertData, idx: np.ndarray, flip: np.ndarray | None = None):
    """Unpacked float arrays of samples ``idx``; rows where ``flip`` is true are mirrored."""
    occ = np.unpackbits(data.occupancy[idx], axis=1)[:, : MAP_SIZE * MAP_SIZE]
    occ = occ.reshape(-1, MAP_SIZE, MAP_SIZE).astype(np.float32)
    peds, heading, coeffs = data.pedestrians[idx], data.heading[idx], data.coeffs[idx]
    if flip is not None and flip.any():
        m = mirror(occ[flip], peds[flip], heading[flip], coeffs[flip])
        occ, peds, heading, coeffs = occ.copy(), peds.copy(), heading.copy(), coeffs.copy()
        occ[flip], peds[flip], heading[flip], coeffs[flip] = m
    return occ, peds, heading, coeffs
