"""Where a planner's pedestrian contacts come from: who caused them, from which side, how fast.

    python experiments/investigations/collision_geometry.py --planner crowdsurfer --world lobby \\
        --peds 35 --trials 30

Drives `--trials` random start/goal trials (env seeds `--seed` onwards; an episode ends at the
robot's own collision, goes on through contacts pedestrians cause) and reads every contact the
env measured at its first substep (`info["contacts"]`, crowdnav_bench.sim.contacts): its cause,
the bearing of the pedestrian in the robot frame (front within 45 deg, side, behind beyond 135),
the robot's speed, and how fast each of the two was closing the gap. Prints the shares and
medians per cause. `--sim-option KEY=VALUE` sets simulator settings (crowd.robot_reaction=...).
"""

from __future__ import annotations

import argparse
import json

import numpy as np

from crowdnav_bench.envs.crowd_nav_env import CrowdNavEnv
from crowdnav_bench.eval.cli import UsageError, parse_sim_options
from crowdnav_bench.planning import make_planner


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--planner", default="crowdsurfer")
    parser.add_argument("--world", default="lobby")
    parser.add_argument("--peds", type=int, default=35)
    parser.add_argument("--trials", type=int, default=30)
    parser.add_argument("--seed", type=int, default=500)
    parser.add_argument("--sim-option", action="append", default=[], metavar="KEY=VALUE")
    args = parser.parse_args()

    try:
        sim = parse_sim_options(args.sim_option)
    except UsageError as exc:
        parser.error(str(exc))
    planner = make_planner(args.planner)
    # Each planner runs at its own control period (DRL-VO refuses any but its 20 Hz).
    env = CrowdNavEnv(world=args.world, num_pedestrians=args.peds, sim_config=sim or None,
                      control_period=float(planner.control_period))  # fmt: skip
    contacts, outcomes = [], []
    for trial in range(args.trials):
        obs, _ = env.reset(seed=args.seed + trial)
        planner.reset({**env.env_info(), "seed": trial})
        while True:
            obs, _, terminated, truncated, info = env.step(planner.act(obs))
            contacts += info["contacts"]
            if terminated or truncated:
                outcomes.append(info["outcome"])
                break
    print(f"{args.planner}, {args.world}, {args.peds} pedestrians, {args.trials} trials, "
          f"{json.dumps(sim)}:", {o: outcomes.count(o) for o in sorted(set(outcomes))})  # fmt: skip
    for cause in ("robot", "pedestrian"):
        hits = [c for c in contacts if c["cause"] == cause]
        if not hits:
            print(f"no {cause}-caused contacts")
            continue
        b = np.abs(np.degrees([h["bearing"] for h in hits]))
        v = np.array([h["robot_speed"] for h in hits])
        ped = np.array([h["pedestrian_closing"] for h in hits])
        rob = np.array([h["robot_closing"] for h in hits])
        print(
            f"{len(hits)} {cause}-caused contacts; pedestrian in front {np.mean(b < 45):.2f}, "
            f"at the side {np.mean((b >= 45) & (b <= 135)):.2f}, behind {np.mean(b > 135):.2f}; "
            f"robot speed median {np.median(v):.2f} m/s (below 0.1 in {np.mean(v < 0.1):.2f}); "
            f"closing: pedestrian median {np.median(ped):.2f}, robot {np.median(rob):.2f} m/s"
        )


if __name__ == "__main__":
    main()
