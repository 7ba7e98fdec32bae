"""Per-step planning time of this checkout against an older revision, measured in one run.

    python benchmarks/bench_planner_ab.py --old-rev c98a78b [--rounds 3] [--steps 40]

The older revision is exported (git archive, ab_sites.py) and installed into a folder of its own
under the system temp dir, once. Each round then runs one child process per code version, old and
new in alternating order, and each child times `act` on the same scenes (bench_priest.py's corridor
with 100 static points and 10 pedestrians), one thread, after untimed warm-up steps. Medians
over the rounds, and the ratio new / old, are printed: on a loaded machine only the ratio means
much. Planners: PRIEST at 50 x 2 and 110 x 12, CrowdSurfer, DRL-VO.
"""

from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ[_var] = "1"  # before numpy: BLAS starts single-threaded

import argparse  # noqa: E402
import json  # noqa: E402
import subprocess  # noqa: E402
import sys  # noqa: E402
import tempfile  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402

HERE = Path(__file__).resolve().parent
REPO = HERE.parent
sys.path.insert(0, str(HERE))
from ab_sites import install_old  # noqa: E402

CASES = ("priest 50x2", "priest 110x12", "crowdsurfer", "drl_vo")


def make(case: str):
    from crowdnav_bench.planning import make_planner

    if case.startswith("priest"):
        samples, iterations = (int(v) for v in case.split()[1].split("x"))
        return make_planner("priest", num_samples=samples, iterations=iterations)
    return make_planner(case)


def child(steps: int) -> None:
    """Time every case on this interpreter's crowdnav_bench; print one JSON line."""
    sys.path.insert(0, str(HERE))
    import torch
    from bench_priest import make_scene

    torch.set_num_threads(1)
    from crowdnav_bench.envs.crowd_nav_env import CrowdNavEnv

    medians = {}
    for case in CASES:
        planner = make(case)
        env = CrowdNavEnv("lobby", num_pedestrians=0, control_period=planner.control_period)
        planner.reset({**env.env_info(), "seed": 0})
        times = []
        for k in range(steps + 5):
            obs = make_scene(k)
            t0 = time.perf_counter()
            planner.act(obs)
            if k >= 5:  # the first steps compile or load numba kernels
                times.append(time.perf_counter() - t0)
        medians[case] = 1e3 * float(np.median(times))
    print(json.dumps(medians))


def run_child(steps: int, site: Path | None) -> dict[str, float]:
    env = dict(os.environ)
    if site is not None:
        env["PYTHONPATH"] = str(site)
    command = [sys.executable, __file__, "--child", "--steps", str(steps)]
    out = subprocess.run(command, env=env, check=True, capture_output=True, text=True,
                         cwd=tempfile.gettempdir())  # fmt: skip
    return json.loads(out.stdout.strip().splitlines()[-1])


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--old-rev", help="git revision to compare against")
    p.add_argument("--rounds", type=int, default=3)
    p.add_argument("--steps", type=int, default=40)
    p.add_argument("--child", action="store_true", help=argparse.SUPPRESS)
    args = p.parse_args()
    if args.child:
        return child(args.steps)
    if not args.old_rev:
        p.error("--old-rev is required")
    old_site = install_old(args.old_rev)
    runs: dict[str, list[dict]] = {"old": [], "new": []}
    for r in range(args.rounds):
        for which in ("old", "new") if r % 2 == 0 else ("new", "old"):
            runs[which].append(run_child(args.steps, old_site if which == "old" else None))
            print(f"round {r + 1}, {which}: {runs[which][-1]}", file=sys.stderr)
    load = os.getloadavg()[0]
    print(f"ms per act, median of {args.rounds} rounds x {args.steps} steps, one thread, "
          f"old = {args.old_rev}, load average {load:.1f}:")  # fmt: skip
    for case in CASES:
        old = float(np.median([m[case] for m in runs["old"]]))
        new = float(np.median([m[case] for m in runs["new"]]))
        print(f"  {case:14s} old {old:7.2f}  new {new:7.2f}  new/old {new / old:5.2f}")


if __name__ == "__main__":
    main()
