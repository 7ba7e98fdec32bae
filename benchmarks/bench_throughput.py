"""Evaluation and training throughput of this working tree against an older revision, in one run.

    python benchmarks/bench_throughput.py --old-rev e989f2a [--sections planners,training,sweep]
        [--rounds 3] [--steps 300] [--train-steps 3000]
        [--sweep-rounds 2] [--sweep-seeds 1] [--sweep-goals 5] [--sweep-workers 2]

Both versions are installed beside each other (ab_sites.py: the old one exported with ``git
archive`` under the temp dir, this tree installed afresh) and every measurement runs in a child
process of its own, old and new alternating (old first in even rounds, new first in odd ones).
Medians over the rounds and the ratio new / old are printed with the machine's CPU count and
load average at start and end; on a loaded machine only the ratios mean much. Before the timed
rounds each version runs one untimed warm-up child, so numba's on-disk caches are filled and no
timed child compiles. Sections (``--sections``, comma-separated; default all):

* ``planners``: the evaluator's wall time per control step, ``planner.act`` plus ``env.step``
  in one thread (the protocol's ``single_thread``), for PRIEST and for CrowdSurfer in Lobby at 55
  pedestrians with the global plan: the evaluator's env (``protocol.make_env``), reset as a run's
  first trial from ``--seed``, ``--warmup`` untimed steps, then reset again the same way and
  ``--steps`` timed control steps following the route goals; a trial that ends moves to the next
  goal as the protocol does (untimed). Also act's and env.step's own times and act's share.
* ``training``: env steps per second of DRL-VO's training env, the full wrapper stack
  ``training_env.make_env(TrainSettings())`` (Lobby, 35 pedestrians, 20 Hz, the running crowd),
  random actions drawn beforehand, episode resets included; one process, then
  ``make_vec_env`` with ``--vec-workers`` SubprocVecEnv workers.
* ``sweep``: wall time of a reduced Table 1 sweep: experiments/table1_comparison.py's grid and
  variants (DRL-VO and CrowdSurfer; Lobby, Cumberland, Square; 35 and 55 pedestrians; global
  plan and no plan) with ``--sweep-seeds`` seeds of ``--sweep-goals`` goals, each variant one
  ``run_sweep`` over ``--sweep-workers`` processes into a temp results folder, as the script's
  ``run_variant`` does (its stored results under experiments/results/ are not touched). The
  grid comes from this checkout's experiments/ folder for both versions (unchanged since
  e989f2a); the evaluator that runs it is each version's own.

Bit-identity is not this script's job (check_identity.py).
"""

from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS", "NUMBA_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import argparse  # noqa: E402
import json  # noqa: E402
import platform  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402

HERE = Path(__file__).resolve().parent
REPO = HERE.parent
SECTIONS = ("planners", "training", "sweep")
PLANNERS = {"priest": "PRIEST", "crowdsurfer": "CrowdSurfer"}
WORLD, PEDS = "lobby", 55


# ----------------------------------------------------------------------------- child side
def planner_steps(name: str, steps: int, warmup: int, seed: int) -> dict[str, float]:
    """Per-control-step times (ms) of one planner in the evaluator's loop, one thread."""
    from crowdnav_bench.eval import RunSpec, protocol
    from crowdnav_bench.planning import make_planner

    spec = RunSpec(planner=name, world=WORLD, peds=PEDS, seed=seed, global_plan=True)
    planner = make_planner(spec.planner, **spec.settings())
    with protocol.single_thread():
        env = protocol.make_env(spec, float(planner.control_period))
        route = env.world.route
        state = {"trial": 0}

        def first_trial():
            s = env.world.robot_start
            options = {"start": (s.x, s.y, s.yaw), "goal": route[0]}
            obs, _ = env.reset(seed=spec.seed, options=options)
            state["trial"] = 0
            planner.reset({**env.env_info(), "seed": protocol.trial_seed(spec.seed, 0)})
            return obs

        def next_trial(info):  # the protocol's rule: after a failure restart at the missed goal
            i = state["trial"]
            options = {"goal": route[(i + 1) % len(route)], "keep_crowd": True}
            if info["outcome"] != "success":
                options["start"] = (*route[i % len(route)], float(info["pose"][2]))
                protocol.wait_until_clear(env, options["start"])
            obs, _ = env.reset(options=options)
            state["trial"] = i + 1
            planner.reset({**env.env_info(), "seed": protocol.trial_seed(spec.seed, i + 1)})
            return obs

        def drive(n: int) -> tuple[float, float]:
            obs, act_s, step_s = first_trial(), 0.0, 0.0
            for _ in range(n):
                t0 = time.perf_counter()
                action = planner.act(obs)
                t1 = time.perf_counter()
                obs, _, terminated, truncated, info = env.step(np.asarray(action, np.float64))
                t2 = time.perf_counter()
                act_s, step_s = act_s + t1 - t0, step_s + t2 - t1
                if terminated or truncated:
                    obs = next_trial(info)
            return act_s, step_s

        drive(warmup)  # numba dispatch, torch's first calls, caches
        act_s, step_s = drive(steps)
    total = act_s + step_s
    return {
        "ms_per_step": 1e3 * total / steps,
        "act_ms": 1e3 * act_s / steps,
        "env_ms": 1e3 * step_s / steps,
        "act_share": act_s / total,
        "trials_ended": state["trial"],
    }


def training_rate(steps: int, vec_workers: int, seed: int) -> dict:
    """Env steps/s of DRL-VO's training env: one process, then SubprocVecEnv."""
    from dataclasses import replace

    from crowdnav_bench.baselines.drl_vo.settings import TrainSettings
    from crowdnav_bench.baselines.drl_vo.training_env import make_env, make_vec_env

    s = TrainSettings()
    rng = np.random.default_rng(seed)
    env = make_env(s)
    low, high = env.action_space.low, env.action_space.high
    actions = rng.uniform(low, high, (steps + 20, *low.shape)).astype(np.float32)
    env.reset(seed=seed)
    resets = 0
    for k in range(steps + 20):
        if k == 20:  # after warm-up steps
            t0, resets = time.perf_counter(), 0
        _, _, terminated, truncated, _ = env.step(actions[k])
        if terminated or truncated:
            env.reset()
            resets += 1
    out: dict = {"one_process": steps / (time.perf_counter() - t0), "episodes": resets}
    env.close()
    if vec_workers < 1:
        return out
    try:
        venv = make_vec_env(replace(s, num_envs=vec_workers), seed=seed)
    except Exception as exc:  # noqa: BLE001 - an older revision may not support it
        out["vec_error"] = f"{type(exc).__name__}: {exc}"
        return out
    rounds = steps // vec_workers
    actions = rng.uniform(low, high, (rounds + 10, vec_workers, *low.shape)).astype(np.float32)
    venv.reset()
    for k in range(rounds + 10):
        if k == 10:
            t0 = time.perf_counter()
        venv.step(actions[k])  # SB3 resets finished episodes itself
    out["vec"] = rounds * vec_workers / (time.perf_counter() - t0)
    venv.close()
    return out


def sweep_wall(seeds: int, goals: int, workers: int, limit: int = 0) -> dict:
    """Wall time (s) of table1_comparison.py's grid with fewer seeds and goals, per variant."""
    import tempfile
    from dataclasses import replace

    sys.path.insert(0, str(REPO / "experiments"))
    from table1_comparison import GRID, VARIANTS

    from crowdnav_bench.eval import ResultsStore, run_sweep

    grid = replace(GRID, seeds=seeds, goals=goals)
    out: dict = {"variants": {}, "runs": 0}
    with tempfile.TemporaryDirectory(prefix="bench_throughput_") as tmp:
        began = time.perf_counter()
        for variant in VARIANTS:
            specs = grid.specs(variant)[: limit or None]
            meta = {"options": {"variant": variant.label}, "versions": {},
                    "runs": [spec.to_dict() for spec in specs]}  # fmt: skip
            t0 = time.perf_counter()
            result = run_sweep(specs, ResultsStore(Path(tmp) / variant.slug), meta,
                               workers=workers, progress=False)  # fmt: skip
            if result.errors:
                raise SystemExit(f"{variant.label}: " + "; ".join(result.errors))
            out["variants"][variant.label] = time.perf_counter() - t0
            out["runs"] += len(specs)
        out["wall_s"] = time.perf_counter() - began
    return out


def warm(args) -> dict:
    """Untimed: every kernel the timed children use compiled into this version's cache."""
    for name in (*PLANNERS, "drl_vo"):
        planner_steps(name, 3, 3, args.seed)
    training_rate(30, 0, args.seed)
    return {}


def child(args) -> dict:
    import crowdnav_bench

    if args.child == "warm":
        out = warm(args)
    elif args.child == "planners":
        out = {n: planner_steps(n, args.steps, args.warmup, args.seed) for n in PLANNERS}
    elif args.child == "training":
        out = training_rate(args.train_steps, args.vec_workers, args.seed)
    else:
        out = sweep_wall(args.sweep_seeds, args.sweep_goals, args.sweep_workers, args.sweep_limit)
    return {**out, "code": str(Path(crowdnav_bench.__file__).parent)}


# ----------------------------------------------------------------------------- parent side
def child_argv(args, section: str) -> list[str]:
    return ["--child", section, "--steps", str(args.steps), "--warmup", str(args.warmup),
            "--seed", str(args.seed), "--train-steps", str(args.train_steps),
            "--vec-workers", str(args.vec_workers), "--sweep-seeds", str(args.sweep_seeds),
            "--sweep-goals", str(args.sweep_goals),
            "--sweep-workers", str(args.sweep_workers),
            "--sweep-limit", str(args.sweep_limit)]  # fmt: skip


def dig(run: dict, keys: tuple[str, ...]):
    for k in keys:
        if not isinstance(run, dict) or k not in run:
            return None
        run = run[k]
    return run


def median(runs: list[dict], keys: tuple[str, ...]) -> float | None:
    values = [v for v in (dig(r, keys) for r in runs) if isinstance(v, int | float)]
    return float(np.median(values)) if values else None


def report(args, runs: dict[str, dict[str, list[dict]]], load0, load1, began: float) -> None:
    from crowdnav_bench.eval.platform import fingerprint

    rows: list[tuple[str, str, tuple[str, ...], str]] = []  # label, section, keys, format
    if "planners" in runs:
        for name, label in PLANNERS.items():
            rows += [
                (f"{label}: ms per control step", "planners", (name, "ms_per_step"), "{:.2f}"),
                (f"{label}:   planner act, ms", "planners", (name, "act_ms"), "{:.2f}"),
                (f"{label}:   env.step, ms", "planners", (name, "env_ms"), "{:.2f}"),
                (f"{label}:   act share", "planners", (name, "act_share"), "pct"),
            ]
    if "training" in runs:
        rows += [
            ("DRL-VO training env, one process, steps/s", "training", ("one_process",), "{:.0f}"),
            (f"DRL-VO training env, SubprocVecEnv x{args.vec_workers}, steps/s", "training",
             ("vec",), "{:.0f}"),
        ]  # fmt: skip
    if "sweep" in runs:
        rows.append(("Table 1 sweep (reduced), wall s", "sweep", ("wall_s",), "{:.1f}"))
        for label in ("DRL-VO", "CrowdSurfer"):
            rows.append((f"  {label} variant, wall s", "sweep", ("variants", label), "{:.1f}"))

    print()
    cpu = fingerprint()["cpu"]
    print(f"machine: {os.cpu_count()} CPUs ({cpu}), Python {platform.python_version()}; "
          f"load average (1, 5, 15 min) {fmt_load(load0)} at start, {fmt_load(load1)} at end; "
          f"{(time.perf_counter() - began) / 60:.1f} min in all")  # fmt: skip
    print(f"old = {args.old_rev}, new = this working tree; child processes, old and new "
          f"alternating; median of {args.rounds} rounds (sweep: {args.sweep_rounds})")  # fmt: skip
    for which in ("old", "new"):
        codes = sorted({r["code"] for section in runs.values() for r in section[which]})
        print(f"{which} code: {', '.join(codes)}")
    if "planners" in runs:
        print(f"planners: {WORLD}, {PEDS} pedestrians, global plan, seed {args.seed}, "
              f"{args.steps} timed control steps after {args.warmup} warm-up, "
              f"one thread")  # fmt: skip
    if "training" in runs:
        print(f"training: make_env(TrainSettings()), random actions, {args.train_steps} env "
              f"steps per run (resets included)")  # fmt: skip
    if "sweep" in runs:
        n = median(runs["sweep"]["new"], ("runs",))
        cut = f" (first {args.sweep_limit} per variant only)" if args.sweep_limit else ""
        print(f"sweep: table1_comparison.py's grid, {args.sweep_seeds} seed(s) x "
              f"{args.sweep_goals} goals, {n:.0f} runs{cut}, "
              f"--workers {args.sweep_workers}")  # fmt: skip
    width = max(len(r[0]) for r in rows) + 2
    print(f"{'measure':<{width}}{'old':>10}{'new':>10}{'new/old':>10}")
    for label, section, keys, fmt in rows:
        old, new = median(runs[section]["old"], keys), median(runs[section]["new"], keys)

        def cell(v, fmt=fmt):
            if v is None:
                return "–"
            return f"{100 * v:.0f} %" if fmt == "pct" else fmt.format(v)

        ratio = f"{new / old:.2f}" if old and new is not None and fmt != "pct" else ""
        print(f"{label:<{width}}{cell(old):>10}{cell(new):>10}{ratio:>10}")
    for section in runs:
        for which in ("old", "new"):
            errors = {r.get("vec_error") for r in runs[section][which]} - {None}
            for e in errors:
                print(f"note: {which}: SubprocVecEnv failed: {e}")


def fmt_load(load) -> str:
    return ", ".join(f"{v:.2f}" for v in load)


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--old-rev", default="e989f2a", help="git revision to compare against")
    p.add_argument("--old-site", help="an already installed old version (a --target folder)")
    p.add_argument("--new-site", help="the new version's folder (default: this working tree, "
                   "installed afresh into a temp folder)")  # fmt: skip
    p.add_argument("--sections", default=",".join(SECTIONS))
    p.add_argument("--rounds", type=int, default=3, help="rounds of planners and training")
    p.add_argument("--steps", type=int, default=300, help="timed control steps per planner")
    p.add_argument("--warmup", type=int, default=20, help="untimed control steps first")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--train-steps", type=int, default=3000)
    p.add_argument("--vec-workers", type=int, default=2)
    p.add_argument("--sweep-rounds", type=int, default=2)
    p.add_argument("--sweep-seeds", type=int, default=1)
    p.add_argument("--sweep-goals", type=int, default=5)
    p.add_argument("--sweep-workers", type=int, default=2)
    p.add_argument("--sweep-limit", type=int, default=0,
                   help="only the first N runs of each variant (smoke tests; 0: all)")  # fmt: skip
    p.add_argument("--no-warm", dest="warm", action="store_false",
                   help="skip the untimed warm-up child per version")  # fmt: skip
    p.add_argument("--child", choices=(*SECTIONS, "warm"), help=argparse.SUPPRESS)
    args = p.parse_args()
    if args.child:
        print(json.dumps(child(args)))
        return
    sections = [s for s in args.sections.split(",") if s]
    unknown = set(sections) - set(SECTIONS)
    if unknown:
        p.error(f"unknown sections {sorted(unknown)}; choose from {', '.join(SECTIONS)}")
    began, load0 = time.perf_counter(), os.getloadavg()

    from ab_sites import alternate, install_old, install_tree, run_child

    sites = {
        "old": Path(args.old_site) if args.old_site else install_old(args.old_rev),
        "new": Path(args.new_site) if args.new_site else install_tree("crowdnav_throughput_tree"),
    }
    if args.warm:
        for which, site in sites.items():
            t0 = time.perf_counter()
            code = run_child(__file__, child_argv(args, "warm"), site)["code"]
            print(f"warm-up, {which} ({code}): {time.perf_counter() - t0:.0f} s", file=sys.stderr)
    runs: dict[str, dict[str, list[dict]]] = {}
    for section in sections:
        runs[section] = {"old": [], "new": []}
        rounds = args.sweep_rounds if section == "sweep" else args.rounds
        for r, which in alternate(rounds):
            t0 = time.perf_counter()
            out = run_child(__file__, child_argv(args, section), sites[which])
            runs[section][which].append(out)
            print(f"{section}, round {r + 1}, {which} ({time.perf_counter() - t0:.0f} s): "
                  f"{json.dumps(out)}", file=sys.stderr)  # fmt: skip
    report(args, runs, load0, os.getloadavg(), began)


if __name__ == "__main__":
    sys.path.insert(0, str(HERE))
    main()
