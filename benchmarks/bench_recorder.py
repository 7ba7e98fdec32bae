"""What recording costs: a short successive-goal run timed with and without the recorder, and
the file size per minute of simulated time.

    python benchmarks/bench_recorder.py [--planner dwa] [--peds 35] [--goals 6] [--repeats 3]

Both variants drive the same seeded run (`crowdnav_bench.recorder.drive`, the evaluator's call
order), so they simulate identical steps; only the recorder differs. Wall time is what a user
waits; CPU time counts rerun's encoder and writer threads too, which compete with other workers
in a parallel sweep. The best of ``--repeats`` alternating runs is reported (least disturbed by
other load on the machine). DWA is the default because it is fast: a slow planner (PRIEST,
CrowdSurfer) hides the recorder's cost in its own compute time.
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

from crowdnav_bench.envs.crowd_nav_env import CrowdNavEnv
from crowdnav_bench.planning import make_planner
from crowdnav_bench.recorder import Recorder
from crowdnav_bench.recorder.drive import drive


class TimedRecorder(Recorder):
    """Adds up the CPU time spent inside the recorder's calls, on the evaluator's own thread
    (`time.thread_time`: waiting for a core while other jobs run does not count)."""

    spent = 0.0

    def _timed(name):  # noqa: N805 - a decorator factory used in the class body only
        def call(self, *args, **kwargs):
            began = time.thread_time()
            try:
                return getattr(Recorder, name)(self, *args, **kwargs)
            finally:
                TimedRecorder.spent += time.thread_time() - began

        return call

    begin_run = _timed("begin_run")
    trial_start = _timed("trial_start")
    log_step = _timed("log_step")
    trial_end = _timed("trial_end")
    end_run = _timed("end_run")


def one_run(args, record_to: Path | None) -> tuple[float, float, int, float]:
    """(wall s, CPU s, steps, simulated s) of one run; env built outside the timing."""
    planner = make_planner(args.planner)
    env = CrowdNavEnv(
        args.world, num_pedestrians=args.peds, time_limit=args.time_limit,
        control_period=float(planner.control_period),
    )  # fmt: skip
    recorder = TimedRecorder(record_to) if record_to is not None else None
    meta = {"run_id": f"{args.planner}/{args.world}/p{args.peds}/s{args.seed}"}
    wall, cpu = time.perf_counter(), time.process_time()
    drive(env, planner, args.goals, recorder, args.seed, meta)
    wall, cpu = time.perf_counter() - wall, time.process_time() - cpu
    steps = round(env.sim.time / env.cfg.control_period)
    return wall, cpu, steps, env.sim.time


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--planner", default="dwa")
    p.add_argument("--world", default="lobby")
    p.add_argument("--peds", type=int, default=35)
    p.add_argument("--goals", type=int, default=6)
    p.add_argument("--time-limit", type=float, default=40.0, help="seconds per trial")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--repeats", type=int, default=3)
    args = p.parse_args()

    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "bench.rrd"
        warm = argparse.Namespace(**{**vars(args), "goals": 1, "time_limit": 2.0})
        one_run(warm, path)  # numba caches, rerun's threads, imports: not part of the figure
        plain, recorded, in_calls = [], [], []
        for _ in range(args.repeats):
            plain.append(one_run(args, None))
            TimedRecorder.spent = 0.0
            recorded.append(one_run(args, path))
            in_calls.append(TimedRecorder.spent)
        size = path.stat().st_size

    steps, sim_s = plain[0][2], plain[0][3]
    assert all(r[2] == steps for r in plain + recorded), "recording changed the run"
    w0, w1 = min(r[0] for r in plain), min(r[0] for r in recorded)
    c0, c1 = min(r[1] for r in plain), min(r[1] for r in recorded)
    calls = min(in_calls)
    print(f"{args.planner} on {args.world}, {args.peds} pedestrians, {args.goals} goals: "
          f"{steps} steps, {sim_s:.1f} s simulated (best of {args.repeats} each)")  # fmt: skip
    print(f"  wall  without {w0:7.3f} s   with {w1:7.3f} s   +{100 * (w1 / w0 - 1):5.1f} %   "
          f"+{1e6 * (w1 - w0) / steps:6.0f} us/step")  # fmt: skip
    print(f"  CPU   without {c0:7.3f} s   with {c1:7.3f} s   +{100 * (c1 / c0 - 1):5.1f} %   "
          f"+{1e6 * (c1 - c0) / steps:6.0f} us/step")  # fmt: skip
    print(f"  of which in the recorder's calls (run's thread): {1e6 * calls / steps:.0f} us/step; "
          "the rest: rerun's own threads (noisy: each figure is its own best run)")  # fmt: skip
    per_minute = size / 1e6 / (sim_s / 60.0)
    print(f"  file  {size / 1e6:.2f} MB = {per_minute:.2f} MB per simulated minute")


if __name__ == "__main__":
    main()
