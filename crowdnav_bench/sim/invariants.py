"""Per-step checks of the simulator's invariants over a long run (used by scripts/soak.py).

`Monitor.after_step` looks at the simulator's ground truth after every env step: non-finite
values, pedestrians tunnelling through or overlapping static geometry, pedestrians off the map,
long stretches of standing still or staying put (`Stretches`), and the process's memory. The
thresholds come from a settings object with the attributes of `Limits`.
"""

from __future__ import annotations

import os
from typing import Any, Protocol

import numpy as np

from crowdnav_bench.world.geometry import StaticGeometry, signed_distance
from crowdnav_bench.world.schema import Extent

MAX_EVENTS = 200  # long stretches recorded in detail per world and check
NEAR_MARGIN = 0.5  # m; clearances are recomputed exactly for pedestrians this close to a wall


class Limits(Protocol):
    """The thresholds a `Monitor` reads (scripts/soak.py's `SoakSettings` has them)."""

    penetration_tolerance: float  # m of disc overlap with walls/obstacles allowed
    freeze_speed: float  # m/s; slower than this over one step counts as standing still
    freeze_limit: float  # s of continuous standstill that counts as too long
    confine_radius: float  # m; staying this close to one spot for freeze_limit is a stall
    rss_every: float  # s of simulated time between memory samples
    warmup: float  # s of simulated time before memory must be flat
    slope_min_window: float  # s after the warm-up needed before a memory slope is fitted


def solid_crossings(p0: np.ndarray, p1: np.ndarray, geometry: StaticGeometry) -> np.ndarray:
    """(N,) bool: whether the segment p0[i] -> p1[i] enters a wall, box or disc obstacle.

    A segment enters a convex polygon when it crosses one of its edges or an end lies inside;
    it enters a disc when it passes closer to the centre than the radius.
    """
    p0 = np.asarray(p0, dtype=float).reshape(-1, 2)
    p1 = np.asarray(p1, dtype=float).reshape(-1, 2)
    hit = (signed_distance(geometry, p0) < 0.0) | (signed_distance(geometry, p1) < 0.0)
    edges = geometry.edges
    if len(edges) and len(p0):
        d = (p1 - p0)[:, None, :]  # N, 1, 2
        a, e = edges[None, :, :2], (edges[:, 2:] - edges[:, :2])[None]  # 1, E, 2
        ap = a - p0[:, None, :]
        denom = d[..., 0] * e[..., 1] - d[..., 1] * e[..., 0]
        safe = np.where(np.abs(denom) > 1e-15, denom, 1.0)
        t = (ap[..., 0] * e[..., 1] - ap[..., 1] * e[..., 0]) / safe
        u = (ap[..., 0] * d[..., 1] - ap[..., 1] * d[..., 0]) / safe
        cross = (np.abs(denom) > 1e-15) & (t >= 0) & (t <= 1) & (u >= 0) & (u <= 1)
        hit |= cross.any(axis=1)
    discs = geometry.discs
    if len(discs) and len(p0):
        d = p1 - p0
        c = discs[None, :, :2] - p0[:, None, :]
        dd = np.maximum((d * d).sum(1), 1e-18)[:, None]
        s = np.clip((c * d[:, None, :]).sum(-1) / dd, 0.0, 1.0)
        gap = np.hypot(*(c - s[..., None] * d[:, None, :]).transpose(2, 0, 1))
        hit |= (gap < discs[None, :, 2]).any(axis=1)
    return hit


def outside_extent(pos: np.ndarray, extent: Extent) -> np.ndarray:
    """(N,) bool: positions outside the world's extent (non-finite ones count as outside)."""
    x, y = np.asarray(pos, dtype=float).reshape(-1, 2).T
    inside = (x >= extent.xmin) & (x <= extent.xmax) & (y >= extent.ymin) & (y <= extent.ymax)
    return ~inside


def rss_mb() -> float:
    """Resident set size of this process, MB (Linux /proc, else psutil)."""
    try:
        with open("/proc/self/statm") as f:
            pages = int(f.read().split()[1])
        return pages * os.sysconf("SC_PAGE_SIZE") / 2**20
    except OSError:
        import psutil

        return psutil.Process().memory_info().rss / 2**20


def least_squares_slope(t: list[float], y: list[float]) -> float | None:
    if len(t) < 3:
        return None
    return float(np.polyfit(np.asarray(t), np.asarray(y), 1)[0])


class Stretches:
    """Per-pedestrian stretches of time a condition holds (standing still, staying put).

    Stretches of `idle` pedestrians (whose group's route is one waypoint: they walk to it and
    then mill about it for good, as PEDSIM's idle agents do) are tallied apart: they stand by
    design, so they never fail a check.
    """

    def __init__(self, n: int, idle: np.ndarray, where: np.ndarray | None = None):
        self.start = np.full(n, np.nan)  # start of the running stretch; NaN: none
        self.longest = np.zeros(n)
        self.idle = idle
        self.where = where  # the spot each stretch is about (default: where the pedestrian is)
        self.worst: dict[bool, dict[str, Any] | None] = {False: None, True: None}
        self.events: dict[bool, list[dict[str, Any]]] = {False: [], True: []}  # over the limit
        self.count = {False: 0, True: 0}

    def begin(self, which: np.ndarray, t: float) -> None:
        self.start[which & np.isnan(self.start)] = t

    def running(self, t: float) -> None:
        np.fmax(self.longest, t - self.start, out=self.longest)

    def end(self, which: np.ndarray, t: float, monitor: Monitor) -> None:
        """Close the stretches of `which` at time t, recording the long ones."""
        limit = monitor.s.freeze_limit + 1e-9
        for i in np.flatnonzero(which & ~np.isnan(self.start)):
            length, idle = float(t - self.start[i]), bool(self.idle[i])
            self.longest[i] = max(self.longest[i], length)
            over = length > limit
            record = self.worst[idle] is None or length > self.worst[idle]["s"]
            if over or record:
                spot = None if self.where is None else self.where[i]
                event = {"ped": int(i), "since": round(float(self.start[i]), 3)}
                event |= {"s": round(length, 3), **monitor.describe(int(i), spot)}
                if record:
                    self.worst[idle] = event
                if over:
                    self.count[idle] += 1
                    if len(self.events[idle]) < MAX_EVENTS:
                        self.events[idle].append(event)
        self.start[which] = np.nan

    def summary(self, t: float, monitor: Monitor) -> dict[str, Any]:
        self.end(np.ones(len(self.start), dtype=bool), t, monitor)  # close what still runs
        limit = monitor.s.freeze_limit + 1e-9

        def part(idle: bool) -> dict[str, Any]:
            longest = self.longest[self.idle == idle]
            return {
                "peds": len(longest),
                "max_s": float(longest.max()) if len(longest) else 0.0,
                "peds_over_limit": int((longest > limit).sum()),
                "stretches_over_limit": self.count[idle],
                "worst": self.worst[idle],
                "events": self.events[idle],
            }

        return {**part(False), "idle_by_design": part(True)}


class Monitor:
    """Everything measured in one world, updated after every env step."""

    def __init__(self, s: Limits, env, pos: np.ndarray):
        self.s = s
        self.sim = env.unwrapped.sim
        self.world = env.unwrapped.world
        self.geometry = self.sim.geometry
        self.radius = env.unwrapped.cfg.crowd.radius
        self.dt = env.unwrapped.cfg.control_period
        n = len(pos)
        self.prev = pos.copy()
        self.lower = signed_distance(self.geometry, pos)  # lower bound of each one's clearance
        self.steps = 0
        self.nonfinite = {"steps": 0, "first": None}
        self.tunnel = {"events": 0, "peds": set(), "first": None}
        self.pen = {"max_m": 0.0, "over_tolerance_steps": 0, "worst": None}
        self.outside = {"ped_steps": 0, "peds": set(), "first": None}
        crowd = self.sim.crowd
        routes = [len(set(crowd.routes[g].tolist())) for g in crowd.state.group]
        idle = np.array(routes, dtype=int) == 1  # on a one-waypoint route: idle by design
        self.frozen = Stretches(n, idle)  # slower than freeze_speed, step after step
        self.anchor = pos.copy()  # where each pedestrian's current stall stretch began
        self.stalled = Stretches(n, idle, self.anchor)  # within confine_radius of the anchor
        self.stalled.begin(np.ones(n, dtype=bool), 0.0)
        self.max_speed = 0.0
        self.rss: list[tuple[float, float]] = [(0.0, rss_mb())]
        self.next_rss = s.rss_every

    def after_step(self, obs, reward) -> None:
        sim, s, t = self.sim, self.s, self.sim.time
        pos, vel, r = sim.ped_pos, sim.ped_vel, sim.robot
        self.steps += 1
        arrays = [pos, vel, np.array([r.x, r.y, r.yaw, r.v, r.omega, reward], float)]
        arrays += [np.asarray(v) for v in obs.values()]
        if not all(np.isfinite(a).all() for a in arrays):
            self.nonfinite["steps"] += 1
            if self.nonfinite["first"] is None:
                bad = [k for k, v in obs.items() if not np.isfinite(v).all()]
                self.nonfinite["first"] = {"t": t, "observation_keys": bad}
        # Static surfaces are checked exactly only where they can matter: signed distance is
        # 1-Lipschitz, so `lower` (the last exact distance minus the path walked since) bounds
        # it from below. Nobody farther than radius + NEAR_MARGIN can overlap a wall, and a
        # segment starting farther from every solid than its own length cannot enter one.
        moved = np.hypot(*(pos - self.prev).T)
        maybe = self.lower <= moved
        if maybe.any():
            crossed = np.zeros(len(pos), dtype=bool)
            crossed[maybe] = solid_crossings(self.prev[maybe], pos[maybe], self.geometry)
            if crossed.any():
                idx = np.flatnonzero(crossed)
                self.tunnel["events"] += len(idx)
                self.tunnel["peds"].update(int(i) for i in idx)
                if self.tunnel["first"] is None:
                    i = int(idx[0])
                    self.tunnel["first"] = {
                        "t": t, "ped": i, "from": self.prev[i].tolist(), "to": pos[i].tolist()
                    }  # fmt: skip
        self.lower -= moved
        near = np.flatnonzero(self.lower < self.radius + NEAR_MARGIN)
        if len(near):
            exact = signed_distance(self.geometry, pos[near])
            self.lower[near] = exact
            depth = self.radius - exact
            k = int(np.argmax(depth))
            if depth[k] > self.pen["max_m"]:
                self.pen["max_m"] = float(depth[k])
                i = int(near[k])
                self.pen["worst"] = {"t": t, "ped": i, "at": pos[i].tolist()}
            if depth[k] > s.penetration_tolerance:
                self.pen["over_tolerance_steps"] += 1
        out = outside_extent(pos, self.world.extent)
        if out.any():
            idx = np.flatnonzero(out)
            self.outside["ped_steps"] += len(idx)
            self.outside["peds"].update(int(i) for i in idx)
            if self.outside["first"] is None:
                self.outside["first"] = {"t": t, "ped": int(idx[0]), "at": pos[idx[0]].tolist()}
        speed = moved / self.dt
        if len(speed):
            self.max_speed = max(self.max_speed, float(speed.max()))
        slow = speed < s.freeze_speed
        self.frozen.end(~slow, t - self.dt, self)
        self.frozen.begin(slow, t - self.dt)
        self.frozen.running(t)
        left = np.hypot(*(pos - self.anchor).T) > s.confine_radius
        self.stalled.end(left, t, self)
        self.stalled.begin(left, t)
        self.stalled.running(t)
        self.anchor[left] = pos[left]
        self.prev = pos.copy()
        if t >= self.next_rss - 1e-9:
            self.rss.append((t, rss_mb()))
            self.next_rss += s.rss_every

    def describe(self, i: int, spot: np.ndarray | None = None) -> dict[str, Any]:
        """Where pedestrian i is (or `spot`) and what is round it, for a long stretch's record."""
        pos = self.sim.ped_pos
        at = pos[i] if spot is None else spot
        others = np.delete(np.hypot(*(pos - pos[i]).T), i)
        return {
            "at": [round(float(v), 3) for v in at],
            "waypoint": self.world.waypoints[int(self.sim.crowd.state.waypoint[i])].name,
            "nearest_ped_m": round(float(others.min()), 3) if len(others) else None,
            "wall_clearance_m": round(float(signed_distance(self.geometry, at)[0]), 3),
        }

    def memory(self, sim_time: float) -> dict[str, Any]:
        s = self.s
        warmup = min(s.warmup, sim_time / 6.0)
        self.rss.append((sim_time, rss_mb()))
        warm = [(t, m) for t, m in self.rss if t >= warmup - 1e-9]
        at_warm = warm[0][1] if warm else self.rss[-1][1]
        end = self.rss[-1][1]
        slope = None  # a slope over a few minutes is noise: only from 10 minutes on
        if warm and warm[-1][0] - warm[0][0] >= s.slope_min_window - 1e-9:
            slope = least_squares_slope([t / 3600 for t, _ in warm], [m for _, m in warm])
        return {
            "warmup_s": warmup,
            "rss_start_mb": self.rss[0][1],
            "rss_after_warmup_mb": at_warm,
            "rss_end_mb": end,
            "growth_after_warmup_mb": end - at_warm,
            "slope_mb_per_sim_h": slope,
            "samples": [[round(t, 3), round(m, 3)] for t, m in self.rss],
        }

    def figures(self, sim_time: float) -> dict[str, Any]:
        return {
            "nonfinite": self.nonfinite,
            "tunnelling": {**self.tunnel, "peds": sorted(self.tunnel["peds"])},
            "penetration": self.pen,
            "outside_map": {**self.outside, "peds": sorted(self.outside["peds"])},
            "freeze": self.frozen.summary(sim_time, self),
            "stall": self.stalled.summary(sim_time, self),
            "max_ped_speed_m_s": self.max_speed,
            "memory": self.memory(sim_time),
        }
