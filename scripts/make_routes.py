"""Propose 20-goal evaluation routes, or measure the legs of the committed ones.

    python scripts/make_routes.py --measure                  # leg lengths of every built-in route
    python scripts/make_routes.py square --seed 3            # propose a route for square
    python scripts/make_routes.py lobby --pool-file goals.txt --frame lobby

A proposal walks from the robot start through goals drawn from a pool, so that every leg's
global-path length lies in [--lo, --hi] metres. The pool is the world's pedestrian waypoints, free
space samples, and optionally DRL-VO-style goal lists (``[x,y,yaw, ...]`` in the map frame,
converted to the world frame with the shifts below). Legs are screened with one geodesic distance
field per pool point (MCP on the inflated prior map) and the final route is checked with the real
`GlobalPlanner`. The printed YAML lines are meant to be pasted into the world file.
"""

from __future__ import annotations

import argparse
import re
import sys

import numpy as np
from skimage.graph import MCP_Geometric

from crowdnav_bench.sim.global_planner import GlobalPlanner, path_length
from crowdnav_bench.world.grid import FreeSpace
from crowdnav_bench.world.loader import BUILTIN_WORLDS, load_world
from crowdnav_bench.world.schema import World

# DRL-VO's goal lists are in each world's map frame: world = R(-theta) (map - shift).
MAP_TO_WORLD = {
    "lobby": (0.14, (0.08, -1.60)),
    "cumberland": (0.0, (-4.55, -8.03)),
    "freiburg": (0.0, (-2.93, -17.10)),
    "autolab": (0.0, (-1.25, -8.13)),
    "square": (0.0, (-1.15, -1.05)),
}


def map_to_world(points: np.ndarray, frame: str) -> np.ndarray:
    theta, shift = MAP_TO_WORLD[frame]
    c, s = np.cos(-theta), np.sin(-theta)
    p = np.asarray(points, dtype=float) - np.asarray(shift)
    return p @ np.array([[c, -s], [s, c]]).T


def read_goal_lists(path: str) -> dict[str, np.ndarray]:
    """Goal lists ``== <tag>`` followed by ``[x,y,yaw, ...]``; tag *_for_<world> or plain lobby."""
    text = open(path, encoding="utf-8").read()
    out = {}
    for tag, body in re.findall(r"==\s*(\S+).*?\[([^\]]*)\]", text, re.S):
        values = [float(v) for v in body.replace("\n", " ").split(",") if v.strip()]
        name = tag.rsplit("_for_", 1)[1] if "_for_" in tag else "lobby"
        out[name] = np.asarray(values).reshape(-1, 3)[:, :2]
    return out


def measure(world: World, planner: GlobalPlanner | None = None) -> list[float]:
    """Global-path length of every leg: start -> goal 1, goal 1 -> goal 2, ..."""
    planner = planner or GlobalPlanner(world)
    points = [(world.robot_start.x, world.robot_start.y), *world.route]
    return [path_length(planner.plan(a, b)) for a, b in zip(points[:-1], points[1:], strict=True)]


def _geodesic(planner: GlobalPlanner, pool: np.ndarray) -> np.ndarray:
    """(N, N) approximate path lengths between pool points (inf where unreachable)."""
    cost = np.where(planner.free, 1.0, np.inf)
    cells = planner.grid.to_cell(pool)
    table = np.full((len(pool), len(pool)), np.inf)
    for i, c in enumerate(cells):
        dist, _ = MCP_Geometric(cost).find_costs([tuple(c)])
        table[i] = dist[cells[:, 0], cells[:, 1]] * planner.grid.resolution
    return table


def propose(
    world: World,
    pool: np.ndarray,
    prefer: np.ndarray,
    rng: np.random.Generator,
    lo: float,
    hi: float,
    goals: int,
) -> list[tuple[float, float]]:
    """Random walk over the pool; `prefer`-marked points (DRL-VO goals) are drawn 3x as often."""
    planner = GlobalPlanner(world)
    pool = np.vstack([[world.robot_start.x, world.robot_start.y], pool])
    bias = np.concatenate([[0.0], np.where(prefer, 3.0, 1.0)])
    table = _geodesic(planner, pool)
    for _attempt in range(500):
        route, current, used = [], 0, np.zeros(len(pool))
        for _ in range(goals):
            # Screen with a margin: the smoothed path is a little shorter than the grid path.
            ok = (table[current] > lo + 0.5) & (table[current] < hi - 1.0)
            ok[[current, *route[-4:]]] = False
            if not ok.any():
                break
            weights = ok * bias / (1.0 + used)
            current = int(rng.choice(len(pool), p=weights / weights.sum()))
            used[current] += 1
            route.append(current)
        if len(route) < goals:
            continue
        candidate = [tuple(np.round(pool[i], 2)) for i in route]
        trial = _with_route(world, candidate)
        if all(lo <= leg <= hi for leg in measure(trial, planner)):
            return candidate
    raise SystemExit(f"no route found for {world.name}; try another --seed or a larger pool")


def _with_route(world: World, route: list) -> World:
    from dataclasses import replace

    return replace(world, route=tuple(route))


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("worlds", nargs="*", default=list(BUILTIN_WORLDS))
    ap.add_argument("--measure", action="store_true", help="print leg lengths of the routes")
    ap.add_argument("--pool-file", help="goal lists in DRL-VO's [x,y,yaw,...] format (map frame)")
    ap.add_argument("--frame", help="which world's map frame the pool file is in (default: same)")
    ap.add_argument("--samples", type=int, default=40, help="free-space samples added to the pool")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--lo", type=float, default=10.0)
    ap.add_argument("--hi", type=float, default=20.0)
    ap.add_argument("--goals", type=int, default=20)
    args = ap.parse_args(argv)
    for name in args.worlds:
        world = load_world(name)
        if args.measure:
            legs = measure(world)
            print(
                f"{world.name:11s} legs={len(legs)} min={min(legs):.1f} mean={np.mean(legs):.1f}"
                f" max={max(legs):.1f} m  [{', '.join(f'{v:.1f}' for v in legs)}]"
            )
            continue
        rng = np.random.default_rng(args.seed)
        pool = [np.array([[wp.x, wp.y] for wp in world.waypoints]).reshape(-1, 2)]
        pool.append(FreeSpace(world, clearance=0.6).sample(rng, args.samples))
        if args.pool_file:
            lists = read_goal_lists(args.pool_file)
            key = args.frame or name.lower()
            if key in lists:
                pool.append(map_to_world(lists[key], key))
        prefer = np.arange(sum(len(p) for p in pool)) >= len(pool[0]) + len(pool[1])
        points = np.vstack(pool)
        # Keep only pool points a robot can stand on comfortably and reach from the start.
        ok = FreeSpace(world, clearance=0.5).contains(points)
        route = propose(world, points[ok], prefer[ok], rng, args.lo, args.hi, args.goals)
        print(f"# {world.name}: {len(route)} goals")
        print("route:")
        for x, y in route:
            print(f"  - [{x:g}, {y:g}]")
    sys.stdout.flush()


if __name__ == "__main__":
    main()
