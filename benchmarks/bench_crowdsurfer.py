"""Planning latency of CrowdSurfer per control step on one CPU thread, stage by stage.

    python benchmarks/bench_crowdsurfer.py [--steps 100] [--samples 50] [--weights PATH]
    python benchmarks/bench_crowdsurfer.py --latents 2,4,8     # sampling cost against L
    python benchmarks/bench_crowdsurfer.py --old-rev cbccce6   # act, old PRIEST against new

Scene: the PRIEST benchmark's corridor (100 static points after downsampling, 10 tracked
pedestrians), a fresh random variant every step. Stages: features + perception net, the
PixelCNN's autoregressive sampling of ``--samples`` index sequences, VQ-VAE decoding, and the 2
PRIEST iterations from the decoded population. The networks run on the planner's
kernel-independent float64 path (planners/crowdsurfer/inference.py). Prints median and p95 of
each and of the total. ``--latents`` instead times sampling + decoding alone for networks of
the shipped sizes with L latent codes each (untrained weights: the cost depends on them only
through how many drawn prefixes coincide). ``--old-rev`` times whole `act` calls of two
planners on the same scenes, alternating step by step in one process: this checkout's, and one
whose PRIEST is that revision's ``planners/priest`` (bench_priest.old_priest); the networks
are the same. Their outputs are compared bit for bit too.
"""

from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS", "NUMEXPR_NUM_THREADS"):
    os.environ[_var] = "1"  # must precede the numpy import so BLAS starts single-threaded

import argparse  # noqa: E402
import time  # noqa: E402

import numpy as np  # noqa: E402
import torch  # noqa: E402
from bench_priest import make_scene, old_priest, paired, report  # noqa: E402

from crowdnav_bench.planners.crowdsurfer.inference import ExactDecoder, ExactSampler  # noqa: E402
from crowdnav_bench.planners.crowdsurfer.models import (  # noqa: E402
    ConditionalPixelCNN,
    TrajectoryVQVAE,
)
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


def sampling_cost(num_latents: int, samples: int, steps: int) -> np.ndarray:
    torch.manual_seed(0)
    prior = ExactSampler(ConditionalPixelCNN(num_latents=num_latents).eval())
    decoder = ExactDecoder(TrajectoryVQVAE(num_latents).eval())
    rng = np.random.default_rng(0)
    times = []
    for k in range(steps + 3):
        cond = rng.standard_normal(128)
        t0 = time.perf_counter()
        decoder(prior(cond, samples, rng))
        if k >= 3:
            times.append(time.perf_counter() - t0)
    return 1e3 * np.asarray(times)


def compare_old(args: argparse.Namespace) -> None:
    old = old_priest(args.old_rev)

    def make_old() -> CrowdSurferPlanner:
        planner = CrowdSurferPlanner(weights=args.weights, num_samples=args.samples, threads=1)
        p = planner.priest
        planner.priest = old.PriestPlanner(config=p.config)  # the same settings, old code
        return planner

    def make_new() -> CrowdSurferPlanner:
        return CrowdSurferPlanner(weights=args.weights, num_samples=args.samples, threads=1)

    print(
        f"CrowdSurfer act, {args.samples} samples, 2 PRIEST iterations; old = PRIEST of "
        f"{args.old_rev}, new = this checkout's; {args.steps} steps each, alternating"
    )
    report("crowdsurfer act", paired(make_old, make_new, args.steps, args.seed))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=100)
    parser.add_argument("--samples", type=int, default=50)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--weights", default=None, help="weight file (default: the shipped one)")
    parser.add_argument("--latents", default=None, help="comma-separated L values to compare")
    parser.add_argument("--old-rev", help="time act against this revision's planners/priest")
    args = parser.parse_args()
    torch.set_num_threads(1)
    if args.old_rev:
        return compare_old(args)
    if args.latents:
        for num_latents in map(int, args.latents.split(",")):
            ms = sampling_cost(num_latents, args.samples, args.steps)
            med, p95 = np.median(ms), np.percentile(ms, 95)
            print(f"L = {num_latents}: sampling + decoding {args.samples} samples: "
                  f"median {med:6.2f} ms, p95 {p95:6.2f} ms")  # fmt: skip
        return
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
