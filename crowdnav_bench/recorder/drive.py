"""Record a short successive-goal run without the evaluator: demos, tests and the benchmark.

`drive` follows the protocol's shape (route goals one after another, the crowd never reset,
after a failure the robot restarts at the goal it missed) and makes the `Recorder` calls in
the order the evaluator makes them, which is what ``crowdnav-eval --record`` produces for a
full run. It records nothing the evaluator would report: use ``crowdnav-eval`` for numbers.

    crowdnav-drive --planner priest --peds 20 --goals 2 runs/demo.rrd

(the same as ``python -m crowdnav_bench.recorder.drive``).
"""

from __future__ import annotations

import argparse
import sys
import time
from collections.abc import Mapping
from typing import Any

from crowdnav_bench.recorder.paths import check_record_path
from crowdnav_bench.recorder.recorder import Recorder


def drive(
    env: Any,
    planner: Any,
    goals: int,
    recorder: Recorder | None = None,
    seed: int = 0,
    run_meta: Mapping[str, Any] | None = None,
) -> list[dict[str, Any]]:
    """Run ``goals`` trials along the world's route; one record per trial."""
    route = env.world.route
    s = env.world.robot_start
    obs, info = env.reset(seed=seed, options={"start": (s.x, s.y, s.yaw), "goal": route[0]})
    records: list[dict[str, Any]] = []
    try:
        if recorder is not None:
            recorder.begin_run(env, run_meta)
        for i in range(goals):
            if i:
                options: dict[str, Any] = {"goal": route[i % len(route)], "keep_crowd": True}
                if not records[-1]["success"]:
                    options["start"] = (*route[(i - 1) % len(route)], float(info["pose"][2]))
                obs, info = env.reset(options=options)
            record, obs, info = _trial(env, planner, obs, info, recorder, seed * 1000 + i, i)
            records.append(record)
    finally:
        if recorder is not None:
            done = [r["success"] for r in records]
            rate = {"success_rate": sum(done) / len(done)} if done else None
            recorder.end_run(rate)
    return records


def _trial(env, planner, obs, info, recorder: Recorder | None, seed: int, index: int):
    planner.reset({**env.env_info(), "seed": seed})
    if recorder is not None:
        recorder.trial_start(env, index)
    while True:
        t0 = time.perf_counter()
        action = planner.act(obs)
        compute = time.perf_counter() - t0
        obs, _, terminated, truncated, info = env.step(action)
        if recorder is not None:
            recorder.log_step(env, obs, info, getattr(planner, "debug", None), compute)
        if terminated or truncated:
            break
    outcome = info["outcome"]
    record = {"outcome": outcome, "success": outcome == "success", "time": info["trial_time"]}
    if recorder is not None:
        recorder.trial_end(index, record)
    return record, obs, info


def main(argv: list[str] | None = None) -> int:
    from crowdnav_bench.envs.crowd_nav_env import CrowdNavEnv
    from crowdnav_bench.planning import make_planner

    p = argparse.ArgumentParser(prog="crowdnav-drive", description=__doc__.splitlines()[0])
    p.add_argument("out", help="recording file (.rrd)")
    p.add_argument("--planner", default="dwa")
    p.add_argument("--world", default="lobby")
    p.add_argument("--peds", type=int, default=20)
    p.add_argument("--goals", type=int, default=1)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--time-limit", type=float, default=None, help="seconds per trial")
    args = p.parse_args(argv)
    try:
        out = check_record_path(args.out)
    except ValueError as exc:
        p.error(str(exc))
    planner = make_planner(args.planner)
    env = CrowdNavEnv(
        args.world,
        num_pedestrians=args.peds,
        control_period=float(planner.control_period),
        time_limit=args.time_limit,
    )
    meta = {"planner": args.planner, "world": args.world, "peds": args.peds, "seed": args.seed}
    meta["run_id"] = f"{args.planner}/{args.world}/p{args.peds}/s{args.seed}"
    records = drive(env, planner, args.goals, Recorder(out), args.seed, meta)
    for i, r in enumerate(records):
        print(f"trial {i}: {r['outcome']} after {r['time']:.1f} s")
    print(f"recording: {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
