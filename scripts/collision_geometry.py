"""Where a planner's pedestrian collisions come from: who was moving, and from which side.

    python scripts/collision_geometry.py --planner crowdsurfer --world lobby --peds 35 --trials 30

Drives `--trials` random start/goal trials (env seeds `--seed` onwards; an env episode ends at
the first collision) and, for each pedestrian collision, looks at the control step before the
contact: the bearing of the pedestrian that was hit, in the robot frame (front within 45°,
side, behind beyond 135°), the robot's speed, and how fast each of the two was closing the gap.
Prints the shares and medians.
"""

from __future__ import annotations

import argparse
import math

import numpy as np

from crowdnav_bench.envs.crowd_nav_env import CrowdNavEnv
from crowdnav_bench.planning import make_planner


def contact_geometry(sim) -> dict[str, float]:
    """The pedestrian nearest the robot: bearing (deg, robot frame), and the speeds (m/s) at
    which the pedestrian and the robot close the distance between them."""
    robot = sim.robot
    offsets = sim.ped_pos - [robot.x, robot.y]
    k = int(np.argmin(np.hypot(*offsets.T)))
    toward = offsets[k] / np.linalg.norm(offsets[k])
    angle = math.atan2(offsets[k, 1], offsets[k, 0]) - robot.yaw
    return {
        "bearing": math.degrees(math.remainder(angle, 2 * math.pi)),
        "robot_speed": robot.v,
        "pedestrian_closing": float(-sim.ped_vel[k] @ toward),
        "robot_closing": float(robot.world_velocity @ toward),
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--planner", default="crowdsurfer")
    parser.add_argument("--world", default="lobby")
    parser.add_argument("--peds", type=int, default=35)
    parser.add_argument("--trials", type=int, default=30)
    parser.add_argument("--seed", type=int, default=500)
    args = parser.parse_args()

    planner = make_planner(args.planner)
    # Each planner runs at its own control period (DRL-VO refuses any but its 20 Hz).
    env = CrowdNavEnv(
        world=args.world, num_pedestrians=args.peds, control_period=float(planner.control_period)
    )
    hits, outcomes = [], []
    for trial in range(args.trials):
        obs, _ = env.reset(seed=args.seed + trial)
        planner.reset({**env.env_info(), "seed": trial})
        while True:
            before = contact_geometry(env.sim) if len(env.sim.ped_pos) else None
            obs, _, terminated, truncated, info = env.step(planner.act(obs))
            if info["pedestrian_collision"] and before is not None:
                hits.append(before)
            if terminated or truncated:
                outcomes.append(info["outcome"])
                break
    print(f"{args.planner}, {args.world}, {args.peds} pedestrians, {args.trials} trials:",
          {o: outcomes.count(o) for o in sorted(set(outcomes))})  # fmt: skip
    if not hits:
        return
    b = np.abs([h["bearing"] for h in hits])
    v = np.array([h["robot_speed"] for h in hits])
    ped = np.array([h["pedestrian_closing"] for h in hits])
    rob = np.array([h["robot_closing"] for h in hits])
    print(
        f"{len(hits)} pedestrian collisions; pedestrian in front {np.mean(b < 45):.2f}, "
        f"at the side {np.mean((b >= 45) & (b <= 135)):.2f}, behind {np.mean(b > 135):.2f}"
    )
    print(f"robot speed: median {np.median(v):.2f} m/s, below 0.1 m/s in {np.mean(v < 0.1):.2f}")
    print(
        f"closing speed: pedestrian median {np.median(ped):.2f}, robot median "
        f"{np.median(rob):.2f} m/s; the pedestrian closes faster in {np.mean(ped > rob):.2f}"
    )


if __name__ == "__main__":
    main()
