"""Where CrowdSurfer's learned prior and PRIEST's Gaussian start differ, on the same states.

    python experiments/investigations/prior_vs_gaussian.py --legs 40 --workers 2 \\
        [--world cumberland --peds 35] [--weights W.pt] [--out result.json]

Two planners drive the same legs (leg i is ``env.reset(seed=seed + i)`` of a fresh env, global
plan, Table 3's cell by default): CrowdSurfer (50 prior samples, 2 PRIEST iterations) and PRIEST
given 50 Gaussian samples and 2 iterations, the same budget. Their outcomes pair leg by leg
(exact McNemar test): success when PRIEST starts from CrowdSurfer's samples against the same
number of Gaussian ones.

Every ``--every``-th step of either drive, on that observation, both initial populations of 50
are drawn side by side, neither with the previous plan in it: the prior's decoded samples
(a second CrowdSurfer that has seen every observation of the leg, so its pedestrian history is
the driver's) and PRIEST's Gaussian around its goal-directed guesses. Each population is
projected once (PRIEST's first iteration) and measured in PRIEST's own world model (scan points,
the 10 nearest tracks at constant velocity):

* collision-free share: samples whose projected trajectory keeps a clearance >= 0 to every
  ellipse (robot + pedestrian radius and margin) at all 50 sample times;
* homotopy classes: samples grouped by the side on which they pass each pedestrian they come
  within ``--near`` m of (the sign of the relative bearing's total turn, counted once it
  exceeds ``--turn`` rad; otherwise "not passed"); the number of distinct groups among the 50,
  before and after the projection.
"""

from __future__ import annotations

import argparse
import json
import time
from concurrent.futures import ProcessPoolExecutor

import numpy as np

POPULATION = 50  # CrowdSurfer's num_samples, and the Gaussian start it is compared with


def homotopy_classes(traj: np.ndarray, dyn_x: np.ndarray, dyn_y: np.ndarray, near: float,
                     turn: float) -> int:  # fmt: skip
    """Distinct side patterns of trajectories ``traj`` (N, T, 2) around pedestrians (M, T)."""
    if dyn_x.shape[0] == 0:
        return 1
    rel_x = dyn_x[None] - traj[:, None, :, 0]  # (N, M, T)
    rel_y = dyn_y[None] - traj[:, None, :, 1]
    bearing = np.arctan2(rel_y, rel_x)
    step = np.diff(bearing, axis=2)
    total = np.sum((step + np.pi) % (2 * np.pi) - np.pi, axis=2)  # unwrapped turn (N, M)
    close = np.hypot(rel_x, rel_y).min(axis=2) < near
    side = np.where(close & (np.abs(total) > turn), np.sign(total), 0).astype(np.int8)
    return len({row.tobytes() for row in side})


def measure(probe, problem, coeffs: np.ndarray, near: float, turn: float) -> dict:
    """Collision-free share after one projection and homotopy classes before and after it."""
    cfg = probe.config
    P = probe.basis.P
    field = problem.obstacles
    initial = np.einsum("nct,kt->nkc", coeffs, P)  # (N, T, 2)
    proj = probe.optimizer.projector.project(coeffs, problem.initial_state, field)
    px, py = proj.pos[:, 0], proj.pos[:, 1]
    clearance = field.clearance(px, py, cap=cfg.clearance_distance)
    projected = proj.pos.transpose(0, 2, 1)
    return {
        "free": float(np.mean(clearance.min(axis=1) >= 0.0)),
        "classes_initial": homotopy_classes(initial, field.dyn_x, field.dyn_y, near, turn),
        "classes_projected": homotopy_classes(projected, field.dyn_x, field.dyn_y, near, turn),
    }


def run_leg(driver: str, leg: int, args) -> dict:
    from threadpoolctl import threadpool_limits

    from crowdnav_bench.envs.crowd_nav_env import CrowdNavEnv
    from crowdnav_bench.planners.crowdsurfer.planner import CrowdSurferPlanner
    from crowdnav_bench.planners.priest import PriestPlanner

    with threadpool_limits(limits=1):
        env = CrowdNavEnv(world=args.world, num_pedestrians=args.peds, global_plan=True)
        budget = {"num_samples": POPULATION, "iterations": 2}
        if driver == "crowdsurfer":
            planner = CrowdSurferPlanner(weights=args.weights, **budget)
        else:
            planner = PriestPlanner(**budget)
        # Probes that never act: their problem has no warm start, their draws their own rng.
        prior = CrowdSurferPlanner(weights=args.weights, **budget)
        probe = PriestPlanner(**budget)
        seed = args.seed + leg
        obs, info = env.reset(seed=seed)
        planner.reset({"seed": seed})
        prior.reset({"seed": seed + 1_000_000})
        gauss_rng = np.random.default_rng(seed + 2_000_000)
        states = {"prior": [], "gaussian": []}
        step = 0
        while True:
            features = prior.features(obs)
            if step % args.every == 0:
                problem = probe.problem(obs)
                cond = prior.exact_perception(
                    features.occupancy, features.pedestrians, features.heading
                )
                drawn = {
                    "prior": prior.decode(prior.sample_indices(cond)),
                    "gaussian": probe.optimizer.initial.sample(problem, POPULATION, gauss_rng),
                }
                for name, coeffs in drawn.items():
                    states[name].append(measure(probe, problem, coeffs, args.near, args.turn))
            obs, _, terminated, truncated, info = env.step(planner.act(obs))
            step += 1
            if terminated or truncated:
                break
    return {"driver": driver, "leg": leg, "outcome": info["outcome"], "steps": step,
            "states": states}  # fmt: skip


def population_summary(rows: list[dict], name: str) -> dict:
    s = [m for r in rows for m in r["states"][name]]
    free = np.array([m["free"] for m in s])
    out = {"states": len(s), "free_mean": float(free.mean()),
           "no_free_sample": float(np.mean(free == 0.0))}  # fmt: skip
    for key in ("classes_initial", "classes_projected"):
        v = np.array([m[key] for m in s])
        out[f"{key}_mean"] = float(v.mean())
        out[f"{key}_median"] = float(np.median(v))
    return out


def main(argv: list[str] | None = None) -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--legs", type=int, default=40)
    p.add_argument("--seed", type=int, default=30_000)
    p.add_argument("--world", default="cumberland")
    p.add_argument("--peds", type=int, default=35)
    p.add_argument("--weights", default=None, help="CrowdSurfer weight file (default: shipped)")
    p.add_argument("--every", type=int, default=10, help="measure every N-th control step")
    p.add_argument("--near", type=float, default=2.0, help="m: pedestrians a sample passes")
    p.add_argument("--turn", type=float, default=np.pi / 3, help="rad of bearing turn = passed")
    p.add_argument("--workers", type=int, default=1)
    p.add_argument("--out", default=None, help="write per-leg records and the summary (JSON)")
    args = p.parse_args(argv)
    from crowdnav_bench.eval.stats import mcnemar, wilson

    t0 = time.perf_counter()
    drivers = ("crowdsurfer", "priest")
    jobs = [(d, leg) for leg in range(args.legs) for d in drivers]
    with ProcessPoolExecutor(max(args.workers, 1)) as pool:
        rows = list(pool.map(run_leg, *zip(*jobs, strict=True), [args] * len(jobs)))
    summary = {}
    for d in drivers:
        mine = [r for r in rows if r["driver"] == d]
        wins = sum(r["outcome"] == "success" for r in mine)
        lo, hi = wilson(wins, len(mine))
        summary[d] = {"successes": wins, "legs": len(mine), "wilson_95": [lo, hi]}
        summary[d].update({n: population_summary(mine, n) for n in ("prior", "gaussian")})
        print(f"{d:>11} drives: success {wins}/{len(mine)} = {wins / len(mine):.3f}"
              f" (Wilson 95% {lo:.3f}-{hi:.3f})")  # fmt: skip
        for n in ("prior", "gaussian"):
            m = summary[d][n]
            print(
                f"    {n:>8} start on its {m['states']} states: collision-free after one"
                f" projection {m['free_mean']:.3f} (none free in {m['no_free_sample']:.3f}"
                f" of states); homotopy classes {m['classes_initial_mean']:.2f} before,"
                f" {m['classes_projected_mean']:.2f} after projection (medians"
                f" {m['classes_initial_median']:g}, {m['classes_projected_median']:g})"
            )
    by = {(r["driver"], r["leg"]): r["outcome"] == "success" for r in rows}
    paired = mcnemar([(by[("crowdsurfer", i)], by[("priest", i)]) for i in range(args.legs)])
    print(f"paired (crowdsurfer vs priest 50 x 2, {args.legs} legs): crowdsurfer only"
          f" {paired['a_only']}, priest only {paired['b_only']}, McNemar p = {paired['p']:.4f},"
          f" difference 95% {paired['lo']:+.3f} to {paired['hi']:+.3f}")  # fmt: skip
    print(f"wall time {time.perf_counter() - t0:.0f} s")
    if args.out:
        with open(args.out, "w") as f:
            json.dump({"args": vars(args), "summary": summary, "paired": paired, "legs": rows}, f)


if __name__ == "__main__":
    main()
