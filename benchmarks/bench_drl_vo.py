"""DRL-VO figures: per-step inference latency (one thread) and PPO training throughput.

    python benchmarks/bench_drl_vo.py                  # latency + networks + throughput
    python benchmarks/bench_drl_vo.py --skip-training  # latency and networks only
    python benchmarks/bench_drl_vo.py --skip-latency --update-threads 1,2  # PPO update threads
    python benchmarks/bench_drl_vo.py --skip-latency --vec 2/0/0,8/4/0,8/4/4  # vector envs

Latency is the planner's whole ``act`` (preprocessing + network + action scaling) on real
observations of Lobby with 55 pedestrians, after a warm-up; target <= 5 ms median. Each
network's policy mean is timed on torch (what training runs) and on the planner's
kernel-independent float64 path (`inference.ExactPolicy`, what ``act`` runs). Throughput runs
the training script's PPO (2 worker envs, no warm start) for a few updates in a temporary
directory and reports env steps per second of wall time, updates included.
"""

from __future__ import annotations

import argparse
import statistics
import tempfile
import time
from dataclasses import replace

import numpy as np
import torch

from crowdnav_bench.baselines.drl_vo.inference import ExactPolicy
from crowdnav_bench.baselines.drl_vo.planner import DrlVoPlanner
from crowdnav_bench.baselines.drl_vo.preprocess import DrlVoPreprocessor
from crowdnav_bench.baselines.drl_vo.weights import DEFAULT_WEIGHTS, build_policy
from crowdnav_bench.envs.crowd_nav_env import CrowdNavEnv


def percentile(values: list[float], q: float) -> float:
    return float(np.percentile(values, q))


def median_ms(call, repeats: int, warmup: int = 10) -> tuple[float, float]:
    times = []
    for i in range(repeats + warmup):
        t = time.perf_counter()
        call()
        if i >= warmup:
            times.append(time.perf_counter() - t)
    return statistics.median(times) * 1e3, percentile(times, 95) * 1e3


def bench_networks(repeats: int) -> None:
    """Policy mean (extractor + heads) per network, torch and the exact path."""
    torch.set_num_threads(1)
    image = np.random.default_rng(0).uniform(-1, 1, (3, 80, 80)).astype(np.float32)
    goal = np.zeros(2, np.float32)
    batch = {"image": torch.from_numpy(image)[None], "goal": torch.from_numpy(goal)[None]}
    for name in ("light", "paper"):
        policy = build_policy(name)
        policy.set_training_mode(False)
        params = sum(p.numel() for p in policy.features_extractor.parameters())
        exact = ExactPolicy(policy)
        n = repeats if name == "light" else max(repeats // 10, 3)
        with torch.inference_mode():
            tm, tp = median_ms(lambda p=policy: p._predict(batch, deterministic=True), n)
        em, ep = median_ms(lambda e=exact: e(image, goal), n, warmup=2)
        print(f"network {name:5s}: {params / 1e6:.3f} M parameters (extractor); policy mean "
              f"torch median {tm:.2f} ms (p95 {tp:.2f}), exact float64 median {em:.2f} ms "
              f"(p95 {ep:.2f}) (1 thread, batch 1)")  # fmt: skip


def bench_latency(steps: int, weights: str | None) -> None:
    planner = DrlVoPlanner(weights=weights, threads=1)
    env = CrowdNavEnv("lobby", num_pedestrians=55, control_period=planner.control_period)
    obs, _ = env.reset(seed=0)
    planner.reset({**env.env_info(), "seed": 0})
    prep = DrlVoPreprocessor(env.env_info())
    times, prep_times = [], []
    for i in range(steps + 20):
        t = time.perf_counter()
        action = planner.act(obs)
        dt = time.perf_counter() - t
        t = time.perf_counter()
        prep(obs)
        dp = time.perf_counter() - t
        if i >= 20:
            times.append(dt)
            prep_times.append(dp)
        obs, _, terminated, truncated, _ = env.step(action)
        if terminated or truncated:
            obs, _ = env.reset()
            planner.reset({**env.env_info(), "seed": i})
    median, p95 = statistics.median(times) * 1e3, percentile(times, 95) * 1e3
    prep_median = statistics.median(prep_times) * 1e3
    print(f"planner act (Lobby, 55 peds, {steps} steps, 1 thread): median {median:.2f} ms, "
          f"p95 {p95:.2f} ms; preprocessing alone median {prep_median:.2f} ms")  # fmt: skip


def bench_training(updates: int, update_threads: int, vec: str) -> None:
    """One short PPO run; ``vec`` is "N/K/P": N envs, K per batched worker (0: SB3's
    SubprocVecEnv, one per process), P of them in the training process. Updates stay 4096
    samples (n_steps = 4096 / N)."""
    from crowdnav_bench.baselines.drl_vo.train import TrainSettings, train

    n, k, p = (int(v) for v in vec.split("/"))
    with tempfile.TemporaryDirectory() as out:
        s = TrainSettings(warm_start="none", out_dir=out, validate_every=0,
                          update_threads=update_threads, num_envs=n, n_steps=4096 // n,
                          envs_per_worker=k, parent_envs=p)  # fmt: skip
        steps = s.n_steps * s.num_envs * updates
        t = time.perf_counter()
        train(replace(s, total_timesteps=steps))
        wall = time.perf_counter() - t
    kind = f"batched, {k} per worker, {p} in this process" if k else "SubprocVecEnv"
    print(f"PPO training ({n} envs, {kind}; {s.n_steps * s.num_envs} steps x {s.n_epochs} "
          f"epochs per update, {s.network} network, {update_threads} update thread(s)): "
          f"{steps / wall:.0f} env steps/s over {updates} updates, start-up included")  # fmt: skip


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=500)
    parser.add_argument("--updates", type=int, default=3)
    parser.add_argument("--weights", default=None, help=f"default {DEFAULT_WEIGHTS}")
    parser.add_argument("--skip-training", action="store_true")
    parser.add_argument("--skip-latency", action="store_true")
    parser.add_argument(
        "--update-threads", default="2", help="thread counts for the PPO update, run in turn"
    )
    parser.add_argument("--vec", default="2/0/0",
                        help="comma-separated N/K/P: N envs, K per batched worker (0: SB3's "
                             "SubprocVecEnv), P in the training process")  # fmt: skip
    args = parser.parse_args()
    if not args.skip_latency:
        bench_all_latency(args)
    if not args.skip_training:
        for vec in args.vec.split(","):
            for threads in [int(v) for v in args.update_threads.split(",")]:
                bench_training(args.updates, threads, vec)


def bench_all_latency(args) -> None:
    bench_networks(100)
    if args.weights is None and not DEFAULT_WEIGHTS.exists():
        from crowdnav_bench.baselines.drl_vo.weights import save_policy_weights

        with tempfile.NamedTemporaryFile(suffix=".pt", delete=False) as f:
            args.weights = f.name  # untrained weights time the same as trained ones
        save_policy_weights(build_policy("light"), args.weights, "light", {})
    bench_latency(args.steps, args.weights)


if __name__ == "__main__":
    main()
