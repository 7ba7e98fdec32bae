"""How many pedestrians the observation tracks per step under each perception mode.

Every mode sees the same drive: the planner (pure pursuit by default, which does not read the
tracks, so its path is the same under every mode) runs the same legs, and each step's
``pedestrians_mask`` is counted. Prints the mean tracked per step and its share of ground
truth's. Findings: docs/perception.md, "Who is tracked".

    python experiments/investigations/tracked_people.py [--world lobby] [--peds 55] [--trials 3]
"""

from __future__ import annotations

import argparse

import numpy as np

from crowdnav_bench.envs.crowd_nav_env import CrowdNavEnv
from crowdnav_bench.planning import make_planner

MODES = ("ground_truth", "visible", "noisy", "from_scan")


def tracked_per_step(mode: str, args: argparse.Namespace) -> np.ndarray:
    planner = make_planner(args.planner)
    env = CrowdNavEnv(world=args.world, num_pedestrians=args.peds,
                      sim_config={"perception": {"mode": mode}},
                      control_period=float(planner.control_period))  # fmt: skip
    counts = []
    for trial in range(args.trials):
        obs, _ = env.reset(seed=args.seed + trial)
        planner.reset({**env.env_info(), "seed": trial})
        while True:
            counts.append(int(obs["pedestrians_mask"].sum()))
            obs, _, terminated, truncated, _ = env.step(planner.act(obs))
            if terminated or truncated:
                break
    return np.array(counts)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--planner", default="pure_pursuit")
    parser.add_argument("--world", default="lobby")
    parser.add_argument("--peds", type=int, default=55)
    parser.add_argument("--trials", type=int, default=3)
    parser.add_argument("--seed", type=int, default=700)
    args = parser.parse_args()

    print(f"{args.planner}, {args.world}, {args.peds} pedestrians, {args.trials} legs "
          f"from seed {args.seed}:")  # fmt: skip
    base = None
    for mode in MODES:
        counts = tracked_per_step(mode, args)
        mean = counts.mean()
        base = mean if base is None else base
        print(f"  {mode:12s} {mean:5.1f} tracked per step over {len(counts)} steps "
              f"({mean / base:.2f} of ground truth's), median {np.median(counts):.0f}")  # fmt: skip


if __name__ == "__main__":
    main()
