"""Calibrate the crowd's reaction to the robot: how often people touch a parked robot, and how
far a planner that never brakes (``blind``) falls behind ones that do, per reaction level and
pedestrian radius. The table in docs/evaluator.md ("The crowd's reaction to the robot") comes
from this script:

    python scripts/crowd_reaction.py --workers 2 > results/crowd_reaction.md

Parked: the robot stands at each of the 20 route goals of every world for ``--park`` seconds
(default 30) with 55 pedestrians walking; the crowd keeps running from goal to goal (20 s of
warm-up first) and the robot moves to the next goal only once nobody is near it (as the
evaluator does). Every contact counts, whoever caused it (a parked robot causes none).
Driving: the 20-goal protocol with ``blind``, ``pure_pursuit``, ``dwa`` and ``priest`` in Lobby
and Cumberland at 55 pedestrians; both success rates over the seeds' trials.
"""

from __future__ import annotations

import argparse
import itertools
import json
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

from crowdnav_bench.sim.config import REACTIONS

WORLDS = ("lobby", "cumberland", "freiburg", "autolab", "square", "hospital")
DRIVE_WORLDS = ("lobby", "cumberland")
PLANNERS = ("blind", "pure_pursuit", "dwa", "priest")
PEDS = 55
WARM_UP = 20.0  # s of crowd time before the first goal counts


def crowd(level: str, radius: float) -> dict:
    return {"crowd": {"robot_reaction": level, "radius": radius}}


def parked(level: str, radius: float, world: str, park: float, seed: int) -> dict:
    """Contacts per minute on a robot parked at each route goal in turn."""
    from crowdnav_bench.envs.crowd_nav_env import CrowdNavEnv
    from crowdnav_bench.eval.protocol import wait_until_clear

    env = CrowdNavEnv(world=world, num_pedestrians=PEDS, sim_config=crowd(level, radius))
    route = env.world.route
    env.reset(seed=seed, options={"start": (*route[0], 0.0), "goal": route[1]})
    for _ in range(round(WARM_UP / env.cfg.control_period)):
        env.step((0.0, 0.0))
    contacts, steps = 0, 0
    for goal in route[:20]:
        wait_until_clear(env, (*goal, 0.0))
        env.reset(options={"start": (*goal, 0.0), "goal": route[0], "keep_crowd": True})
        for _ in range(round(park / env.cfg.control_period)):
            contacts += len(env.step((0.0, 0.0))[4]["contacts"])
            steps += 1
    minutes = steps * env.cfg.control_period / 60.0
    return {"contacts": contacts, "minutes": minutes}


def driving(level: str, radius: float, world: str, planner: str, seed: int) -> dict:
    """Both success rates of one 20-goal run."""
    from crowdnav_bench.eval.protocol import iter_run
    from crowdnav_bench.eval.spec import RunSpec, canonical_json

    spec = RunSpec(planner=planner, world=world, peds=PEDS, seed=seed,
                   sim_overrides=canonical_json(crowd(level, radius)))  # fmt: skip
    m = list(iter_run(spec))[-1]["metrics"]
    keys = ("trials", "successes", "paper_successes", "pedestrian_caused_contacts")
    return {k: m[k] for k in keys}


def _call(job: tuple) -> tuple[tuple, dict, float]:
    kind, *args = job
    t0 = time.perf_counter()
    result = (parked if kind == "parked" else driving)(*args)
    return job, result, time.perf_counter() - t0


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--levels", default=",".join(REACTIONS), help="reaction levels")
    p.add_argument("--radii", default="0.2,0.25,0.3", help="pedestrian radii, m")
    p.add_argument("--park", type=float, default=30.0, help="s parked at each goal")
    p.add_argument("--seeds", type=int, default=1, help="seeds of each driving cell")
    p.add_argument("--planners", default=",".join(PLANNERS))
    p.add_argument("--skip", choices=("parked", "driving"), help="leave one part out")
    p.add_argument("--workers", type=int, default=2)
    p.add_argument("--json", type=Path, help="also write every cell's counts here")
    args = p.parse_args(argv)
    levels = args.levels.split(",")
    radii = [float(r) for r in args.radii.split(",")]
    unknown = [lv for lv in levels if lv not in REACTIONS]
    if unknown:
        p.error(f"unknown level(s) {unknown}; known: {', '.join(REACTIONS)}")
    jobs = []
    if args.skip != "parked":
        jobs += [("parked", lv, r, w, args.park, 0)
                 for lv, r, w in itertools.product(levels, radii, WORLDS)]  # fmt: skip
    if args.skip != "driving":
        jobs += [("driving", lv, r, w, pl, s) for lv, r, w, pl, s in itertools.product(
            levels, radii, DRIVE_WORLDS, args.planners.split(","), range(args.seeds))]  # fmt: skip
    began = time.perf_counter()
    results: dict[tuple, dict] = {}
    with ProcessPoolExecutor(args.workers) as pool:
        for job, result, wall in pool.map(_call, jobs):
            results[job] = result
            print(f"{job}: {result} ({wall:.0f} s)", file=sys.stderr)
    if args.json:
        args.json.write_text(json.dumps([[list(j), r] for j, r in results.items()], indent=1))
    print(tables(results, levels, radii, args))
    print(f"\n({len(jobs)} cells in {time.perf_counter() - began:.0f} s, {args.workers} workers)")
    return 0


def tables(results: dict, levels: list[str], radii: list[float], args) -> str:
    out = []
    if args.skip != "parked":
        out += ["Contacts per minute on a parked robot (55 pedestrians, 20 goals x "
                f"{args.park:g} s per world)", "",
                "| level | ped. radius | " + " | ".join(WORLDS) + " | worst |",
                "|---|---|" + "---|" * (len(WORLDS) + 1)]  # fmt: skip
        for lv, r in itertools.product(levels, radii):
            rates = []
            for w in WORLDS:
                cell = results[("parked", lv, r, w, args.park, 0)]
                rates.append(cell["contacts"] / cell["minutes"])
            out.append(f"| {lv} | {r:g} | " + " | ".join(f"{x:.2f}" for x in rates)
                       + f" | {max(rates):.2f} |")  # fmt: skip
        out.append("")
    if args.skip != "driving":
        planners = args.planners.split(",")
        out += [f"Success, robot's own / paper's, 55 pedestrians, {args.seeds} seed(s) of 20 "
                "goals; last column: ped.-caused contacts per trial of blind", "",
                "| level | ped. radius | world | " + " | ".join(planners) + " | blind contacts |",
                "|---|---|---|" + "---|" * (len(planners) + 1)]  # fmt: skip
        for lv, r, w in itertools.product(levels, radii, DRIVE_WORLDS):
            cells, contacts = [], 0.0
            for pl in planners:
                runs = [results[("driving", lv, r, w, pl, s)] for s in range(args.seeds)]
                n = sum(x["trials"] for x in runs)
                own = sum(x["successes"] for x in runs) / n
                paper = sum(x["paper_successes"] for x in runs) / n
                cells.append(f"{own:.2f} / {paper:.2f}")
                if pl == "blind":
                    contacts = sum(x["pedestrian_caused_contacts"] for x in runs) / n
            out.append(f"| {lv} | {r:g} | {w} | " + " | ".join(cells) + f" | {contacts:.2f} |")
    return "\n".join(out)


if __name__ == "__main__":
    sys.exit(main())
