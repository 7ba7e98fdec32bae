"""Env throughput: steps per second in one process, where the time goes, and crowd scaling.

    python benchmarks/bench_env.py [--steps 3000] [--world lobby]

The robot follows the global path (the demo's path follower, not timed) through successive
route goals with the crowd running, as in an evaluation. Only `env.step` is timed; resets between
trials are counted separately. The breakdown uses the simulator's own timers (social force incl.
route bookkeeping, physics incl. pymunk and contact checks, lidar) and times the observation
assembly; "rest" is everything else in `env.step` (reward, path bookkeeping, Python overhead).
"""

from __future__ import annotations

import argparse
import os
import time

os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

from crowdnav_bench.demo import follow_path  # noqa: E402
from crowdnav_bench.envs.crowd_nav_env import CrowdNavEnv  # noqa: E402


def run(world: str, peds: int, steps: int, seed: int = 0) -> dict[str, float]:
    env = CrowdNavEnv(world=world, num_pedestrians=peds)
    route = env.world.route
    s = env.world.robot_start
    obs, _ = env.reset(seed=seed, options={"start": (s.x, s.y, s.yaw), "goal": route[0]})
    for _ in range(20):  # warm-up: numba dispatch, caches
        obs, *_ = env.step(follow_path(obs))
    sim = env.sim
    sim.profile = True
    sim.timings.clear()
    obs_time = 0.0
    observe = env._observation

    def timed_observation():
        nonlocal obs_time
        t0 = time.perf_counter()
        out = observe()
        obs_time += time.perf_counter() - t0
        return out

    env._observation = timed_observation
    step_time, resets, goal = 0.0, 0, 0
    for _ in range(steps):
        action = follow_path(obs)
        t0 = time.perf_counter()
        obs, _, terminated, truncated, info = env.step(action)
        step_time += time.perf_counter() - t0
        if terminated or truncated:
            goal = (goal + 1) % len(route)
            start = None if info["outcome"] == "success" else (*env.goal, 0.0)
            options = {"goal": route[goal], "keep_crowd": True}
            if start is not None:
                options["start"] = start
            obs, _ = env.reset(options=options)
            resets += 1
    lidar = sim.timings["lidar"]
    parts = {
        "social_force": sim.timings["social_force"],
        "physics": sim.timings["physics"],
        "lidar": lidar,
        "observation": obs_time - lidar,
    }
    parts["rest"] = step_time - sum(parts.values())
    out = {f"{k}_us": v / steps * 1e6 for k, v in parts.items()}
    out.update(steps_per_s=steps / step_time, us_per_step=step_time / steps * 1e6, trials=resets)
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=3000)
    parser.add_argument("--world", default="lobby")
    parser.add_argument("--sizes", default="0,15,35,55,100")
    args = parser.parse_args()

    main_run = run(args.world, 55, args.steps)
    print(f"{args.world}, 55 pedestrians, 1080-beam lidar, one process, {args.steps} steps:")
    print(
        f"  {main_run['steps_per_s']:.0f} env steps/s "
        f"({main_run['steps_per_s'] * 0.1:.0f}x real time at the 0.1 s control period), "
        f"{main_run['us_per_step']:.0f} us/step, {main_run['trials']} trials ended"
    )
    print("  breakdown per step:")
    for part in ("social_force", "physics", "lidar", "observation", "rest"):
        us = main_run[f"{part}_us"]
        print(f"    {part:<13} {us:7.0f} us  {100 * us / main_run['us_per_step']:5.1f} %")
    print("  step cost by crowd size:")
    for n in (int(v) for v in args.sizes.split(",")):
        r = run(args.world, n, max(500, args.steps // 3))
        print(
            f"    {n:>4} pedestrians: {r['us_per_step']:7.0f} us/step"
            f"  {r['steps_per_s']:6.0f} steps/s  (social force {r['social_force_us']:.0f} us)"
        )


if __name__ == "__main__":
    main()
