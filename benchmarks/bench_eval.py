"""Evaluator figures: wall time of one 20-goal Lobby run with 55 pedestrians per classical
baseline, and how a sweep's wall time scales with --workers.

    python benchmarks/bench_eval.py [--peds 55] [--world lobby] [--seeds 2]
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

from crowdnav_bench.eval import ResultsStore, RunSpec, expand_sweep, iter_run, run_sweep

BASELINES = ("pure_pursuit", "dwa", "social_force")


def one_run(planner: str, world: str, peds: int) -> tuple[float, dict]:
    began = time.perf_counter()
    record = list(iter_run(RunSpec(planner=planner, world=world, peds=peds, seed=0)))[-1]
    return time.perf_counter() - began, record


def sweep_time(specs: list[RunSpec], workers: int) -> float:
    with tempfile.TemporaryDirectory() as tmp:
        meta = {"options": {}, "versions": {}, "runs": [s.to_dict() for s in specs]}
        began = time.perf_counter()
        run_sweep(specs, ResultsStore(Path(tmp) / "out"), meta, workers=workers, progress=False)
        return time.perf_counter() - began


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--peds", type=int, default=55)
    parser.add_argument("--world", default="lobby")
    parser.add_argument(
        "--seeds", type=int, default=2, help="seeds per planner in the scaling sweep"
    )
    args = parser.parse_args()
    one_run("pure_pursuit", args.world, 0)  # warm numba's cache and the world's static parts
    print(f"one 20-goal run, {args.world}, {args.peds} pedestrians, seed 0 (one process):")
    for planner in BASELINES:
        wall, record = one_run(planner, args.world, args.peds)
        m, t = record["metrics"], record["timing"]
        print(f"  {planner:13s} {wall:6.1f} s wall for {m['sim_time']:6.1f} s simulated, "
              f"success {m['success_rate']:.0%}, act median {t['compute_median_ms']:.2f} ms, "
              f"p95 {t['compute_p95_ms']:.2f} ms")  # fmt: skip
    specs = expand_sweep(BASELINES, [args.world], [args.peds], range(args.seeds))
    print(f"sweep of {len(specs)} runs (3 baselines x {args.seeds} seeds):")
    base = None
    for workers in (1, 2):
        wall = sweep_time(specs, workers)
        base = base or wall
        print(f"  --workers {workers}: {wall:6.1f} s wall, speed-up {base / wall:.2f}x")


if __name__ == "__main__":
    main()
