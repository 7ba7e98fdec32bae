"""Draw CrowdSurfer's prior samples, PRIEST's refinement and the chosen plan on a fixed scene.

    python experiments/investigations/crowdsurfer_diversity.py \\
        [--out docs/images/crowdsurfer_diversity.png]

The scene: a pillar (disc of radius 0.4 m) 2.5 m straight ahead on the way to a goal 7 m
ahead, a wall on each side 3 m away, nobody else (``--pedestrian`` adds one walking towards the
robot on its left). As in the paper's qualitative figure: grey = the PixelCNN's decoded samples,
green = after the PRIEST iterations, red = the trajectory the command follows. Prints how many
prior samples pass the pillar on each side, clear of it, and how many run into it.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from crowdnav_bench.planners.crowdsurfer.planner import CrowdSurferPlanner

PILLAR = np.array([2.5, 0.0])
PILLAR_RADIUS = 0.4
WALL_Y = 3.0


def scene(pedestrian: bool = False) -> dict[str, np.ndarray]:
    """An env-style observation of the scene, robot frame (beam i at -135 deg + i * 0.25 deg)."""
    n = 1080
    angles = -0.75 * np.pi + np.arange(n) * (1.5 * np.pi / n)
    d = np.stack([np.cos(angles), np.sin(angles)], axis=1)
    with np.errstate(divide="ignore", invalid="ignore"):
        wall = np.where(np.abs(d[:, 1]) > 1e-9, WALL_Y / np.abs(d[:, 1]), np.inf)
    # Ray-disc intersection: |t d - c|^2 = r^2, nearest positive root.
    b = d @ PILLAR
    disc = b * b - (PILLAR @ PILLAR - PILLAR_RADIUS**2)
    hit = np.where((disc >= 0) & (b > 0), b - np.sqrt(np.maximum(disc, 0.0)), np.inf)
    scan = np.minimum(np.minimum(wall, hit), 30.0).astype(np.float32)
    peds = np.array([[4.0, 1.2, -0.8, 0.0]] if pedestrian else np.zeros((0, 4)), np.float32)
    path = np.stack([np.linspace(0.25, 7.0, 28), np.zeros(28)], axis=1).astype(np.float32)
    return {
        "scan": scan, "pedestrians": peds, "pedestrians_mask": np.ones(len(peds), np.float32),
        "goal": np.array([7.0, 0.0], np.float32), "path": path,
        "velocity": np.array([0.5, 0.0], np.float32),
    }  # fmt: skip


def sides(prior: np.ndarray) -> tuple[int, int, int]:
    """Prior samples (N, T, 2) that pass the pillar clear of it on its left and on its right,
    and those that touch it."""
    gap = np.linalg.norm(prior - PILLAR, axis=2).min(axis=1)
    through = gap < PILLAR_RADIUS
    y = np.array([np.interp(PILLAR[0], s[:, 0], s[:, 1]) for s in prior])
    reach = prior[:, :, 0].max(axis=1) > PILLAR[0]  # samples that get as far as the pillar
    left, right = reach & ~through & (y > 0), reach & ~through & (y < 0)
    return int(left.sum()), int(right.sum()), int(through.sum())


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default="docs/images/crowdsurfer_diversity.png")
    parser.add_argument("--weights", default=None)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--pedestrian", action="store_true", help="add the oncoming pedestrian")
    parser.add_argument(
        "--independent", action="store_true", help="draw each index independently (public code)"
    )
    args = parser.parse_args()
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    # No warm start: every one of the 50 samples drawn is the learned prior's.
    planner = CrowdSurferPlanner(
        weights=args.weights, warm_start=False, autoregressive=not args.independent
    )
    planner.reset({"seed": args.seed})
    obs = scene(args.pedestrian)
    planner.act(obs)
    d = planner.debug
    left, right, through = sides(d["prior_samples"])
    print(f"prior samples: {left} pass the pillar on the left, {right} on the right, "
          f"{through} run into it (of {len(d['prior_samples'])})")  # fmt: skip

    fig, ax = plt.subplots(figsize=(6, 5))
    ax.add_patch(plt.Circle(PILLAR, PILLAR_RADIUS, color="0.2"))
    for y in (-WALL_Y, WALL_Y):
        ax.axhline(y, color="0.2", lw=3)
    for s in d["prior_samples"]:
        ax.plot(s[:, 0], s[:, 1], color="0.6", lw=0.8)
    for s in d["refined"]:
        ax.plot(s[:, 0], s[:, 1], color="tab:green", lw=0.8, alpha=0.7)
    ax.plot(d["chosen"][:, 0], d["chosen"][:, 1], color="tab:red", lw=2.5)
    for p in obs["pedestrians"]:
        ax.add_patch(plt.Circle(p[:2], 0.3, color="tab:blue"))
        ax.arrow(p[0], p[1], p[2], p[3], width=0.03, color="tab:blue")
    ax.plot(*obs["goal"], "r*", ms=14)
    ax.plot(0, 0, "k^", ms=10)
    ax.set(xlim=(-0.5, 7.5), ylim=(-3.3, 3.3), aspect="equal", xlabel="x (m)", ylabel="y (m)")
    ax.set_title(f"prior (grey: {left} left, {right} right, {through} into the pillar), "
                 "refined (green), chosen (red)", fontsize=9)  # fmt: skip
    Path(args.out).parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(args.out, dpi=110, bbox_inches="tight")
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
