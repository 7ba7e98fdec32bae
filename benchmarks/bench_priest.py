"""Planning latency of PRIEST per control step on one CPU thread.

    python benchmarks/bench_priest.py [--steps 60] [--seed 0] [--inner 10]

Scene: a scan with 100 static points left after downsampling (walls on both sides and clutter
ahead) and 10 tracked pedestrians. Prints median and p95 of PriestPlanner.act() wall time for
50 samples x 2 iterations and 110 samples x 12 iterations. The numba kernels are compiled (or
loaded from numba's cache) during the untimed warm-up steps.
"""

from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS", "NUMEXPR_NUM_THREADS"):
    os.environ[_var] = "1"  # must precede the numpy import so BLAS starts single-threaded

import argparse  # noqa: E402
import time  # noqa: E402

import numba  # noqa: E402
import numpy as np  # noqa: E402

from crowdnav_bench.planners.priest import PriestPlanner, downsample_scan  # noqa: E402

try:  # torch is not used by PRIEST, but if it is around it must not add threads either
    import torch

    torch.set_num_threads(1)
except ImportError:  # pragma: no cover
    pass


def make_scene(seed: int) -> dict[str, np.ndarray]:
    """Corridor 3.2 m wide with boxes ahead, 10 pedestrians crossing and oncoming."""
    rng = np.random.default_rng(seed)
    n = 1080
    angles = -0.75 * np.pi + np.arange(n) * (1.5 * np.pi / n)
    with np.errstate(divide="ignore"):
        side = np.where(np.sin(angles) > 0, 1.6 / np.sin(angles), -1.6 / np.sin(angles))
    scan = np.where(side > 0, side, 30.0)
    ahead = np.abs(angles) < 0.5
    scan[ahead] = np.minimum(scan[ahead], 4.5 + 0.5 * np.cos(7 * angles[ahead]))
    scan = np.clip(scan + rng.normal(0, 0.01, n), 0.1, 30.0).astype(np.float32)
    peds = np.zeros((20, 4), np.float32)
    peds[:10, 0] = rng.uniform(0.8, 5.0, 10)
    peds[:10, 1] = rng.uniform(-1.4, 1.4, 10)
    peds[:10, 2:] = rng.normal(0, 0.6, (10, 2))
    order = np.argsort(np.hypot(peds[:10, 0], peds[:10, 1]))
    peds[:10] = peds[:10][order]
    mask = np.zeros(20, np.float32)
    mask[:10] = 1
    goal = np.array([8.0, 0.0], np.float32)
    path = np.stack([np.minimum(np.arange(1, 41) * 0.25, 8.0), np.zeros(40)], axis=1)
    return dict(
        scan=scan,
        pedestrians=peds,
        pedestrians_mask=mask,
        goal=goal,
        path=path.astype(np.float32),
        velocity=np.array([0.6, 0.1], np.float32),
    )


def measure(
    samples: int, iterations: int, steps: int, seed: int, inner: int
) -> tuple[float, float]:
    planner = PriestPlanner(
        num_samples=samples, iterations=iterations, inner_iterations=inner, seed=seed
    )
    times = []
    for k in range(steps + 3):
        obs = make_scene(seed + k)
        t0 = time.perf_counter()
        planner.act(obs)
        if k >= 3:  # first calls warm caches and allocators
            times.append(time.perf_counter() - t0)
    ms = 1e3 * np.asarray(times)
    return float(np.median(ms)), float(np.percentile(ms, 95))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=60)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--inner", type=int, default=10, help="inner projection iterations")
    args = parser.parse_args()
    points = downsample_scan(make_scene(args.seed)["scan"])
    print(
        f"scene: {len(points)} static points, 10 pedestrians, {args.inner} inner iterations; "
        f"numpy {np.__version__}, numba {numba.__version__}, 1 thread"
    )
    for samples, iterations, target in ((50, 2, 10.0), (110, 12, 60.0)):
        med, p95 = measure(samples, iterations, args.steps, args.seed, args.inner)
        print(
            f"{samples:4d} samples x {iterations:2d} iterations: median {med:6.1f} ms, "
            f"p95 {p95:6.1f} ms (target median <= {target:.0f} ms)"
        )


if __name__ == "__main__":
    main()
