"""DRL-VO figures: per-step inference latency (one thread) and PPO training throughput.

    python benchmarks/bench_drl_vo.py                  # latency + networks + throughput
    python benchmarks/bench_drl_vo.py --skip-training  # latency and networks only

Latency is the planner's whole ``act`` (preprocessing + network + action scaling) on real
observations of Lobby with 55 pedestrians, after a warm-up; target <= 5 ms median. Throughput
runs the training script's PPO (2 worker envs, no warm start) for a few updates in a temporary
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

from crowdnav_bench.baselines.drl_vo.network import NETWORKS
from crowdnav_bench.baselines.drl_vo.planner import DrlVoPlanner
from crowdnav_bench.baselines.drl_vo.preprocess import DrlVoPreprocessor, observation_space
from crowdnav_bench.baselines.drl_vo.weights import DEFAULT_WEIGHTS, build_policy
from crowdnav_bench.envs.crowd_nav_env import CrowdNavEnv


def percentile(values: list[float], q: float) -> float:
    return float(np.percentile(values, q))


def bench_networks(repeats: int) -> None:
    torch.set_num_threads(1)
    batch = {"image": torch.rand(1, 3, 80, 80) * 2 - 1, "goal": torch.zeros(1, 2)}
    for name, cls in NETWORKS.items():
        net = cls(observation_space()).eval()
        params = sum(p.numel() for p in net.parameters())
        times = []
        with torch.inference_mode():
            for i in range(repeats + 10):
                t = time.perf_counter()
                net(batch)
                if i >= 10:
                    times.append(time.perf_counter() - t)
        print(f"network {name:5s}: {params / 1e6:.3f} M parameters (extractor), forward "
              f"median {statistics.median(times) * 1e3:.2f} ms, p95 "
              f"{percentile(times, 95) * 1e3:.2f} ms (1 thread, batch 1)")  # fmt: skip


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


def bench_training(updates: int) -> None:
    from crowdnav_bench.baselines.drl_vo.train import TrainSettings, train

    with tempfile.TemporaryDirectory() as out:
        s = TrainSettings(warm_start="none", out_dir=out, validate_every=0)
        steps = s.n_steps * s.num_envs * updates
        t = time.perf_counter()
        train(replace(s, total_timesteps=steps))
        wall = time.perf_counter() - t
    print(f"PPO training ({s.num_envs} envs, {s.n_steps * s.num_envs} steps x {s.n_epochs} "
          f"epochs per update, {s.network} network): {steps / wall:.0f} env steps/s "
          f"over {updates} updates, start-up included")  # fmt: skip


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=500)
    parser.add_argument("--updates", type=int, default=3)
    parser.add_argument("--weights", default=None, help=f"default {DEFAULT_WEIGHTS}")
    parser.add_argument("--skip-training", action="store_true")
    args = parser.parse_args()
    bench_networks(100)
    if args.weights is None and not DEFAULT_WEIGHTS.exists():
        from crowdnav_bench.baselines.drl_vo.weights import save_policy_weights

        with tempfile.NamedTemporaryFile(suffix=".pt", delete=False) as f:
            args.weights = f.name  # untrained weights time the same as trained ones
        save_policy_weights(build_policy("light"), args.weights, "light", {})
    bench_latency(args.steps, args.weights)
    if not args.skip_training:
        bench_training(args.updates)


if __name__ == "__main__":
    main()
