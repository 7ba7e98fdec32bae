"""The PPO learning curve: one CSV row per update, trimmed on resume, and its PNG."""

from __future__ import annotations

import csv
import os
from pathlib import Path

import numpy as np

CURVE_FIELDS = (
    "timesteps", "wall_s", "episodes", "success_rate", "collision_rate", "timeout_rate",
    "mean_reward", "mean_length", "steps_per_s",
)  # fmt: skip


def truncate_curve(path: Path, timesteps: int) -> None:
    """Drop curve rows past the checkpoint being resumed (steps that were not saved)."""
    if not path.exists():
        return
    with path.open() as f:
        rows = [r for r in csv.DictReader(f) if int(r["timesteps"]) <= timesteps]
    with path.open("w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=CURVE_FIELDS)
        writer.writeheader()
        writer.writerows(rows)


def append_curve_row(path: Path, row: dict) -> None:
    new = not path.exists()
    with path.open("a", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=CURVE_FIELDS)
        if new:
            writer.writeheader()
        writer.writerow({k: row[k] for k in CURVE_FIELDS})


def plot_curve(csv_path: Path, png_path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    with csv_path.open() as f:
        rows = list(csv.DictReader(f))
    if not rows:
        return
    t = np.array([float(r["timesteps"]) for r in rows]) / 1e3
    fig, axes = plt.subplots(1, 3, figsize=(13, 3.6))
    for ax, key, label in zip(
        axes, ("success_rate", "mean_reward", "mean_length"),
        ("success rate (last 100 episodes)", "episode reward", "episode length (steps)"),
        strict=True,
    ):  # fmt: skip
        ax.plot(t, [float(r[key]) for r in rows])
        ax.set_xlabel("env steps (thousands)")
        ax.set_title(label)
        ax.grid(alpha=0.3)
    axes[0].set_ylim(0, 1)
    fig.suptitle("DRL-VO PPO in Lobby, 35 pedestrians")
    fig.tight_layout()
    tmp = png_path.with_suffix(".tmp.png")
    fig.savefig(tmp, dpi=90)
    plt.close(fig)
    os.replace(tmp, png_path)
