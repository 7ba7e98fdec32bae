"""The field's metric set beyond the paper's, per trial and per run (docs/evaluator.md, Metrics).

Francis et al. 2023 ("Principles and Guidelines for Evaluating Social Robot Navigation
Algorithms", Table 1) list them; robot_sf implements most of them. Per trial `SocialMeter` reads
the states the protocol sees after every control step (the robot's position, the pedestrians'
positions, velocities and current waypoints, the world's static geometry) and keeps running
sums; nothing per step is stored. The robot's velocity is the finite difference of its position
over one control period, its acceleration and jerk the next differences of that: the velocity
actually driven (contacts included), from the same positions as the path length.

Everything stored is computed from + - * / and sqrt on float64 in a fixed order (numpy
elementwise operations and reductions, Python sums in step order): no libm function, so a seed
gives the same bits on every machine.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numba
import numpy as np

STALL_SPEED = 0.05  # m/s: slower than this, not at the goal, is stalled (Francis et al.)
PROGRESS_WINDOW = 5.0  # s: failure to progress is judged over consecutive windows this long
PROGRESS_MIN = 0.1  # m: a window must bring the robot this much nearer its goal (robot_sf's)
INTIMATE, PERSONAL, SOCIAL = 0.45, 1.2, 3.6  # m, Hall's zones, edge to edge
NEAR = SOCIAL  # m: pedestrians this close (edge to edge) count in the pedestrian delay


@dataclass(frozen=True)
class Crowd:
    """What the meters read of the crowd after a step (N rows each)."""

    pos: np.ndarray  # (N, 2)
    vel: np.ndarray  # (N, 2)
    waypoint: np.ndarray  # (N,) int: current waypoint index
    target: np.ndarray  # (N, 2): that waypoint's position
    desired_speed: np.ndarray  # (N,)
    walking: np.ndarray  # (N,) bool: on a route, not standing, waiting or re-entering


def crowd_state(sim, on_route: np.ndarray | None = None) -> Crowd | None:
    """The simulator's crowd as `Crowd` (copies: the simulator changes its arrays in place).
    ``on_route``: who has a route (a trial's meter computes it once; groups do not change)."""
    st = sim.crowd.state
    if st is None or not len(sim.ped_pos):
        return None
    crowd = sim.crowd
    if on_route is None:
        on_route = np.array([len(r) for r in crowd.routes], dtype=np.int64)[st.group] > 0
    walking = on_route
    b = crowd.behaviours
    if b is not None:  # standing, waiting or about to re-enter (`Behaviours.standing`)
        walking = on_route & (b.wait_left <= 0.0) & ~b.respawn
    waypoint = st.waypoint.copy()
    # A world of standing groups alone has no waypoint to look up (nobody walks there).
    target = crowd.targets[waypoint] if len(crowd.targets) else np.zeros((len(waypoint), 2))
    return Crowd(sim.ped_pos.copy(), sim.ped_vel, waypoint, target, st.desired_speed,
                 walking)  # fmt: skip


def polyline_length(path: np.ndarray) -> float:
    p = np.asarray(path, dtype=float).reshape(-1, 2)
    if len(p) < 2:
        return 0.0
    d = p[1:] - p[:-1]
    return float(np.sqrt(d[:, 0] * d[:, 0] + d[:, 1] * d[:, 1]).sum())


def reference_path_length(env) -> float:
    """The SPL reference of the env's current trial: the prior-map global path from where the
    robot starts to the goal (planned here when the trial runs without a global plan; the
    straight line where the prior map has no path)."""
    if env.global_plan:
        return polyline_length(env.global_path)
    from crowdnav_bench.sim.global_planner import NoPathError

    here = np.array([env.sim.robot.x, env.sim.robot.y])
    try:
        path = env.planner.plan(here, env.goal)
    except NoPathError:
        path = np.stack([here, env.goal])
    return polyline_length(path)


class StaticClearance:
    """Distance from a point to a world's walls and obstacles (negative inside one): the signed
    distance of `crowdnav_bench.world.geometry`, from sqrt instead of libm's hypot."""

    def __init__(self, polygons: np.ndarray, discs: np.ndarray):
        poly = np.asarray(polygons, dtype=float).reshape(-1, 4, 2)
        self.a = np.ascontiguousarray(poly.reshape(-1, 2))
        self.ab = np.ascontiguousarray((np.roll(poly, -1, axis=1) - poly).reshape(-1, 2))
        self.ab2 = np.maximum(self.ab[:, 0] * self.ab[:, 0] + self.ab[:, 1] * self.ab[:, 1], 1e-12)
        self.discs = np.ascontiguousarray(np.asarray(discs, dtype=float).reshape(-1, 3))

    def __call__(self, x: float, y: float) -> float:
        return _clearance(float(x), float(y), self.a, self.ab, self.ab2, self.discs)


@numba.njit(cache=True)
def _clearance(x, y, a, ab, ab2, discs):
    best = math.inf
    for p in range(a.shape[0] // 4):
        inside, d2min = True, math.inf
        for e in range(4 * p, 4 * p + 4):
            apx, apy = x - a[e, 0], y - a[e, 1]
            t = min(max((apx * ab[e, 0] + apy * ab[e, 1]) / ab2[e], 0.0), 1.0)
            dx, dy = apx - t * ab[e, 0], apy - t * ab[e, 1]
            d2min = min(d2min, dx * dx + dy * dy)
            if ab[e, 0] * apy - ab[e, 1] * apx < 0.0:  # right of a CCW edge: outside
                inside = False
        d = math.sqrt(d2min)
        best = min(best, -d if inside else d)
    for k in range(discs.shape[0]):
        dx, dy = x - discs[k, 0], y - discs[k, 1]
        best = min(best, math.sqrt(dx * dx + dy * dy) - discs[k, 2])
    return best


@numba.njit(cache=True)
def _ttc(rx, ry, wx, wy, reach):
    """Time until discs ``reach`` apart touch: `time_to_collision` for one pair."""
    c = rx * rx + ry * ry - reach * reach
    if c <= 0.0:
        return 0.0
    b = rx * wx + ry * wy
    if b >= 0.0:
        return math.inf
    disc = b * b - (wx * wx + wy * wy) * c
    if disc < 0.0:
        return math.inf
    return c / (math.sqrt(disc) - b)


@numba.njit(cache=True)
def _ttc_array(rel, rel_vel, reach):
    out = np.empty(rel.shape[0])
    for i in range(rel.shape[0]):
        out[i] = _ttc(rel[i, 0], rel[i, 1], rel_vel[i, 0], rel_vel[i, 1], reach)
    return out


def time_to_collision(rel: np.ndarray, rel_vel: np.ndarray, reach: float) -> np.ndarray:
    """(N,) time until discs ``reach`` apart (sum of radii) touch at constant velocities: the
    smallest t >= 0 with |rel + rel_vel t| = reach; 0 when they touch already, inf if never.

    ``rel``: the pedestrian's position minus the robot's; ``rel_vel``: its velocity minus the
    robot's. The root is c / (-b + sqrt(b^2 - a c)) (a = |w|^2, b = r.w, c = |r|^2 - reach^2),
    the form that does not cancel."""
    rel = np.ascontiguousarray(rel, dtype=np.float64).reshape(-1, 2)
    return _ttc_array(rel, np.ascontiguousarray(rel_vel, dtype=np.float64), float(reach))


@numba.njit(cache=True)
def _crowd_step(x, y, vx, vy, pos, vel, reach, near, near_gap, have_before, before_pos,
                before_wp, before_walking, waypoint, walking, target, speed, dt):  # fmt: skip
    """One step's crowd figures: the nearest gap, the smallest time to collision, and the
    delay and count of the people who were near before the step (``near``, then updated in
    place to who is near now), walked it toward an unchanged waypoint."""
    nearest, ttc, delay, counted = math.inf, math.inf, 0.0, 0
    for i in range(pos.shape[0]):
        rx, ry = pos[i, 0] - x, pos[i, 1] - y
        gap = math.sqrt(rx * rx + ry * ry) - reach
        nearest = min(nearest, gap)
        ttc = min(ttc, _ttc(rx, ry, vel[i, 0] - vx, vel[i, 1] - vy, reach))
        if (have_before and near[i] and before_walking[i] and walking[i]
                and before_wp[i] == waypoint[i]):  # fmt: skip
            ax, ay = target[i, 0] - before_pos[i, 0], target[i, 1] - before_pos[i, 1]
            bx, by = target[i, 0] - pos[i, 0], target[i, 1] - pos[i, 1]
            progress = math.sqrt(ax * ax + ay * ay) - math.sqrt(bx * bx + by * by)
            delay += dt - progress / speed[i]
            counted += 1
        near[i] = gap < near_gap
    return nearest, ttc, delay, counted


class SocialMeter:
    """One trial's SPL, time to collision, smoothness, stalls, progress, clearance, zones and
    pedestrian delay, step by step (docs/evaluator.md, Metrics)."""

    def __init__(
        self,
        start: Sequence[float],
        goal: Sequence[float],
        dt: float,
        reference_length: float,
        robot_radius: float,
        ped_radius: float,
        goal_tolerance: float,
        clearance: StaticClearance | None = None,
        crowd: Crowd | None = None,
    ):
        self.dt, self.reference_length = float(dt), float(reference_length)
        self.goal = (float(goal[0]), float(goal[1]))
        self.reach = float(robot_radius) + float(ped_radius)
        self.robot_radius, self.goal_tolerance = float(robot_radius), float(goal_tolerance)
        self.clearance = clearance
        self.prev = (float(start[0]), float(start[1]))
        self.crowd = crowd
        self.near: np.ndarray | None = None  # who was within NEAR before the step
        self.vel: tuple[float, float] | None = None
        self.acc: tuple[float, float] | None = None
        self.acc_sum = self.acc_max = self.jerk_sum = self.jerk_max = 0.0
        self.acc_n = self.jerk_n = 0
        self.steps = self.stalled = self.progress_failures = 0
        self.window = max(round(PROGRESS_WINDOW / self.dt), 1)
        self.window_start = self._goal_distance(*self.prev)
        self.min_ttc = math.inf
        self.min_clear, self.clear_sum = math.inf, 0.0
        self.zones = [0, 0, 0]
        self.delay, self.exposure = 0.0, 0
        self._on_route: np.ndarray | None = None
        if crowd is not None:
            self.near = self._gaps(self.prev, crowd) < NEAR

    @classmethod
    def for_env(cls, env, start: Sequence[float], clearance: StaticClearance | None = None):
        cfg = env.cfg
        if clearance is None:
            clearance = StaticClearance(env.sim.geometry.polygons, env.sim.geometry.discs)
        return cls(start, env.goal, cfg.control_period, reference_path_length(env),
                   cfg.robot.radius, cfg.crowd.radius, env.goal_tolerance, clearance,
                   crowd_state(env.sim))  # fmt: skip

    def _goal_distance(self, x: float, y: float) -> float:
        dx, dy = self.goal[0] - x, self.goal[1] - y
        return math.sqrt(dx * dx + dy * dy)

    def _gaps(self, xy, crowd: Crowd) -> np.ndarray:
        rx, ry = crowd.pos[:, 0] - xy[0], crowd.pos[:, 1] - xy[1]
        return np.sqrt(rx * rx + ry * ry) - self.reach

    def step_env(self, env) -> None:
        sim = env.sim
        if self._on_route is None and sim.crowd.state is not None:
            routes = np.array([len(r) for r in sim.crowd.routes], dtype=np.int64)
            self._on_route = routes[sim.crowd.state.group] > 0
        self.step((sim.robot.x, sim.robot.y), crowd_state(sim, self._on_route))

    def step(self, xy: Sequence[float], crowd: Crowd | None = None) -> None:
        """One control step: the robot's position after it and the crowd after it."""
        x, y, dt = float(xy[0]), float(xy[1]), self.dt
        vel = ((x - self.prev[0]) / dt, (y - self.prev[1]) / dt)
        if self.vel is not None:
            acc = ((vel[0] - self.vel[0]) / dt, (vel[1] - self.vel[1]) / dt)
            a = math.sqrt(acc[0] * acc[0] + acc[1] * acc[1])
            self.acc_sum, self.acc_max = self.acc_sum + a, max(self.acc_max, a)
            self.acc_n += 1
            if self.acc is not None:
                jx, jy = (acc[0] - self.acc[0]) / dt, (acc[1] - self.acc[1]) / dt
                j = math.sqrt(jx * jx + jy * jy)
                self.jerk_sum, self.jerk_max = self.jerk_sum + j, max(self.jerk_max, j)
                self.jerk_n += 1
            self.acc = acc
        self.vel, self.prev = vel, (x, y)
        self.steps += 1
        goal_distance = self._goal_distance(x, y)
        if (
            math.sqrt(vel[0] * vel[0] + vel[1] * vel[1]) < STALL_SPEED
            and goal_distance > self.goal_tolerance
        ):
            self.stalled += 1
        if self.steps % self.window == 0:
            if self.window_start - goal_distance < PROGRESS_MIN:
                self.progress_failures += 1
            self.window_start = goal_distance
        if self.clearance is not None:
            c = self.clearance(x, y) - self.robot_radius
            self.min_clear, self.clear_sum = min(self.min_clear, c), self.clear_sum + c
        if crowd is not None and len(crowd.pos):
            self._crowd_step((x, y), vel, crowd)
        self.crowd = crowd

    def _crowd_step(self, xy, vel, crowd: Crowd) -> None:
        before = self.crowd
        same = before is not None and self.near is not None and len(before.pos) == len(crowd.pos)
        if not same:
            self.near = np.zeros(len(crowd.pos), dtype=np.bool_)
            before = crowd
        nearest, ttc, delay, counted = _crowd_step(
            xy[0], xy[1], vel[0], vel[1], crowd.pos, crowd.vel, self.reach, self.near, NEAR,
            same, before.pos, before.waypoint, before.walking, crowd.waypoint, crowd.walking,
            crowd.target, crowd.desired_speed, self.dt,
        )  # fmt: skip
        for k, bound in enumerate((INTIMATE, PERSONAL, SOCIAL)):
            if nearest < bound:
                self.zones[k] += 1
                break
        self.min_ttc = min(self.min_ttc, ttc)
        self.delay += delay
        self.exposure += counted

    def record(self, success: bool, path_length: float) -> dict[str, Any]:
        ref, dt = self.reference_length, self.dt
        longest = max(path_length, ref)
        spl = (ref / longest if longest > 0 else 1.0) if success else 0.0
        return {
            "spl": spl,
            "reference_path_length": ref,
            "min_time_to_collision": None if math.isinf(self.min_ttc) else self.min_ttc,
            "mean_acceleration": self.acc_sum / self.acc_n if self.acc_n else None,
            "max_acceleration": self.acc_max if self.acc_n else None,
            "mean_jerk": self.jerk_sum / self.jerk_n if self.jerk_n else None,
            "max_jerk": self.jerk_max if self.jerk_n else None,
            "stalled_time": round(self.stalled * dt, 9),
            "progress_failures": self.progress_failures,
            "min_static_clearance": None if math.isinf(self.min_clear) else self.min_clear,
            "mean_static_clearance": (
                self.clear_sum / self.steps if math.isfinite(self.min_clear) else None
            ),
            "intimate_zone_time": round(self.zones[0] * dt, 9),
            "personal_zone_time": round(self.zones[1] * dt, 9),
            "social_zone_time": round(self.zones[2] * dt, 9),
            "pedestrian_delay": self.delay,
            "pedestrian_exposure": round(self.exposure * dt, 9),
        }


# Run-level figures: key -> (trial key, how trials combine). Means and extremes skip trials
# without a value (no pedestrians, no steps); totals add every trial.
def _values(trials, key):
    return [t[key] for t in trials if t.get(key) is not None]


def _mean(values):
    return float(np.mean(values)) if values else None


def social_summary(trials: Sequence[Mapping[str, Any]]) -> dict[str, Any]:
    """This module's per-run figures from the trial records (ordered by trial index); None
    where no trial has a value (records from before these metrics included)."""
    if not any("spl" in t for t in trials):
        trials = []
    ttc = _values(trials, "min_time_to_collision")
    clear = _values(trials, "min_static_clearance")
    delay = sum(t["pedestrian_delay"] for t in trials)
    exposure = sum(t["pedestrian_exposure"] for t in trials)
    acc, jerk = _values(trials, "max_acceleration"), _values(trials, "max_jerk")

    def total(key, ndigits=9):
        return round(sum(t[key] for t in trials), ndigits) if trials else None

    return {
        "spl": _mean([t["spl"] for t in trials]),
        "min_time_to_collision": min(ttc) if ttc else None,
        "mean_min_time_to_collision": _mean(ttc),
        "mean_acceleration": _mean(_values(trials, "mean_acceleration")),
        "max_acceleration": max(acc) if acc else None,
        "mean_jerk": _mean(_values(trials, "mean_jerk")),
        "max_jerk": max(jerk) if jerk else None,
        "stalled_time": total("stalled_time"),
        "progress_failures": sum(t["progress_failures"] for t in trials) if trials else None,
        "min_static_clearance": min(clear) if clear else None,
        "mean_static_clearance": _mean(_values(trials, "mean_static_clearance")),
        "intimate_zone_time": total("intimate_zone_time"),
        "personal_zone_time": total("personal_zone_time"),
        "social_zone_time": total("social_zone_time"),
        "pedestrian_delay": delay if trials else None,
        "pedestrian_delay_fraction": delay / exposure if exposure else None,
    }
