"""Planning latency of CrowdSurfer per control step on one CPU thread, stage by stage.

    python benchmarks/bench_crowdsurfer.py [--steps 100] [--samples 50] [--weights PATH]

Scene: the PRIEST benchmark's corridor (100 static points after downsampling, 10 tracked
pedestrians), a fresh random variant every step. Stages: features + perception net, the
PixelCNN's autoregressive sampling of ``--samples`` index sequences, VQ-VAE decoding, and the 2
PRIEST iterations from the decoded population. Prints median and p95 of each and of the total.
"""

from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS", "NUMEXPR_NUM_THREADS"):
    os.environ[_var] = "1"  # must precede the numpy import so BLAS starts single-threaded

import argparse  # noqa: E402
import time  # noqa: E402

import numpy as np  # noqa: E402
import torch  # noqa: E402
from bench_priest import make_scene  # noqa: E402

from crowdnav_bench.planners.crowdsurfer.planner import CrowdSurferPlanner  # noqa: E402
from crowdnav_bench.planners.priest import downsample_scan  # noqa: E402

STAGES = ("perception", "sampling", "decode", "priest")


def measure(planner: CrowdSurferPlanner, steps: int, seed: int) -> dict[str, np.ndarray]:
    times = {k: [] for k in (*STAGES, "total")}
    planner.reset({"seed": seed})
    for k in range(steps + 3):
        obs = make_scene(seed + k)
        t = [time.perf_counter()]
        cond = planner.condition(obs)
        t.append(time.perf_counter())
        idx = planner.sample_indices(cond)
        t.append(time.perf_counter())
        coeffs = planner.decode(idx)
        t.append(time.perf_counter())
        planner.refine(obs, coeffs)
        t.append(time.perf_counter())
        if k >= 3:  # first calls compile numba kernels and warm allocators
            for name, a, b in zip(STAGES, t[:-1], t[1:], strict=True):
                times[name].append(b - a)
            times["total"].append(t[-1] - t[0])
    return {k: 1e3 * np.asarray(v) for k, v in times.items()}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=100)
    parser.add_argument("--samples", type=int, default=50)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--weights", default=None, help="weight file (default: the shipped one)")
    args = parser.parse_args()
    planner = CrowdSurferPlanner(weights=args.weights, num_samples=args.samples, threads=1)
    points = downsample_scan(make_scene(args.seed)["scan"])
    print(
        f"scene: {len(points)} static points, 10 pedestrians; {args.samples} samples, "
        f"L = {planner.prior.num_latents} latents, 2 PRIEST iterations; "
        f"torch {torch.__version__}, {torch.get_num_threads()} thread"
    )
    times = measure(planner, args.steps, args.seed)
    for name, ms in times.items():
        print(f"{name:>10}: median {np.median(ms):6.2f} ms, p95 {np.percentile(ms, 95):6.2f} ms")
    print(f"target: total median <= 25 ms ({args.steps} steps)")


if __name__ == "__main__":
    main()
