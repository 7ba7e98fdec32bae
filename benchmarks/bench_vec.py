"""Vectorised env throughput: gym.make_vec(..., "async") over N processes against one process.

    python benchmarks/bench_vec.py [--envs 1,2] [--steps 2000] [--peds 35] [--id CrowdNav-Lobby-v1]

Random actions, autoreset, as in RL training. "one process" is a plain env stepped in this
process (resets included); "async N" is `gym.make_vec(id, num_envs=N, vectorization_mode="async")`
(shared-memory observations, gymnasium's default), counted in env steps summed over the N envs.
The efficiency column is the rate over N times the one-process rate: 1.0 is perfect scaling on N
free cores. Each worker starts with OMP/OpenBLAS/MKL/numba threads at 1 (set here, inherited).
"""

from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS", "NUMBA_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import argparse  # noqa: E402
import time  # noqa: E402

import gymnasium as gym  # noqa: E402

import crowdnav_bench  # noqa: E402, F401  (registers the env ids)


def one_process(env_id: str, peds: int, steps: int, seed: int = 0) -> float:
    env = gym.make(env_id, num_pedestrians=peds)
    env.action_space.seed(seed)
    env.reset(seed=seed)
    for _ in range(50):  # warm-up
        _, _, term, trunc, _ = env.step(env.action_space.sample())
        if term or trunc:
            env.reset()
    t0 = time.perf_counter()
    for _ in range(steps):
        _, _, term, trunc, _ = env.step(env.action_space.sample())
        if term or trunc:
            env.reset()
    rate = steps / (time.perf_counter() - t0)
    env.close()
    return rate


def vectorised(env_id: str, peds: int, n: int, steps: int, seed: int = 0) -> float:
    envs = gym.make_vec(env_id, num_envs=n, vectorization_mode="async", num_pedestrians=peds)
    envs.action_space.seed(seed)
    envs.reset(seed=seed)
    for _ in range(50):  # warm-up: every worker loads the numba kernels
        envs.step(envs.action_space.sample())
    batches = max(1, steps // n)
    t0 = time.perf_counter()
    for _ in range(batches):
        envs.step(envs.action_space.sample())
    rate = batches * n / (time.perf_counter() - t0)
    envs.close()
    return rate


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--id", default="CrowdNav-Lobby-v1")
    p.add_argument("--envs", default="1,2")
    p.add_argument("--steps", type=int, default=2000)
    p.add_argument("--peds", type=int, default=35)
    args = p.parse_args()
    base = one_process(args.id, args.peds, args.steps)
    cores = os.cpu_count()
    load = os.getloadavg()[0]
    print(f"{args.id}, {args.peds} pedestrians, random actions, {args.steps} env steps per run, "
          f"{cores} cores, load average {load:.1f}:")  # fmt: skip
    print(f"  one process  {base:7.0f} env steps/s")
    for n in (int(v) for v in args.envs.split(",")):
        rate = vectorised(args.id, args.peds, n, args.steps)
        print(f"  async {n:<2d}     {rate:7.0f} env steps/s   efficiency {rate / (n * base):4.2f}")


if __name__ == "__main__":
    main()
