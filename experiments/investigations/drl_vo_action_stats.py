"""Where a DRL-VO policy's speed mean sits: inside the action box, or past full speed.

    python experiments/investigations/drl_vo_action_stats.py baselines/drl_vo/weights/drl_vo.pt \\
        other.pt --episodes 8

Drives each weight file deterministically through the first `--episodes` trials of the
training validation chain (first reset seeded with `--seed`, default 6000, the held-out chain)
and prints, over every step, how the Gaussian's speed mean a0 is spread (a0 = 1 is full speed,
0 is 0.5 m/s, -1 standstill). With an unbounded mean, a0 > 1 means every sampled action clips
to full speed: there PPO no longer tries anything slower.
"""

from __future__ import annotations

import argparse

import numpy as np

from crowdnav_bench.baselines.drl_vo.planner import DrlVoPlanner
from crowdnav_bench.baselines.drl_vo.settings import TrainSettings
from crowdnav_bench.baselines.drl_vo.training_env import make_raw_env


def speed_means(path: str, episodes: int, seed: int) -> np.ndarray:
    """The policy's speed mean a0 at every step of the chain's first `episodes` trials."""
    env = make_raw_env(TrainSettings())
    planner, means = DrlVoPlanner(weights=path), []
    for i in range(episodes):
        obs, _ = env.reset(seed=seed) if i == 0 else env.reset()
        planner.reset({**env.unwrapped.env_info(), "seed": i})
        while True:
            command = planner.act(obs)
            means.append(float(planner.debug["policy_mean"][0]))
            obs, _, terminated, truncated, _ = env.step(command)
            if terminated or truncated:
                break
    return np.asarray(means)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("weights", nargs="+")
    parser.add_argument("--episodes", type=int, default=8)
    parser.add_argument("--seed", type=int, default=6000)
    args = parser.parse_args()
    for path in args.weights:
        a0 = speed_means(path, args.episodes, args.seed)
        p10, p50, p90 = np.percentile(a0, [10, 50, 90])
        print(
            f"{path}: {len(a0)} steps; speed mean past full speed (a0 > 1) in {np.mean(a0 > 1):.2f}"
            f", below 0.5 m/s (a0 < 0) in {np.mean(a0 < 0):.2f}; median {p50:.2f}, "
            f"10th-90th percentile {p10:.2f} to {p90:.2f}"
        )


if __name__ == "__main__":
    main()
