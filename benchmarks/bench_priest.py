"""Planning latency of PRIEST per control step on one CPU thread.

    python benchmarks/bench_priest.py [--steps 60] [--seed 0] [--inner 10]
    python benchmarks/bench_priest.py --old-rev cbccce6 [--steps 60]

Scene: a scan with 100 static points left after downsampling (walls on both sides and clutter
ahead) and 10 tracked pedestrians. Prints median and p95 of PriestPlanner.act() wall time for
50 samples x 2 iterations, 110 x 10 (the default) and 110 x 12. The numba kernels are compiled
(or loaded from numba's cache) during the untimed warm-up steps.

With ``--old-rev`` an older revision's ``planners/priest`` is exported (git archive) into a
package of its own under the temp dir and imported beside this checkout's, and both planners
act on the same scenes in one process, old and new alternating step by step (which goes first
alternates too): on a machine shared with other jobs the load then hits both alike, and the
ratio of the medians means something even where the absolute figures drift. Each step's
commands and debug arrays are also compared bit for bit (a mismatch is reported).
"""

from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS", "NUMEXPR_NUM_THREADS"):
    os.environ[_var] = "1"  # must precede the numpy import so BLAS starts single-threaded

import argparse  # noqa: E402
import importlib  # noqa: E402
import subprocess  # noqa: E402
import sys  # noqa: E402
import tempfile  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

import numba  # noqa: E402
import numpy as np  # noqa: E402

from crowdnav_bench.planners.priest import PriestPlanner, downsample_scan  # noqa: E402

try:  # torch is not used by PRIEST, but if it is around it must not add threads either
    import torch

    torch.set_num_threads(1)
except ImportError:  # pragma: no cover
    pass

CASES = ((50, 2, 10.0), (110, 10, 12.0), (110, 12, 60.0))  # samples, iterations, target (ms)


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


def step_times(samples: int, iterations: int, steps: int, seed: int, inner: int) -> np.ndarray:
    """Wall time (ms) of each timed `act`, after three untimed warm-up steps."""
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
    return 1e3 * np.asarray(times)


def measure(
    samples: int, iterations: int, steps: int, seed: int, inner: int
) -> tuple[float, float]:
    ms = step_times(samples, iterations, steps, seed, inner)
    return float(np.median(ms)), float(np.percentile(ms, 95))


def old_priest(rev: str):
    """``planners/priest`` of git revision ``rev`` as a package of its own (``priest_<rev>``,
    exported once under the temp dir, an empty ``__init__`` so nothing is registered twice);
    its modules import each other relatively and ``crowdnav_bench`` (fpmath) as installed."""
    repo = Path(__file__).resolve().parent.parent
    sha = subprocess.run(["git", "-C", str(repo), "rev-parse", "--short=12", rev], check=True,
                         capture_output=True, text=True).stdout.strip()  # fmt: skip
    name = f"priest_{sha}"
    root = Path(tempfile.gettempdir()) / "crowdnav_old_priest"
    package = root / name
    if not (package / "planner.py").exists():
        archive = subprocess.run(
            ["git", "-C", str(repo), "archive", "--format=tar", sha, "planners/priest"],
            check=True,
            capture_output=True,
        ).stdout
        package.mkdir(parents=True, exist_ok=True)  # fmt: skip
        subprocess.run(["tar", "-x", "-C", str(package), "--strip-components=2"],
                       input=archive, check=True)  # fmt: skip
        (package / "__init__.py").write_text("")
    sys.path.insert(0, str(root))
    return importlib.import_module(f"{name}.planner")


def same_bits(a: object, b: object) -> bool:
    if isinstance(a, dict):
        return a.keys() == b.keys() and all(same_bits(a[k], b[k]) for k in a)
    if isinstance(a, tuple):
        return len(a) == len(b) and all(same_bits(x, y) for x, y in zip(a, b, strict=True))
    a, b = np.asarray(a), np.asarray(b)
    return a.dtype == b.dtype and a.shape == b.shape and a.tobytes() == b.tobytes()


def paired(make_old, make_new, steps: int, seed: int, scene=None) -> dict[str, np.ndarray]:
    """Old and new planner on the same scenes, alternating step by step; times in ms and the
    steps where their outputs differ in any bit."""
    scene = scene or make_scene
    planners = {"old": make_old(), "new": make_new()}
    times: dict[str, list[float]] = {"old": [], "new": []}
    differ = []
    for p in planners.values():
        p.reset({"seed": seed})
    for k in range(steps + 3):
        obs = scene(seed + k)
        out = {}
        for which in ("old", "new") if k % 2 == 0 else ("new", "old"):
            t0 = time.perf_counter()
            cmd = planners[which].act(obs)
            dt = time.perf_counter() - t0
            out[which] = (cmd, planners[which].debug)
            if k >= 3:  # first calls warm caches and allocators
                times[which].append(dt)
        if not same_bits(out["old"], out["new"]):
            differ.append(k)
    return {"old": 1e3 * np.asarray(times["old"]), "new": 1e3 * np.asarray(times["new"]),
            "differ": np.asarray(differ)}  # fmt: skip


def report(label: str, got: dict[str, np.ndarray]) -> None:
    old, new = got["old"], got["new"]
    mo, mn = np.median(old), np.median(new)
    same = "identical" if len(got["differ"]) == 0 else f"DIFFERENT at steps {got['differ']}"
    print(
        f"{label}: old median {mo:6.2f} ms (p95 {np.percentile(old, 95):6.2f})  "
        f"new median {mn:6.2f} ms (p95 {np.percentile(new, 95):6.2f})  "
        f"new/old {mn / mo:5.2f}  outputs {same}"
    )


def compare(args: argparse.Namespace) -> None:
    old = old_priest(args.old_rev)
    load = os.getloadavg()[0]
    print(f"old = {args.old_rev} (planners/priest), new = this checkout's installed package; "
          f"{args.steps} steps each, alternating; load average {load:.1f}")  # fmt: skip
    for samples, iterations, target in CASES:
        settings = dict(
            num_samples=samples, iterations=iterations, inner_iterations=args.inner,
            seed=args.seed,
        )  # fmt: skip
        got = paired(lambda s=settings: old.PriestPlanner(**s),
                     lambda s=settings: PriestPlanner(**s), args.steps, args.seed)  # fmt: skip
        report(f"{samples:4d} x {iterations:2d} (target <= {target:2.0f} ms)", got)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=60)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--inner", type=int, default=10, help="inner projection iterations")
    parser.add_argument("--old-rev", help="also time this git revision's planners/priest")
    args = parser.parse_args()
    points = downsample_scan(make_scene(args.seed)["scan"])
    print(
        f"scene: {len(points)} static points, 10 pedestrians, {args.inner} inner iterations; "
        f"numpy {np.__version__}, numba {numba.__version__}, 1 thread"
    )
    if args.old_rev:
        return compare(args)
    for samples, iterations, target in CASES:
        med, p95 = measure(samples, iterations, args.steps, args.seed, args.inner)
        print(
            f"{samples:4d} samples x {iterations:2d} iterations: median {med:6.1f} ms, "
            f"p95 {p95:6.1f} ms (target median <= {target:.0f} ms)"
        )


if __name__ == "__main__":
    main()
