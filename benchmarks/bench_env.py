"""Env throughput: reset time, steps per second, where the time goes, and crowd scaling.

    python benchmarks/bench_env.py [--steps 3000] [--world lobby] [--old-rev REV [--rounds 2]]

The robot follows the global path (the demo's path follower, not timed) through successive
route goals with the crowd running, as in an evaluation. Only `env.step` is timed; resets between
trials are counted separately. The breakdown uses the simulator's own timers (social force incl.
route bookkeeping, physics incl. pymunk and contact checks, lidar) and times the observation
assembly; "rest" is everything else in `env.step` (reward, path bookkeeping, Python overhead).
The reset time is the median of random-pair resets (``env.reset()``: new start, goal, crowd
and global plan) at 55 pedestrians, with the default global search and, where the env has
the ``global_search`` argument, with ``"astar"``.

With ``--old-rev`` the older revision is installed beside this working tree (as
ab_sites.py does) and both run in child processes, old and new alternating for
``--rounds`` rounds; the medians and the ratio new / old are printed. On a loaded machine only the
ratio means much.
"""

from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS", "NUMBA_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import argparse  # noqa: E402
import json  # noqa: E402
import subprocess  # noqa: E402
import sys  # noqa: E402
import tempfile  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402

HERE = Path(__file__).resolve().parent
PARTS = ("social_force", "physics", "lidar", "observation", "rest")


def run(world: str, peds: int, steps: int, seed: int = 0) -> dict[str, float]:
    from crowdnav_bench.demo import follow_path
    from crowdnav_bench.envs.crowd_nav_env import CrowdNavEnv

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


def reset_times(world: str, peds: int, resets: int, seed: int = 0, **env_args) -> dict:
    """Median and quartiles (ms) of random-pair resets, after a few untimed ones."""
    from crowdnav_bench.envs.crowd_nav_env import CrowdNavEnv

    env = CrowdNavEnv(world=world, num_pedestrians=peds, **env_args)
    env.reset(seed=seed)
    for _ in range(5):
        env.reset()
    times = []
    for _ in range(resets):
        t0 = time.perf_counter()
        env.reset()
        times.append(time.perf_counter() - t0)
    q1, q2, q3 = np.percentile(np.asarray(times) * 1e3, [25, 50, 75])
    return {"reset_ms": float(q2), "reset_q1_ms": float(q1), "reset_q3_ms": float(q3)}


def measure(world: str, steps: int, sizes: list[int], resets: int) -> dict:
    """Everything the report prints, for this interpreter's crowdnav_bench."""
    import inspect

    from crowdnav_bench.envs.crowd_nav_env import CrowdNavEnv

    out = {
        "main": run(world, 55, steps),
        "reset": reset_times(world, 55, resets),
        "sizes": {str(n): run(world, n, max(500, steps // 3)) for n in sizes},
    }
    if "global_search" in inspect.signature(CrowdNavEnv).parameters:
        out["reset_astar"] = reset_times(world, 55, resets, global_search="astar")
    return out


def run_child(args, site: Path) -> dict:
    env = dict(os.environ, PYTHONPATH=str(site))
    command = [sys.executable, __file__, "--child", "--steps", str(args.steps), "--world",
               args.world, "--sizes", args.sizes, "--resets", str(args.resets)]  # fmt: skip
    out = subprocess.run(command, env=env, check=True, capture_output=True, text=True,
                         cwd=tempfile.gettempdir())  # fmt: skip
    return json.loads(out.stdout.strip().splitlines()[-1])


def median_of(runs: list[dict], *keys: str) -> float:
    values = []
    for r in runs:
        for k in keys:
            r = r[k]
        values.append(r)
    return float(np.median(values))


def report(args, new: list[dict], old: list[dict] | None) -> None:
    load = os.getloadavg()[0]
    tag = f", median of {len(new)} runs each, old = {args.old_rev}" if old else ""
    print(f"{args.world}, 55 pedestrians, 1080-beam lidar, one process, {args.steps} steps"
          f"{tag}, load average {load:.1f}:")  # fmt: skip

    def line(label: str, *keys: str, fmt: str = "{:7.0f}", unit: str = "") -> None:
        if keys[0] not in new[0]:
            return
        value = median_of(new, *keys)
        text = f"  {label:<26s}{fmt.format(value)}{unit}"
        if old and keys[0] in old[0]:
            before = median_of(old, *keys)
            text += f"   old {fmt.format(before)}{unit}   new/old {value / before:5.2f}"
        print(text)

    line("env steps/s", "main", "steps_per_s")
    line("us/step", "main", "us_per_step")
    line("reset (random pair), ms", "reset", "reset_ms", fmt="{:7.1f}")
    line("  with global_search=astar", "reset_astar", "reset_ms", fmt="{:7.1f}")
    print("  breakdown per step (us):")
    for part in PARTS:
        line(f"  {part}", "main", f"{part}_us")
    print("  step cost by crowd size (us/step):")
    for n in args.sizes.split(","):
        line(f"  {int(n):4d} pedestrians", "sizes", n, "us_per_step")
    print(f"  trials ended in the main run: {new[-1]['main']['trials']}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=3000)
    parser.add_argument("--world", default="lobby")
    parser.add_argument("--sizes", default="0,15,35,55,100,150,200")
    parser.add_argument("--resets", type=int, default=60)
    parser.add_argument("--old-rev", help="git revision to compare against, in the same run")
    parser.add_argument("--rounds", type=int, default=2)
    parser.add_argument("--child", action="store_true", help=argparse.SUPPRESS)
    args = parser.parse_args()
    sizes = [int(v) for v in args.sizes.split(",")]
    if args.child:
        print(json.dumps(measure(args.world, args.steps, sizes, args.resets)))
        return
    if not args.old_rev:
        report(args, [measure(args.world, args.steps, sizes, args.resets)], None)
        return
    sys.path.insert(0, str(HERE))
    from ab_sites import install_old, install_tree

    sites = {"old": install_old(args.old_rev), "new": install_tree()}
    runs: dict[str, list[dict]] = {"old": [], "new": []}
    for r in range(args.rounds):
        for which in ("old", "new") if r % 2 == 0 else ("new", "old"):
            runs[which].append(run_child(args, sites[which]))
            main_run = runs[which][-1]["main"]
            print(f"round {r + 1}, {which}: {main_run['steps_per_s']:.0f} steps/s, reset "
                  f"{runs[which][-1]['reset']['reset_ms']:.1f} ms", file=sys.stderr)  # fmt: skip
    report(args, runs["new"], runs["old"])


if __name__ == "__main__":
    main()
