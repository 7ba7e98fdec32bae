"""`crowdnav-demo`: a short simulated run on the shipped defaults, printed and pictured.

A plain path follower drives the first goals of a world's evaluation route through the crowd,
the crowd running on between goals. It shows the simulator and the env working end to end; the
benchmark's real planners and the 20-goal evaluator live elsewhere.
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from pathlib import Path

import numpy as np


def follow_path(obs: dict, lookahead: float = 1.0, v_max: float = 1.0) -> np.ndarray:
    """Steer at the path point `lookahead` metres ahead; slow down for anything in front."""
    path = obs["path"]
    dist = np.hypot(path[:, 0], path[:, 1])
    ahead = path[min(int(np.searchsorted(dist, lookahead)), len(path) - 1)]
    heading = math.atan2(float(ahead[1]), float(ahead[0]))
    scan = obs["scan"]
    front = scan[len(scan) // 2 - 60 : len(scan) // 2 + 60].min()
    v = v_max * max(0.0, math.cos(heading)) * min(1.0, max(0.0, (front - 0.4) / 1.0))
    return np.array([v, 2.0 * heading], dtype=np.float32)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="crowdnav-demo", description=__doc__.splitlines()[0])
    parser.add_argument("--world", default="lobby")
    parser.add_argument("--peds", type=int, default=55)
    parser.add_argument("--goals", type=int, default=3)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--image", default="out/demo.png", help="where to write the picture")
    args = parser.parse_args(argv)

    from PIL import Image

    from crowdnav_bench.envs.crowd_nav_env import CrowdNavEnv

    env = CrowdNavEnv(world=args.world, num_pedestrians=args.peds, render_mode="rgb_array")
    route = env.world.route[: args.goals]
    start = env.world.robot_start
    print(f"world {env.world.name}: {args.peds} pedestrians, {len(route)} goals, seed {args.seed}")
    obs, _ = env.reset(
        seed=args.seed, options={"start": (start.x, start.y, start.yaw), "goal": route[0]}
    )
    trail, steps, began = [], 0, time.perf_counter()
    restart_at = None
    for i, goal in enumerate(route):
        if i:
            options = {"goal": goal, "keep_crowd": True}
            if restart_at is not None:  # as in the paper: carry on from the missed goal
                options["start"] = restart_at
            obs, _ = env.reset(options=options)
        while True:
            obs, _, terminated, truncated, info = env.step(follow_path(obs))
            trail.append(info["pose"][:2])
            steps += 1
            if terminated or truncated:
                break
        print(
            f"  goal {i + 1} at ({goal[0]:.1f}, {goal[1]:.1f}): {info['outcome']} after "
            f"{info['trial_time']:.1f} s (limit {info['time_limit']:.0f} s)"
        )
        restart_at = None if info["outcome"] == "success" else (goal[0], goal[1], 0.0)
    wall = time.perf_counter() - began
    print(f"{steps} steps = {steps * env.cfg.control_period:.0f} s simulated in {wall:.1f} s wall")
    frame = env.render()
    image = Path(args.image)
    image.parent.mkdir(parents=True, exist_ok=True)
    picture = Image.fromarray(frame)
    _draw_trail(picture, env, np.asarray(trail))
    picture.save(image)
    print(f"wrote {image}")
    return 0


def _draw_trail(picture, env, trail: np.ndarray) -> None:
    from PIL import ImageDraw

    renderer = env._renderer
    if renderer is not None and len(trail) > 1:
        ImageDraw.Draw(picture).line(renderer.px(trail), fill=(220, 40, 40), width=2)


if __name__ == "__main__":
    sys.exit(main())
