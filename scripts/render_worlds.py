"""Pictures of the six worlds with their evaluation route and a 55-person crowd.

    python scripts/render_worlds.py [--out docs/images] [--peds 55] [--seconds 20]

Each picture is the env's own top-down render after the crowd has walked for a while: walls and
mapped obstacles dark, unmapped (changed-map) obstacles orange, the 20-goal route in grey with
the robot (red) at its start.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from PIL import Image

from crowdnav_bench.envs.crowd_nav_env import CrowdNavEnv
from crowdnav_bench.world.loader import BUILTIN_WORLDS


def render_world(name: str, peds: int, seconds: float, seed: int = 0) -> Image.Image:
    env = CrowdNavEnv(name, num_pedestrians=peds, changed_map=True, render_mode="rgb_array")
    start = env.world.robot_start
    env.reset(
        seed=seed, options={"start": (start.x, start.y, start.yaw), "goal": env.world.route[0]}
    )
    for _ in range(int(seconds / env.cfg.control_period)):
        env.step((0.0, 0.0))
    env.render()  # builds the renderer and its static layer
    route = [(start.x, start.y), *env.world.route]
    frame = env._renderer.frame(
        env.sim.robot.pose, env.cfg.robot.radius, env.sim.ped_pos, env.cfg.crowd.radius,
        route=route,
    )  # fmt: skip
    return Image.fromarray(frame)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default="docs/images")
    parser.add_argument("--peds", type=int, default=55)
    parser.add_argument("--seconds", type=float, default=20.0)
    args = parser.parse_args()
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    for name in BUILTIN_WORLDS:
        path = out / f"world_{name}.png"
        render_world(name, args.peds, args.seconds).save(path)
        print(f"wrote {path}")


if __name__ == "__main__":
    main()
