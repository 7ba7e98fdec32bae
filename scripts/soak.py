"""Long-run soak: hours of simulated time per world with a large crowd, checked every step.

    python scripts/soak.py                                   # 1 h in each built-in world, 100 peds
    python scripts/soak.py --worlds lobby,hospital --sim-hours 0.1 --out results/soak/quick.json

Not part of CI (an hour of simulated time is ~36 000 env steps a world). For each world the
robot (a registered planner, pure pursuit by default) drives the world's evaluation route in a
loop, goal after goal, through a crowd that is never respawned (``reset`` with ``keep_crowd``, as
the evaluation protocol does), until the simulated clock reaches the target. After every env
step the simulator's ground-truth state is checked:

* finite: no NaN/inf in pedestrian positions/velocities, the robot's state, the reward or any
  observation array;
* no tunnelling: no pedestrian centre's displacement since the last step enters a wall, box or
  disc obstacle (a centre inside solid geometry is a pedestrian passing through it);
* no penetration: no pedestrian disc overlaps static geometry by more than a small tolerance
  (the max depth is reported);
* inside the map: no pedestrian outside the world's extent;
* no freeze: no pedestrian slower than `freeze_speed` (over one step) for longer than
  `freeze_limit`;
* no stall: no pedestrian stays within `confine_radius` of one spot for longer than
  `freeze_limit`. A pedestrian held in place by opposing forces jitters at a few tenths of a
  metre per second, which the step-by-step freeze check never sees; this one does.

  The crowd model stops nobody on purpose on a route of several waypoints: waypoints have no
  waiting time (a pedestrian switches to the next one on arrival), and whoever makes no
  progress for `stuck_time` (5 s) is re-routed to their next waypoint. A long standstill there
  is a pedestrian pinned or jammed; each long stretch is recorded with the nearest other
  pedestrian and wall, which tell the two apart. Groups whose route is a single waypoint are
  PEDSIM's idle agents: they walk to it and mill about it for good, and queue at the door when
  their room is full, so they stand by design. Their stretches are reported apart
  (``idle_by_design``) and fail no check;
* memory flat: the process's resident set size, sampled every simulated minute, grows by less
  than `rss_growth_limit_mb` from the end of the warm-up (the first 10 simulated minutes) to the
  end, and its least-squares slope after the warm-up is below `rss_slope_limit_mb_per_h`;
* completed: the world ran to the target time without an exception.

The per-world figures and the checks are printed as tables and written to ``--out`` (JSON,
default ``results/soak/soak.json`` in the repository); the exit status is 1 if any check fails in
any world, 2 for bad arguments.
"""

from __future__ import annotations

import argparse
import gc
import json
import math
import sys
import time
import traceback
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
from threadpoolctl import threadpool_limits

import crowdnav_bench  # noqa: F401 - registers the env ids
from crowdnav_bench.envs.registration import WORLD_IDS, env_id
from crowdnav_bench.planning import make_planner
from crowdnav_bench.sim.invariants import Monitor
from crowdnav_bench.world.loader import BUILTIN_WORLDS

REPO = Path(__file__).resolve().parents[1]
CHECKS = (
    "finite",
    "no_tunnelling",
    "no_penetration",
    "inside_map",
    "no_freeze",
    "no_stall",
    "memory_flat",
    "completed",
)


@dataclass(frozen=True)
class SoakSettings:
    worlds: tuple[str, ...] = BUILTIN_WORLDS
    peds: int = 100
    sim_hours: float = 1.0
    seed: int = 0
    out: str = str(REPO / "results" / "soak" / "soak.json")
    planner: str = "pure_pursuit"
    penetration_tolerance: float = 0.05  # m of disc overlap with walls/obstacles allowed
    freeze_speed: float = 0.05  # m/s; slower than this over one step counts as standing still
    freeze_limit: float = 30.0  # s of continuous standstill that fails the check
    confine_radius: float = 0.5  # m; staying this close to one spot for freeze_limit is a stall
    rss_every: float = 60.0  # s of simulated time between memory samples
    warmup: float = 600.0  # s of simulated time before memory must be flat (capped at 1/6 run)
    rss_growth_limit_mb: float = 10.0  # from the end of the warm-up to the end of the run
    rss_slope_limit_mb_per_h: float = 10.0  # least-squares slope after the warm-up
    slope_min_window: float = 600.0  # s after the warm-up needed before a slope is fitted
    clear_gap: float = 0.3  # m kept free round the robot's disc before it restarts after a failure
    clear_wait: float = 5.0  # s the parked robot waits at most for its restart spot to clear
    progress_every: float = 600.0  # s of simulated time between progress lines
    sim_seconds: float = field(init=False)

    def __post_init__(self):
        object.__setattr__(self, "sim_seconds", self.sim_hours * 3600.0)


# ----------------------------------------------------------------------------- one world


def park_until_clear(env, monitor: Monitor, spot, s: SoakSettings):
    """After a failure, let the crowd run (robot parked) until the restart spot is free."""
    u = env.unwrapped
    obs, info = env.reset(options={"goal": spot[:2], "keep_crowd": True})
    reach = u.cfg.robot.radius + u.cfg.crowd.radius + s.clear_gap
    waited = 0.0
    while waited < s.clear_wait - 1e-9 and u.sim.time < s.sim_seconds - 1e-9:
        pos = u.sim.ped_pos
        if not len(pos) or np.hypot(*(pos - spot[:2]).T).min() > reach:
            break
        obs, reward, *_ = env.step((0.0, 0.0))
        monitor.after_step(obs, reward)
        waited += u.cfg.control_period


def soak_world(name: str, s: SoakSettings) -> dict[str, Any]:
    """Run one world to the target simulated time; its figures and checks."""
    gc.collect()
    began = time.perf_counter()
    planner = make_planner(s.planner)
    title = next(t for t, w in WORLD_IDS.items() if w == name)
    env = gym.make(
        env_id(title), num_pedestrians=s.peds, control_period=float(planner.control_period)
    )
    u = env.unwrapped
    route, start = u.world.route, u.world.robot_start
    options: dict[str, Any] = {"start": (start.x, start.y, start.yaw), "goal": route[0]}
    obs, info = env.reset(seed=s.seed, options=options)
    monitor = Monitor(s, env, u.sim.ped_pos)
    outcomes = {
        k: 0
        for k in ("success", "pedestrian_collision", "static_collision", "timeout", "unfinished")
    }
    trials, goal, error = 0, 0, None
    next_progress = s.progress_every
    try:
        while u.sim.time < s.sim_seconds - 1e-9:
            planner.reset({**u.env_info(), "seed": s.seed * 100_003 + trials})
            outcome = "unfinished"
            while u.sim.time < s.sim_seconds - 1e-9:
                obs, reward, terminated, truncated, info = env.step(planner.act(obs))
                monitor.after_step(obs, reward)
                if u.sim.time >= next_progress - 1e-9:
                    next_progress += s.progress_every
                    print(
                        f"  {name}: {u.sim.time / 60:5.1f} sim min, {trials} trials, "
                        f"{time.perf_counter() - began:6.0f} s wall",
                        flush=True,
                    )
                if terminated or truncated:
                    outcome = info["outcome"]
                    break
            outcomes[outcome] += 1
            trials += 1
            if outcome == "unfinished":
                break
            options = {"goal": route[(goal + 1) % len(route)], "keep_crowd": True}
            if outcome != "success":  # restart at the goal it failed to reach, once clear
                spot = (*route[goal], float(info["pose"][2]))
                park_until_clear(env, monitor, np.array(spot), s)
                options["start"] = spot
            goal = (goal + 1) % len(route)
            obs, info = env.reset(options=options)
    except Exception as exc:  # noqa: BLE001 - a crash is a failed check, reported per world
        error = f"{type(exc).__name__}: {exc}"
        traceback.print_exc()
    sim_time = float(u.sim.time)
    wall = time.perf_counter() - began
    env.close()
    figures = monitor.figures(sim_time)
    mem = figures["memory"]
    slope = mem["slope_mb_per_sim_h"]
    checks = {
        "finite": figures["nonfinite"]["steps"] == 0,
        "no_tunnelling": figures["tunnelling"]["events"] == 0,
        "no_penetration": figures["penetration"]["max_m"] <= s.penetration_tolerance,
        "inside_map": figures["outside_map"]["ped_steps"] == 0,
        "no_freeze": figures["freeze"]["peds_over_limit"] == 0,
        "no_stall": figures["stall"]["peds_over_limit"] == 0,
        "memory_flat": mem["growth_after_warmup_mb"] < s.rss_growth_limit_mb
        and (slope is None or slope < s.rss_slope_limit_mb_per_h),
        "completed": error is None and sim_time >= s.sim_seconds - 1e-6,
    }
    return {
        "world": name,
        "peds": len(u.sim.ped_pos),
        "sim_time_s": sim_time,
        "steps": monitor.steps,
        "wall_s": wall,
        "steps_per_s": monitor.steps / wall if wall > 0 else None,
        "realtime_factor": sim_time / wall if wall > 0 else None,
        "trials": trials,
        "outcomes": outcomes,
        "error": error,
        **figures,
        "checks": checks,
    }


# ----------------------------------------------------------------------------- reporting


def print_tables(results: list[dict[str, Any]], overall: dict[str, bool]) -> None:
    run_head = (
        f"{'world':<11}{'sim h':>6}{'steps':>8}{'wall s':>8}{'steps/s':>9}{'trials':>7}"
        f"{'succ':>6}{'p-col':>6}{'s-col':>6}{'t-out':>6}"
    )
    print("\n" + run_head)
    for r in results:
        o = r["outcomes"]
        print(
            f"{r['world']:<11}{r['sim_time_s'] / 3600:>6.2f}{r['steps']:>8}{r['wall_s']:>8.0f}"
            f"{r['steps_per_s'] or 0:>9.0f}{r['trials']:>7}{o['success']:>6}"
            f"{o['pedestrian_collision']:>6}{o['static_collision']:>6}{o['timeout']:>6}"
        )
    check_head = (
        f"{'world':<11}{'nonfin':>7}{'tunnel':>7}{'pen mm':>7}{'outside':>8}{'frz s':>7}"
        f"{'>lim':>5}{'stall s':>8}{'>lim':>5}{'idle s':>7}{'v max':>6}{'RSS@warm':>9}"
        f"{'RSS end':>8}{'MB/h':>7}  verdict"
    )
    print("\n" + check_head)
    for r in results:
        f, st, m = r["freeze"], r["stall"], r["memory"]
        slope = m["slope_mb_per_sim_h"]
        bad = [k for k, ok in r["checks"].items() if not ok]
        print(
            f"{r['world']:<11}{r['nonfinite']['steps']:>7}{r['tunnelling']['events']:>7}"
            f"{r['penetration']['max_m'] * 1000:>7.1f}{r['outside_map']['ped_steps']:>8}"
            f"{f['max_s']:>7.1f}{f['peds_over_limit']:>5}{st['max_s']:>8.1f}"
            f"{st['peds_over_limit']:>5}{st['idle_by_design']['max_s']:>7.1f}"
            f"{r['max_ped_speed_m_s']:>6.2f}"
            f"{m['rss_after_warmup_mb']:>9.1f}{m['rss_end_mb']:>8.1f}"
            f"{'-' if slope is None else f'{slope:.1f}':>7}  "
            f"{'PASS' if not bad else 'FAIL: ' + ', '.join(bad)}"
        )
    print()
    for name, ok in overall.items():
        print(f"{name:<16}{'PASS' if ok else 'FAIL'}")


def run_soak(s: SoakSettings) -> dict[str, Any]:
    print(
        f"soak: {s.sim_hours:g} sim h x {len(s.worlds)} world(s), {s.peds} pedestrians, "
        f"planner {s.planner}, seed {s.seed}",
        flush=True,
    )
    results = []
    began = time.perf_counter()
    with threadpool_limits(limits=1):
        for name in s.worlds:
            print(f"{name}:", flush=True)
            results.append(soak_world(name, s))
    overall = {c: all(r["checks"][c] for r in results) for c in CHECKS}
    print_tables(results, overall)
    report = {
        "settings": {k: list(v) if isinstance(v, tuple) else v for k, v in asdict(s).items()},
        "worlds": results,
        "checks": overall,
        "passed": all(overall.values()),
        "wall_s": time.perf_counter() - began,
    }
    out = Path(s.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(report, indent=1, default=_json_default) + "\n")
    print(f"\n{'PASS' if report['passed'] else 'FAIL'}; wrote {out}")
    return report


def _json_default(value):
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, set):
        return sorted(value)
    raise TypeError(f"not JSON-serialisable: {value!r}")


# ----------------------------------------------------------------------------- command line


class OneLineParser(argparse.ArgumentParser):
    def error(self, message: str):
        print(f"{self.prog}: error: {message}", file=sys.stderr)
        raise SystemExit(2)


def parse_settings(argv: list[str] | None) -> SoakSettings:
    d = SoakSettings()
    p = OneLineParser(prog="soak.py", description=__doc__.splitlines()[0])
    p.add_argument("--worlds", nargs="+", default=list(d.worlds), help="names, comma-separated ok")
    p.add_argument("--peds", type=int, default=d.peds)
    p.add_argument("--sim-hours", type=float, default=d.sim_hours)
    p.add_argument("--seed", type=int, default=d.seed)
    p.add_argument("--out", default=d.out)
    a = p.parse_args(argv)
    worlds = tuple(w.strip().lower() for arg in a.worlds for w in arg.split(",") if w.strip())
    unknown = [w for w in worlds if w not in BUILTIN_WORLDS]
    if unknown or not worlds:
        p.error(f"unknown world(s) {unknown or a.worlds}; built-in: {', '.join(BUILTIN_WORLDS)}")
    if not (math.isfinite(a.sim_hours) and a.sim_hours > 0):
        p.error(f"--sim-hours must be a positive number, got {a.sim_hours}")
    if a.peds < 1:
        p.error(f"--peds must be at least 1, got {a.peds}")
    return replace(d, worlds=tuple(dict.fromkeys(worlds)), peds=a.peds, sim_hours=a.sim_hours,
                   seed=a.seed, out=a.out)  # fmt: skip


def main(argv: list[str] | None = None) -> int:
    settings = parse_settings(argv)
    return 0 if run_soak(settings)["passed"] else 1


if __name__ == "__main__":
    sys.exit(main())
