"""The crowd's bookkeeping: spawning groups, looping waypoint routes, re-routing when stuck.

Forces live in `social_force`, integration in `physics`; this module decides where each person
is heading and who they are. Waits, queues, sinks, sources, standing groups and attractions are
in `behaviours`, used only by worlds that have them.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numba
import numpy as np

from crowdnav_bench.sim import behaviours
from crowdnav_bench.sim.behaviours import grid_value, track_progress
from crowdnav_bench.sim.config import CrowdConfig
from crowdnav_bench.sim.navfield import NavField, _line_of_sight
from crowdnav_bench.sim.social_force import EdgeGrid
from crowdnav_bench.world.geometry import StaticGeometry, signed_distance
from crowdnav_bench.world.schema import World

_DECIDE_MARGIN = 1e-9  # m; the estimate is within ~1e-14 m of numpy's signed distance


class SpawnError(RuntimeError):
    """The world cannot host the requested crowd."""


@dataclass
class CrowdState:
    """Per-pedestrian arrays (N rows)."""

    group: np.ndarray  # (N,) group index
    route_pos: np.ndarray  # (N,) position within the group's route
    waypoint: np.ndarray  # (N,) current waypoint index into Crowd.targets
    desired_speed: np.ndarray  # (N,)
    best_dist: np.ndarray  # (N,) closest distance to the current waypoint so far
    stuck_for: np.ndarray  # (N,) seconds without progress toward the current waypoint


class Crowd:
    def __init__(self, world: World, cfg: CrowdConfig, geometry: StaticGeometry):
        self.world = world
        self.cfg = cfg
        self.geometry = geometry
        self._edges = np.ascontiguousarray(geometry.edges, dtype=np.float64)
        self._polygons = np.ascontiguousarray(geometry.polygons, dtype=np.float64).reshape(-1, 4, 2)
        self._discs = np.ascontiguousarray(geometry.discs, dtype=np.float64).reshape(-1, 3)
        names = [wp.name for wp in world.waypoints]
        self.targets = np.array([[wp.x, wp.y] for wp in world.waypoints], dtype=float).reshape(
            -1, 2
        )
        self.target_radius = np.array([wp.radius for wp in world.waypoints], dtype=float)
        self.routes = [
            np.array([names.index(n) for n in g.route], dtype=np.int64) for g in world.groups
        ]
        self._route_flat = np.concatenate([*self.routes, np.zeros(0, np.int64)]).astype(np.int64)
        self._route_len = np.array([len(r) for r in self.routes], dtype=np.int64)
        self._route_start = np.concatenate([[0], np.cumsum(self._route_len)[:-1]]).astype(np.int64)
        self.behaviours = behaviours.Behaviours.from_world(world)  # None: plain looping routes
        # Groups' own desired-speed ranges (low, high; NaN: the crowd's distribution), None when
        # no group has one, so such worlds draw exactly the random numbers they drew before.
        self._speeds = None
        if any(g.speed is not None for g in world.groups):
            self._speeds = np.array(
                [g.speed if g.speed is not None else (np.nan, np.nan) for g in world.groups]
            )
        self.state: CrowdState | None = None

    # ----------------------------------------------------------------- spawning
    def spawn(
        self, num: int, rng: np.random.Generator, keep_clear: np.ndarray, keep_clear_radius: float
    ) -> np.ndarray:
        """Positions (num, 2) for a new crowd; the state is reset to match.

        Each group's members are drawn in its spawn rectangle; when it is too small for the group
        (PEDSIM lets agents overlap, pymunk would not), the rectangle grows step by step. A point
        is kept only if it is free of walls, of other people, of `keep_clear` (the robot) and in
        line of sight of the spawn centre, so nobody starts in another room or outside the map.
        """
        sizes = self.world.group_sizes(num)
        r = self.cfg.radius
        positions = np.empty((sum(sizes), 2))
        count = 0
        groups = []
        for gi, (group, size) in enumerate(zip(self.world.groups, sizes, strict=True)):
            centre = np.asarray(group.spawn, dtype=float)
            half = np.asarray(group.spread, dtype=float) / 2.0
            placed = 0
            for _attempt in range(60):
                cand = centre + rng.uniform(-half, half, size=(64, 2))
                ok = self._clear_of_static(cand, r + 0.05)
                ok &= np.linalg.norm(cand - keep_clear, axis=1) > keep_clear_radius + r + 0.3
                ok &= _line_of_sight(cand, centre, self._edges)
                before = count
                count = _place_candidates(cand, ok, positions, count, size - placed, 2 * r + 0.05)
                groups += [gi] * (count - before)
                placed += count - before
                if placed == size:
                    break
                half = half + 0.25
            if placed < size:
                raise SpawnError(
                    f"world {self.world.name!r}: group {gi} spawned only {placed} of {size} "
                    f"pedestrians around {tuple(centre)}"
                )
        pos = positions[:count]
        self._reset_state(np.asarray(groups, dtype=np.int64), rng, pos)
        if self.behaviours is not None:
            self.behaviours.reset(pos, rng)
        return pos

    def _clear_of_static(self, points: np.ndarray, threshold: float) -> np.ndarray:
        """``signed_distance(geometry, points) > threshold``, the same decision for every point:
        a compiled estimate settles the points clearly on one side (it differs from numpy's
        value by a few ulps at most, far inside the margin) and only the points within
        `_DECIDE_MARGIN` of the threshold get numpy's exact evaluation."""
        g = self.geometry
        estimate = _signed_distance_estimate(points, self._polygons, self._discs)
        ok = estimate > threshold
        close = np.abs(estimate - threshold) <= _DECIDE_MARGIN
        if close.any():
            ok[close] = signed_distance(g, points[close]) > threshold
        return ok

    def _reset_state(self, groups: np.ndarray, rng: np.random.Generator, pos: np.ndarray):
        # best_dist starts at infinity: the first update records the real path distance.
        n = len(groups)
        speed = rng.normal(self.cfg.desired_speed_mean, self.cfg.desired_speed_std, size=n)
        speed = np.clip(speed, self.cfg.desired_speed_min, self.cfg.desired_speed_max)
        if self._speeds is not None:  # uniform in the group's range: low + (high - low) * u
            u = rng.uniform(0.0, 1.0, size=n)
            low, high = self._speeds[groups, 0], self._speeds[groups, 1]
            own = ~np.isnan(low)
            speed[own] = low[own] + (high[own] - low[own]) * u[own]
        route_pos = np.zeros(n, dtype=np.int64)
        # Standing groups (empty routes) point at waypoint 0 (if any); nobody reads it.
        waypoint = np.array([r[0] if len(r) else 0 for r in (self.routes[g] for g in groups)],
                            dtype=np.int64)  # fmt: skip
        self.state = CrowdState(groups, route_pos, waypoint, speed, np.full(n, np.inf), np.zeros(n))

    # ----------------------------------------------------------------- routing
    def update_waypoints(
        self, pos: np.ndarray, dt: float, nav: NavField, vel: np.ndarray | None = None
    ) -> None:
        """Advance people who reached their waypoint or made no progress for `stuck_time`.

        Progress is the walkable-grid distance of the nav field, so walking round a wall, which
        first takes one farther away in a straight line, counts as progress. The velocities
        (`vel`, zero if not given) place the spot a person begins to wait at (`behaviours`).
        """
        s, b = self.state, self.behaviours
        if s is None or len(pos) == 0:
            return
        if b is not None:
            behaviours.advance(
                pos, s.group, s.route_pos, s.waypoint, s.best_dist, s.stuck_for, dt,
                self.cfg.stuck_time, self.cfg.stuck_progress, self.targets, self.target_radius,
                self._route_flat, self._route_start, self._route_len, nav.distance, nav.origin,
                nav.resolution, b.wait, b.queue, b.sink, b.source, b.attractions, b.free_at,
                b.wait_left, b.waiting_at, b.seen, b.curiosity, b.respawn, b.home,
                2 * self.cfg.radius + behaviours.JOIN_GAP,
                np.zeros_like(pos) if vel is None else vel, self.cfg.relaxation_time,
            )  # fmt: skip
            return
        _advance_waypoints(
            pos, s.group, s.route_pos, s.waypoint, s.best_dist, s.stuck_for, dt,
            self.cfg.stuck_time, self.cfg.stuck_progress, self.targets, self.target_radius,
            self._route_flat, self._route_start, self._route_len, nav.distance, nav.origin,
            nav.resolution,
        )  # fmt: skip

    def standing_directions(self, pos: np.ndarray, vel: np.ndarray, goal_dir: np.ndarray) -> None:
        """Replace, in place, the desired directions of whoever stands this update by the pull
        back to their spot (`behaviours`); nothing to do without behaviours."""
        if self.behaviours is None or self.state is None:
            return
        who = self.behaviours.standing(self._route_len, self.state.group)
        if who.any():
            goal_dir[who] = self.behaviours.keep_to_spot(pos, vel, who)

    def respawn(
        self, pos: np.ndarray, robot: np.ndarray, robot_radius: float, grid: EdgeGrid
    ) -> np.ndarray:
        """Move whoever is due to re-enter to a free spot of their spawn area (rows of `pos`
        change in place); returns their indices, with their route restarted."""
        b, s = self.behaviours, self.state
        if b is None or s is None or not b.respawn.any():
            return np.zeros(0, dtype=np.int64)
        groups = self.world.groups
        spawns = np.array([g.spawn for g in groups], dtype=float)
        halves = np.array([g.spread for g in groups], dtype=float) / 2.0
        moved, _ = behaviours.respawn_spots(
            b, pos, spawns, halves, s.group, robot, robot_radius, self.cfg.radius, grid
        )
        for i in moved:
            b.home[i] = pos[i]
            route = self.routes[s.group[i]]
            s.route_pos[i], s.waypoint[i] = 0, route[0]
            s.best_dist[i], s.stuck_for[i] = np.inf, 0.0
            b.wait_left[i], b.waiting_at[i], b.seen[i], b.respawn[i] = 0.0, -1, -1, False
        return moved


@numba.njit(cache=True)
def _advance_waypoints(
    pos, group, route_pos, waypoint, best, stuck, dt, stuck_time, progress, targets, radius,
    route_flat, route_start, route_len, distance, origin, resolution,
):  # fmt: skip
    """In place: progress timers, and the next waypoint for whoever reached theirs or is stuck."""
    for i in range(pos.shape[0]):
        w = waypoint[i]
        x, y = pos[i, 0], pos[i, 1]
        track_progress(i, w, x, y, best, stuck, dt, progress, distance, origin, resolution)
        reached = math.hypot(targets[w, 0] - x, targets[w, 1] - y) < radius[w]
        if reached or stuck[i] > stuck_time:
            g = group[i]
            route_pos[i] = (route_pos[i] + 1) % route_len[g]
            waypoint[i] = route_flat[route_start[g] + route_pos[i]]
            stuck[i] = 0.0
            best[i] = grid_value(distance, waypoint[i], x, y, origin, resolution)


@numba.njit(cache=True)
def _signed_distance_estimate(points, polygons, discs):
    """`geometry.signed_distance`'s formula, compiled: sqrt for numpy's hypot, so a value can
    differ from numpy's in the last bits; callers decide near a threshold with numpy's."""
    out = np.empty(points.shape[0])
    for k in range(points.shape[0]):
        px, py = points[k, 0], points[k, 1]
        best = np.inf
        for q in range(polygons.shape[0]):
            dist = np.inf
            inside = True
            for e in range(4):
                ax, ay = polygons[q, e, 0], polygons[q, e, 1]
                f = (e + 1) % 4
                abx, aby = polygons[q, f, 0] - ax, polygons[q, f, 1] - ay
                apx, apy = px - ax, py - ay
                t = (apx * abx + apy * aby) / max(abx * abx + aby * aby, 1e-12)
                t = min(max(t, 0.0), 1.0)
                dx, dy = px - (ax + t * abx), py - (ay + t * aby)
                dist = min(dist, math.sqrt(dx * dx + dy * dy))
                if abx * apy - aby * apx < 0.0:
                    inside = False
            best = min(best, -dist if inside else dist)
        for q in range(discs.shape[0]):
            dx, dy = px - discs[q, 0], py - discs[q, 1]
            best = min(best, math.sqrt(dx * dx + dy * dy) - discs[q, 2])
        out[k] = best
    return out


@numba.njit(cache=True)
def _place_candidates(cand, ok, positions, count, wanted, min_gap):
    """Append to ``positions[:count]``, in order, up to `wanted` of the candidates flagged `ok`
    that keep `min_gap` from everyone placed so far (numpy's norm: sqrt of dx*dx + dy*dy);
    returns the new count."""
    for k in range(cand.shape[0]):
        if wanted == 0:
            break
        if not ok[k]:
            continue
        px, py = cand[k, 0], cand[k, 1]
        clash = False
        for m in range(count):
            dx, dy = positions[m, 0] - px, positions[m, 1] - py
            if math.sqrt(dx * dx + dy * dy) < min_gap:
                clash = True
                break
        if not clash:
            positions[count, 0], positions[count, 1] = px, py
            count += 1
            wanted -= 1
    return count
