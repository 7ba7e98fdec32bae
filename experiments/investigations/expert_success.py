"""Robot's-own success of CrowdSurfer's expert candidates on random legs, paired.

    python experiments/investigations/expert_success.py --legs 60 --workers 2
    python experiments/investigations/expert_success.py --legs 40 --planners oracle --every 5 \\
        --prediction-error

Leg i is ``env.reset(seed=seed + i)`` of a fresh env (Lobby, 35 pedestrians, global plan by
default): a new crowd and a random start/goal pair, the same for every planner, so the
planners' outcomes pair leg by leg (exact McNemar test, `crowdnav_bench.eval.stats`). The
planner is reset with ``{"seed": seed + i}``. A leg fails on a robot-caused pedestrian
collision, a static collision or a timeout (the env's ``info["outcome"]``); contacts the
pedestrians cause do not end it. Planners:

* ``oracle``: `PriestOracle` (privileged, the simulator's future of the crowd; its budget is
  ``--samples`` x ``--iterations``, default 240 x 16; ``--wall-brake``: its wall governor);
* ``priest``: plain PRIEST with the ground-truth tracks at constant velocity, at the budget of
  CrowdSurfer's current expert (``--priest-samples`` x ``--priest-iterations``, 160 x 12).

Prints, per planner, the success rate with its Wilson interval, the outcome counts and the
planning time per step (median and mean ms of ``act``, rollout included), then the paired
verdict. ``--prediction-error`` also scores the oracle's predictions: every 10th step, its
predicted world positions of the pedestrians within 3 m are compared with where they actually
were 1, 2 and 4 s later (only for legs still running then).
"""

from __future__ import annotations

import argparse
import json
import os
import time
from concurrent.futures import ProcessPoolExecutor

import numpy as np

HORIZONS = (1.0, 2.0, 4.0)  # s ahead at which --prediction-error compares
NEAR = 3.0  # m: pedestrians this close to the robot are scored


def make_planner(kind: str, args, env):
    if kind == "oracle":
        from crowdnav_bench.planners.priest.oracle import PriestOracle

        return PriestOracle(
            env=env, num_samples=args.samples, iterations=args.iterations,
            robot_motion=args.robot_motion, every=args.every,
            max_pedestrians=args.max_pedestrians, wall_brake=args.wall_brake,
        )  # fmt: skip
    if kind == "priest":
        from crowdnav_bench.planners.priest import PriestPlanner

        return PriestPlanner(num_samples=args.priest_samples, iterations=args.priest_iterations)
    raise ValueError(f"unknown planner {kind!r} (oracle, priest)")


def run_leg(kind: str, leg: int, args) -> dict:
    from threadpoolctl import threadpool_limits

    from crowdnav_bench.envs.crowd_nav_env import CrowdNavEnv

    with threadpool_limits(limits=1):
        env = CrowdNavEnv(world=args.world, num_pedestrians=args.peds, global_plan=True)
        planner = make_planner(kind, args, env)
        seed = args.seed + leg
        obs, info = env.reset(seed=seed)
        planner.reset({"seed": seed})
        times, predictions, actual = [], {}, []
        step = 0
        while True:
            t0 = time.perf_counter()
            cmd = planner.act(obs)
            times.append(time.perf_counter() - t0)
            if args.prediction_error and kind == "oracle" and step % 10 == 0:
                pred = planner.predictor
                horizon_times = np.array(HORIZONS)
                world = pred.predict_world(horizon_times, planner.warm_start())
                rel = env.sim.ped_pos - np.array([env.sim.robot.x, env.sim.robot.y])
                near = np.flatnonzero(np.hypot(rel[:, 0], rel[:, 1]) <= NEAR)
                predictions[step] = (near, world[near])
            obs, _, terminated, truncated, info = env.step(cmd)
            step += 1
            if args.prediction_error and kind == "oracle":
                actual.append(env.sim.ped_pos.copy())
            if terminated or truncated:
                break
    errors = {h: [] for h in HORIZONS}
    dt = env.cfg.control_period
    for start, (near, world) in predictions.items():
        for i, h in enumerate(HORIZONS):
            k = start + round(h / dt) - 1  # actual[k]: positions after step k + 1
            if k < len(actual) and len(near):
                errors[h].extend(np.hypot(*(world[:, i] - actual[k][near]).T).tolist())
    return {
        "planner": kind,
        "leg": leg,
        "outcome": info["outcome"],
        "steps": step,
        "act_s": times,
        "pedestrian_caused_contacts": info["trial_pedestrian_contacts"],
        "prediction_errors": {str(h): v for h, v in errors.items()},
    }


def summarise(kind: str, rows: list[dict], args) -> dict:
    from crowdnav_bench.eval.stats import wilson

    n = len(rows)
    outcomes = [r["outcome"] for r in rows]
    wins = outcomes.count("success")
    lo, hi = wilson(wins, n)
    acts = np.concatenate([r["act_s"] for r in rows]) * 1e3
    summary = {
        "planner": kind,
        "legs": n,
        "successes": wins,
        "success_rate": wins / n,
        "wilson_95": [lo, hi],
        "outcomes": {o: outcomes.count(o) for o in sorted(set(outcomes))},
        "pedestrian_caused_contacts": sum(r["pedestrian_caused_contacts"] for r in rows),
        "steps": int(len(acts)),
        "ms_per_step_median": float(np.median(acts)),
        "ms_per_step_mean": float(np.mean(acts)),
        "ms_per_step_p95": float(np.percentile(acts, 95)),
    }
    if args.prediction_error and kind == "oracle":
        summary["prediction_error_m"] = {}
        for h in HORIZONS:
            e = np.concatenate([r["prediction_errors"][str(h)] for r in rows] + [np.zeros(0)])
            if len(e):
                summary["prediction_error_m"][f"{h:g}s"] = {
                    "n": int(len(e)), "mean": float(e.mean()),
                    "median": float(np.median(e)), "p95": float(np.percentile(e, 95)),
                }  # fmt: skip
    return summary


# What decides a leg's outcome; a stored leg is reused only where all of these match.
LEG_SETTINGS = ("seed", "world", "peds", "samples", "iterations", "robot_motion", "every",
                "max_pedestrians", "wall_brake", "priest_samples", "priest_iterations")  # fmt: skip


def leg_settings(args) -> dict:
    return {k: getattr(args, k) for k in LEG_SETTINGS}


def stored_legs(path: str | None, settings: dict, kinds: list[str], legs: int) -> list[dict]:
    """The legs of `path` (a --jsonl file) run with `settings`, of `kinds`, numbered < `legs`."""
    if not path or not os.path.exists(path):
        return []
    rows = {}
    with open(path) as f:
        for n, line in enumerate(f, 1):
            if not line.strip():
                continue
            try:
                row = json.loads(line)
            except json.JSONDecodeError as e:
                raise SystemExit(f"{path}, line {n}: not a JSON record ({e.msg})") from None
            if row.get("settings") == settings and row["planner"] in kinds and row["leg"] < legs:
                rows[(row["planner"], row["leg"])] = row
    return list(rows.values())


def main(argv: list[str] | None = None) -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--legs", type=int, default=60)
    p.add_argument("--seed", type=int, default=20_000)
    p.add_argument("--world", default="lobby")
    p.add_argument("--peds", type=int, default=35)
    p.add_argument("--planners", default="oracle,priest", help="comma list: oracle, priest")
    p.add_argument("--samples", type=int, default=240, help="oracle samples")
    p.add_argument("--iterations", type=int, default=16, help="oracle CEM iterations")
    p.add_argument("--robot-motion", default="plan", choices=("plan", "parked"))
    p.add_argument("--every", type=int, default=1, help="oracle: planning steps per rollout")
    p.add_argument("--max-pedestrians", type=int, default=20)
    p.add_argument("--wall-brake", action="store_true", help="oracle: the wall governor")
    p.add_argument("--priest-samples", type=int, default=160)
    p.add_argument("--priest-iterations", type=int, default=12)
    p.add_argument("--workers", type=int, default=1)
    p.add_argument("--prediction-error", action="store_true")
    p.add_argument(
        "--jsonl",
        default=None,
        help="append each finished leg's record here; legs already in it (same settings) are"
        " not run again, so an interrupted measurement resumes",
    )
    p.add_argument(
        "--from-jsonl",
        default=None,
        help="summarise the legs (of the first --legs) that every planner finished",
    )
    p.add_argument("--out", default=None, help="write the per-leg records and summary (JSON)")
    args = p.parse_args(argv)
    kinds = [k.strip() for k in args.planners.split(",") if k.strip()]
    t0 = time.perf_counter()
    jobs = [(k, leg) for leg in range(args.legs) for k in kinds]
    rows = []
    if args.from_jsonl:
        with open(args.from_jsonl) as f:
            rows = [json.loads(line) for line in f if line.strip()]
        done = {
            leg
            for leg in range(args.legs)
            if all(any(r["planner"] == k and r["leg"] == leg for r in rows) for k in kinds)
        }
        rows = [r for r in rows if r["leg"] in done and r["planner"] in kinds]
        args.legs_used = sorted(done)
    else:
        settings = leg_settings(args)
        rows = stored_legs(args.jsonl, settings, kinds, args.legs)
        done = {(r["planner"], r["leg"]) for r in rows}
        jobs = [job for job in jobs if job not in done]
        if done:
            print(f"{len(done)} leg(s) read from {args.jsonl}, {len(jobs)} to run", flush=True)
        log = open(args.jsonl, "a") if args.jsonl else None  # noqa: SIM115 - one line per leg
        with ProcessPoolExecutor(max(args.workers, 1)) as pool:
            for row in pool.map(
                run_leg, [k for k, _ in jobs], [leg for _, leg in jobs], [args] * len(jobs)
            ):
                row["settings"] = settings
                rows.append(row)
                print(f"leg {row['leg']:3d} {row['planner']:>7}: {row['outcome']}", flush=True)
                if log:
                    log.write(json.dumps(row) + "\n")
                    log.flush()
        args.legs_used = list(range(args.legs))
    summaries = {k: summarise(k, [r for r in rows if r["planner"] == k], args) for k in kinds}
    for s in summaries.values():
        lo, hi = s["wilson_95"]
        print(f"{s['planner']:>7}: success {s['successes']}/{s['legs']} = {s['success_rate']:.3f}"
              f" (Wilson 95% {lo:.3f}-{hi:.3f}); outcomes {s['outcomes']};"
              f" pedestrian-caused contacts {s['pedestrian_caused_contacts']};"
              f" act median {s['ms_per_step_median']:.1f} ms, mean {s['ms_per_step_mean']:.1f},"
              f" p95 {s['ms_per_step_p95']:.1f} over {s['steps']} steps")  # fmt: skip
        if "prediction_error_m" in s:
            for h, e in s["prediction_error_m"].items():
                print(f"         prediction error {h} ahead (peds within {NEAR:g} m): mean"
                      f" {e['mean']:.3f} m, median {e['median']:.3f}, p95 {e['p95']:.3f}"
                      f" (n = {e['n']})")  # fmt: skip
    paired = None
    if len(kinds) == 2:
        from crowdnav_bench.eval.stats import mcnemar

        a, b = kinds
        by = {(r["planner"], r["leg"]): r["outcome"] == "success" for r in rows}
        pairs = [(by[(a, leg)], by[(b, leg)]) for leg in args.legs_used]
        paired = mcnemar(pairs)
        print(f"paired ({a} vs {b}, {len(pairs)} legs): {a} only {paired['a_only']}, {b} only"
              f" {paired['b_only']}, McNemar p = {paired['p']:.4f}, success difference 95%"
              f" {paired['lo']:+.3f} to {paired['hi']:+.3f}")  # fmt: skip
    print(f"wall time {time.perf_counter() - t0:.0f} s")
    if args.out:
        record = {"args": vars(args), "summaries": summaries, "paired": paired, "legs": rows}
        with open(args.out, "w") as f:
            json.dump(record, f)


if __name__ == "__main__":
    main()
