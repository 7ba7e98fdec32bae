"""Vectorised env throughput: gym.make_vec(..., "async") over N processes against one process.

    python benchmarks/bench_vec.py [--envs 1,2] [--steps 2000] [--peds 35] [--id CrowdNav-Lobby-v1]
        [--rounds 3] [--configs default,lean] [--no-copy] [--lean-info] [--predrawn]
        [--envs-per-worker K [--parent-share]] [--independent]

Random actions, autoreset, as in RL training. "one process" is a plain env stepped in this
process (resets included); "async N" is `gym.make_vec(id, num_envs=N, vectorization_mode="async")`
(shared-memory observations, gymnasium's default), counted in env steps summed over the N envs.
The efficiency column is the rate over N times the one-process rate of the same env settings: 1.0
is perfect scaling on N free cores. Each worker starts with OMP/OpenBLAS/MKL/numba threads at 1
(set here, inherited).

"parent CPU" is this process's own CPU time (`time.process_time`, user + system) over the timed
loop per vector step: sending the actions, receiving and unpickling the N results, gymnasium's
info merge, the observation copy and the action sampling. The workers cannot step while it runs
(they wait for the next actions), so on N cores it caps the scaling, and unlike the rates it
barely moves with the machine's load. For one process it is the whole env step.

Each configuration is '+'-joined options (``default`` has none; ``lean`` is all three):

* ``no-copy``: ``vector_kwargs={"copy": False}``, the shared-memory observations are returned
  as they are instead of gymnasium's default deep copy (the caller must copy what it keeps).
* ``lean-info``: the env made with ``info_keys=("outcome",)``, so each step pickles and merges
  one info entry instead of twelve.
* ``predrawn``: the random actions are drawn from the same seeded action space before the timed
  loop (the same actions), as a policy's output would arrive, instead of ``action_space.sample()``
  inside it.

``--no-copy`` / ``--lean-info`` / ``--predrawn`` are a shorthand for ``--configs
default,<the given ones>``. All configurations and N are measured in turn in every one of
``--rounds`` rounds (one-process runs too), and each figure is the median over the rounds, so
on a loaded machine a drift in load hits every row alike.

``--envs-per-worker K`` (K > 1) adds, for every N and configuration, a row "batched N×K":
`crowdnav_bench.envs.batched_vector.BatchedAsyncVectorEnv` with N worker processes of K envs
each (N·K envs, one message per worker per vector step), measured the same way; its efficiency
is its rate over N times the one-process rate (N processes on N cores), and its parent CPU is
per vector step of N·K env steps. K = 1 (the default) prints what it printed before.

``--parent-share`` (with K > 1) adds rows "batched (N-1)×K+K": N - 1 worker processes of K envs
and K envs stepped in this process meanwhile (``parent_envs=K``), N processes in all on N cores;
its parent CPU includes stepping those K envs.

``--independent`` adds rows "independent N": N separate processes, each stepping one plain env
as "one process" does, started together, and their rates summed; no vector env, so its
efficiency is the ceiling this machine sets for any of them (N busy processes slowing each
other: shared caches, memory bandwidth, a virtual machine's neighbours).
"""

from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS", "NUMBA_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import argparse  # noqa: E402
import multiprocessing  # noqa: E402
import statistics  # noqa: E402
import time  # noqa: E402

import gymnasium as gym  # noqa: E402

import crowdnav_bench  # noqa: E402, F401  (registers the env ids)
from crowdnav_bench.envs.batched_vector import make_batched_vec  # noqa: E402

OPTIONS = ("no-copy", "lean-info", "predrawn")
LEAN_INFO_KEYS = ("outcome",)
WARMUP = 50  # steps (per env) before timing: every worker loads the numba kernels


def parse_config(name: str) -> frozenset[str]:
    parts = set(name.split("+")) - {"default"}
    if "lean" in parts:
        parts = (parts - {"lean"}) | set(OPTIONS)
    unknown = parts - set(OPTIONS)
    if unknown:
        raise SystemExit(f"unknown option(s) {sorted(unknown)} in config {name!r}; "
                         f"known: default, lean, {', '.join(OPTIONS)}")  # fmt: skip
    return frozenset(parts)


def env_kwargs(peds: int, opts: frozenset[str]) -> dict:
    kwargs = {"num_pedestrians": peds}
    if "lean-info" in opts:
        kwargs["info_keys"] = LEAN_INFO_KEYS
    return kwargs


def one_process(env_id: str, peds: int, steps: int, opts, seed: int = 0):
    """(env steps/s, CPU ms per step) of a plain env in this process."""
    env = gym.make(env_id, **env_kwargs(peds, opts))
    env.action_space.seed(seed)
    env.reset(seed=seed)
    for _ in range(WARMUP):
        _, _, term, trunc, _ = env.step(env.action_space.sample())
        if term or trunc:
            env.reset()
    sample = env.action_space.sample
    actions = [sample() for _ in range(steps)] if "predrawn" in opts else None
    c0, t0 = time.process_time(), time.perf_counter()
    for k in range(steps):
        _, _, term, trunc, _ = env.step(actions[k] if actions is not None else sample())
        if term or trunc:
            env.reset()
    wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    env.close()
    return steps / wall, 1e3 * cpu / steps


def independent(env_id: str, peds: int, n: int, steps: int, opts) -> tuple[float, float]:
    """(summed env steps/s, mean CPU ms per step) of N one-env processes run at once."""
    with multiprocessing.get_context("fork").Pool(n) as pool:
        runs = pool.starmap(one_process, [(env_id, peds, steps, opts)] * n)
    return sum(r[0] for r in runs), statistics.mean(r[1] for r in runs)


def vectorised(env_id: str, peds: int, n: int, steps: int, opts, seed: int = 0, k: int = 0,
               parent: bool = False):  # fmt: skip
    """(env steps/s over the envs, parent CPU ms per vector step) of make_vec async, or with
    k > 0 of N batched workers of k envs each (with `parent`, the first of them this process)."""
    vector_kwargs = {"copy": "no-copy" not in opts, "parent_envs": k if parent else 0}
    if k:
        envs = make_batched_vec(env_id, n * k, k, vector_kwargs, **env_kwargs(peds, opts))
        n = n * k
    else:
        del vector_kwargs["parent_envs"]
        envs = gym.make_vec(
            env_id, num_envs=n, vectorization_mode="async",
            vector_kwargs=vector_kwargs, **env_kwargs(peds, opts),
        )  # fmt: skip
    envs.action_space.seed(seed)
    envs.reset(seed=seed)
    for _ in range(WARMUP):
        envs.step(envs.action_space.sample())
    batches = max(1, steps // n)
    sample = envs.action_space.sample
    actions = [sample() for _ in range(batches)] if "predrawn" in opts else None
    c0, t0 = time.process_time(), time.perf_counter()
    for k in range(batches):
        envs.step(actions[k] if actions is not None else sample())
    wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    envs.close()
    return batches * n / wall, 1e3 * cpu / batches


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--id", default="CrowdNav-Lobby-v1")
    p.add_argument("--envs", default="1,2")
    p.add_argument("--steps", type=int, default=2000)
    p.add_argument("--peds", type=int, default=35)
    p.add_argument("--rounds", type=int, default=3)
    p.add_argument("--configs", help="comma-separated configurations (default: default,lean)")
    p.add_argument("--envs-per-worker", type=int, default=1, metavar="K",
                   help="K > 1: also rows 'batched N×K' (N workers of K envs each)")  # fmt: skip
    p.add_argument("--parent-share", action="store_true",
                   help="with K > 1: rows of N - 1 workers + K envs in this process")  # fmt: skip
    p.add_argument("--independent", action="store_true",
                   help="rows of N separate one-env processes at once (the ceiling)")  # fmt: skip
    for opt in OPTIONS:
        p.add_argument(f"--{opt}", action="store_true", help=f"shorthand: default,{opt}[+...]")
    args = p.parse_args()
    flagged = [opt for opt in OPTIONS if getattr(args, opt.replace("-", "_"))]
    if args.configs and flagged:
        p.error("give --configs or the option flags, not both")
    names = args.configs.split(",") if args.configs else ["default", "+".join(flagged) or "lean"]
    configs = {name: parse_config(name) for name in names}
    ns = [int(v) for v in args.envs.split(",")]
    k = args.envs_per_worker
    if k < 1:
        p.error("--envs-per-worker must be >= 1")
    # one-process runs depend only on the env settings and the action source, not on the copy
    solo_key = {name: opts - {"no-copy"} for name, opts in configs.items()}
    solos = list(dict.fromkeys(solo_key.values()))
    solo = {key: [] for key in solos}
    vec = {(name, n): [] for name in configs for n in ns}
    batched = {(name, n): [] for name in configs for n in ns} if k > 1 else {}
    shared = {(name, n): [] for name in configs for n in ns} if k > 1 and args.parent_share else {}
    alone = {(name, n): [] for name in configs for n in ns} if args.independent else {}
    load0 = os.getloadavg()[0]
    for _ in range(args.rounds):
        for key in solos:
            solo[key].append(one_process(args.id, args.peds, args.steps, key))
        for name, n in alone:
            alone[name, n].append(independent(args.id, args.peds, n, args.steps, configs[name]))
        for name, opts in configs.items():
            for n in ns:
                vec[name, n].append(vectorised(args.id, args.peds, n, args.steps, opts))
                if batched:
                    batched[name, n].append(
                        vectorised(args.id, args.peds, n, args.steps, opts, k=k)
                    )
                if shared:
                    shared[name, n].append(
                        vectorised(args.id, args.peds, n, args.steps, opts, k=k, parent=True)
                    )
    load1 = os.getloadavg()[0]

    def med(runs, i):
        return statistics.median(r[i] for r in runs)

    print(f"{args.id}, {args.peds} pedestrians, random actions, {args.steps} env steps per run, "
          f"median of {args.rounds} rounds, {os.cpu_count()} cores, "
          f"load average {load0:.1f} at start, {load1:.1f} at end:")  # fmt: skip
    width = max(len(name) for name in names)
    for name in names:
        key = solo_key[name]
        base = med(solo[key], 0)
        print(f"  {name:{width}s}  one process  {base:6.0f} env steps/s   "
              f"CPU {med(solo[key], 1):5.3f} ms/step")  # fmt: skip
        for n in ns if alone else ():
            rate = med(alone[name, n], 0)
            print(f"  {name:{width}s}  independent {n:<2d}{rate:6.0f} env steps/s   "
                  f"efficiency {rate / (n * base):4.2f}   (no vector env)")  # fmt: skip
        for n in ns:
            rate, cpu = med(vec[name, n], 0), med(vec[name, n], 1)
            eff = rate / (n * base)
            print(f"  {name:{width}s}  async {n:<2d}     {rate:6.0f} env steps/s   "
                  f"efficiency {eff:4.2f}   parent CPU {cpu:5.3f} ms/vector step")  # fmt: skip
        rows = [(f"batched {n}×{k}", n, batched) for n in ns if batched]
        rows += [(f"batched {n - 1}×{k}+{k}", n, shared) for n in ns if shared]
        for label, n, runs in rows:
            rate, cpu = med(runs[name, n], 0), med(runs[name, n], 1)
            eff = rate / (n * base)
            print(f"  {name:{width}s}  {label:12s} {rate:6.0f} env steps/s   "
                  f"efficiency {eff:4.2f}   parent CPU {cpu:5.3f} ms/vector step")  # fmt: skip


if __name__ == "__main__":
    main()
