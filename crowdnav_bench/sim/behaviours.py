"""Crowd behaviours beyond walking looping routes (what PEDSIM scenarios ask for).

* **Standing groups** (an empty route): members stand where they spawned. Standing means
  keeping to one's spot: a person moving faster than `STEP_BACK_SPEED` only brakes (a zero
  desired velocity); a slower one steps back toward the spot, at the desired speed times
  min(1, distance / `ANCHOR_RADIUS`). The social and obstacle forces still push people, who
  step aside when shoved and then step back.
  Without the pull, the mutual push of a resting cluster spreads it by 1-3 m in 30 s; with it,
  people sway within about 0.2 m of their spot (the velocity-dependent social force keeps them
  moving at a few cm/s, PEDSIM's "dancing").
  Everyone who waits below stands the same way, on the spot where braking from their walking
  speed brings them to rest (position + velocity x relaxation time when the wait begins), so
  nobody steps back after arriving.
* **Waits** (a waypoint's ``wait``): whoever reaches the waypoint stands there for ``wait``
  seconds, then heads for the next waypoint of their route.
* **Queues** (``queue`` as well): one person is served at a time, in order of arrival; each is
  released ``wait`` seconds after the one before (or after arriving, when nobody is ahead). A
  walker counts as arrived within the waypoint's radius or within `JOIN_GAP` of the discs of
  someone waiting there, so a line grows back from the desk. The line does not move up: people
  stand where they joined it.
* **Sinks** (``sink``): whoever reaches one re-enters at their group's spawn area.
* **Sources** (a group's ``source``): members walk their route once and then re-enter at the
  spawn area, so in a crowd of fixed size people keep arriving there.
* **Attractions**: a walker entering an attraction's rectangle stops for its ``dwell`` with
  probability ``share``, decided once per entry from the person's `curiosity`, which steps by
  the golden ratio after every decision (a low-discrepancy sequence: over many entries a person
  stops in a ``share`` of them, with no random draws during the run).

Re-entering moves the body to a free spot in the spawn rectangle (drawn at the time from the
crowd's own generator, which is seeded from the env's at reset), clear of walls, other people
and the robot, and in line of sight of the spawn centre; while no spot is free, the person
stands at the sink and tries again at the next crowd update.

A world without any of these builds no `Behaviours` at all, so its crowd runs exactly the code,
and draws exactly the random numbers, it ran before they existed. The kernels use only + - * /,
comparisons and square roots (no libm transcendental), so runs do not depend on the CPU.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numba
import numpy as np

from crowdnav_bench.sim.navfield import _line_of_sight
from crowdnav_bench.sim.social_force import EdgeGrid, _closest_static
from crowdnav_bench.world.schema import World

JOIN_GAP = 0.3  # m between two discs within which an arriving walker joins a queue's line
ANCHOR_RADIUS = 0.5  # m from one's spot beyond which a standing person steps back at full speed
STEP_BACK_SPEED = 0.3  # m/s: a standing person moving faster only brakes
GOLDEN = 0.6180339887498949  # step of each person's curiosity after an attraction decision
RESPAWN_TRIES = 32  # candidate spots per person and crowd update
_RING = 8  # candidates per ring: each further ring grows the spawn rectangle by 0.25 m a side


@dataclass
class Behaviours:
    """Per-waypoint, per-group and per-attraction tables, and the per-person state."""

    wait: np.ndarray  # (W,) seconds
    queue: np.ndarray  # (W,) bool
    sink: np.ndarray  # (W,) bool
    source: np.ndarray  # (G,) bool
    attractions: np.ndarray  # (A, 6) xmin, xmax, ymin, ymax, dwell, share
    free_at: np.ndarray  # (W,) seconds until each queue serves its next arrival
    wait_left: np.ndarray  # (N,) seconds a person still stands (0: walking)
    waiting_at: np.ndarray  # (N,) waypoint a person waits at, -1 for none (or an attraction)
    seen: np.ndarray  # (N,) attraction a person is inside and has decided on, -1 for none
    curiosity: np.ndarray  # (N,) in [0, 1): stops in an attraction when below its share
    respawn: np.ndarray  # (N,) bool: waiting to re-enter at the spawn area
    home: np.ndarray  # (N, 2) the spot a standing person keeps to
    rng: np.random.Generator | None = None

    @classmethod
    def from_world(cls, world: World) -> Behaviours | None:
        """The world's behaviour tables, or None when it uses none of them."""
        wps, groups = world.waypoints, world.groups
        used = (
            world.attractions
            or any(w.wait or w.queue or w.sink for w in wps)
            or any(g.source or not g.route for g in groups)
        )
        if not used:
            return None
        rows = [
            (a.center[0] - a.size[0] / 2, a.center[0] + a.size[0] / 2,
             a.center[1] - a.size[1] / 2, a.center[1] + a.size[1] / 2, a.dwell, a.share)
            for a in world.attractions
        ]  # fmt: skip
        return cls(
            wait=np.array([w.wait for w in wps], dtype=float),
            queue=np.array([w.queue for w in wps], dtype=bool),
            sink=np.array([w.sink for w in wps], dtype=bool),
            source=np.array([g.source for g in groups], dtype=bool),
            attractions=np.array(rows, dtype=float).reshape(-1, 6),
            free_at=np.zeros(len(wps)),
            **_person_arrays(0),
        )

    def reset(self, pos: np.ndarray, rng: np.random.Generator) -> None:
        """Fresh per-person state for a crowd at `pos`; random draws only for what the world
        has."""
        n = len(pos)
        for name, value in _person_arrays(n).items():
            setattr(self, name, value)
        self.home = np.array(pos, dtype=float).reshape(-1, 2)
        self.free_at[:] = 0.0
        if len(self.attractions):
            self.curiosity = rng.uniform(0.0, 1.0, size=n)
        if self.sink.any() or self.source.any():
            self.rng = np.random.default_rng(rng.integers(1 << 63))

    def standing(self, route_len: np.ndarray, group: np.ndarray) -> np.ndarray:
        """(N,) bool: who stands this update (keeping to their spots)."""
        return (route_len[group] == 0) | (self.wait_left > 0.0) | self.respawn

    def keep_to_spot(self, pos: np.ndarray, vel: np.ndarray, who: np.ndarray) -> np.ndarray:
        """Desired directions (scaled: |d| <= 1) of the people `who` back to their spots."""
        d = self.home[who] - pos[who]
        norm = np.sqrt(d[:, 0] * d[:, 0] + d[:, 1] * d[:, 1])
        v = vel[who]
        braking = v[:, 0] * v[:, 0] + v[:, 1] * v[:, 1] > STEP_BACK_SPEED * STEP_BACK_SPEED
        return np.where(braking[:, None], 0.0, d / np.maximum(norm, ANCHOR_RADIUS)[:, None])


def _person_arrays(n: int) -> dict[str, np.ndarray]:
    return {
        "wait_left": np.zeros(n),
        "waiting_at": np.full(n, -1, dtype=np.int64),
        "seen": np.full(n, -1, dtype=np.int64),
        "curiosity": np.zeros(n),
        "respawn": np.zeros(n, dtype=bool),
        "home": np.zeros((n, 2)),
    }


# ----------------------------------------------------------------------------- routing kernel


@numba.njit(cache=True)
def grid_value(grid, w, x, y, origin, resolution):
    """Waypoint w's walkable-grid distance field at (x, y), clamped to the grid."""
    cx = min(max(int(math.floor((x - origin[0]) / resolution)), 0), grid.shape[1] - 1)
    cy = min(max(int(math.floor((y - origin[1]) / resolution)), 0), grid.shape[2] - 1)
    return grid[w, cx, cy]


@numba.njit(cache=True)
def track_progress(i, w, x, y, best, stuck, dt, progress, distance, origin, resolution):
    """Person i's progress timer toward waypoint w: reset on getting `progress` nearer (walkable
    distance) than ever before, else advanced by dt."""
    d = grid_value(distance, w, x, y, origin, resolution)
    if d < best[i] - progress:
        best[i] = d
        stuck[i] = 0.0
    else:
        stuck[i] += dt


@numba.njit(cache=True)
def _next_waypoint(i, x, y, g, route_pos, waypoint, best, stuck, route_flat, route_start,
                   route_len, source, respawn, distance, origin, resolution):  # fmt: skip
    """Move person i on along its route; a source group's member re-enters after the last."""
    following = route_pos[i] + 1
    if source[g] and following >= route_len[g]:
        respawn[i] = True
        return
    route_pos[i] = following % route_len[g]
    waypoint[i] = route_flat[route_start[g] + route_pos[i]]
    stuck[i] = 0.0
    best[i] = grid_value(distance, waypoint[i], x, y, origin, resolution)


@numba.njit(cache=True)
def _joins_line(i, w, pos, waiting_at, wait_left, reach):
    """Whether person i is within `reach` (centre to centre) of someone waiting at queue w."""
    for j in range(pos.shape[0]):
        if j != i and waiting_at[j] == w and wait_left[j] > 0.0:
            dx, dy = pos[j, 0] - pos[i, 0], pos[j, 1] - pos[i, 1]
            if dx * dx + dy * dy < reach * reach:
                return True
    return False


@numba.njit(cache=True)
def _attraction_at(x, y, attractions):
    for a in range(attractions.shape[0]):
        if (
            attractions[a, 0] <= x <= attractions[a, 1]
            and attractions[a, 2] <= y <= attractions[a, 3]
        ):
            return a
    return -1


@numba.njit(cache=True)
def advance(
    pos, group, route_pos, waypoint, best, stuck, dt, stuck_time, progress, targets, radius,
    route_flat, route_start, route_len, distance, origin, resolution, wait, queue, sink, source,
    attractions, free_at, wait_left, waiting_at, seen, curiosity, respawn, home, join_reach,
    vel, tau,
):  # fmt: skip
    """In place: the plain kernel's progress timers and waypoint switching, plus the waits,
    queues, sinks, sources and attractions of the module docstring."""
    for w in range(free_at.shape[0]):
        free_at[w] = max(free_at[w] - dt, 0.0)
    for i in range(pos.shape[0]):
        g = group[i]
        if route_len[g] == 0 or respawn[i]:
            continue
        x, y = pos[i, 0], pos[i, 1]
        if wait_left[i] > 0.0:
            wait_left[i] -= dt
            if wait_left[i] > 0.0:
                continue
            wait_left[i] = 0.0
            home[i, 0], home[i, 1] = x, y  # for a re-entry due after the last waypoint (at rest)
            stuck[i] = 0.0
            best[i] = grid_value(distance, waypoint[i], x, y, origin, resolution)
            if waiting_at[i] >= 0:  # done at a waypoint; else an attraction: walk on to it
                waiting_at[i] = -1
                _next_waypoint(i, x, y, g, route_pos, waypoint, best, stuck, route_flat,
                               route_start, route_len, source, respawn, distance, origin,
                               resolution)  # fmt: skip
            continue
        w = waypoint[i]
        track_progress(i, w, x, y, best, stuck, dt, progress, distance, origin, resolution)
        dx, dy = targets[w, 0] - x, targets[w, 1] - y
        reached = dx * dx + dy * dy < radius[w] * radius[w]
        if not reached and queue[w]:
            reached = _joins_line(i, w, pos, waiting_at, wait_left, join_reach)
        # A wait beginning now is spent where the person comes to rest when braking from here.
        home[i, 0], home[i, 1] = x + vel[i, 0] * tau, y + vel[i, 1] * tau
        if reached and sink[w]:
            respawn[i] = True
        elif reached and wait[w] > 0.0:
            wait_left[i] = wait[w] + (free_at[w] if queue[w] else 0.0)
            if queue[w]:
                free_at[w] = wait_left[i]
            waiting_at[i] = w
        elif reached or stuck[i] > stuck_time:
            _next_waypoint(i, x, y, g, route_pos, waypoint, best, stuck, route_flat, route_start,
                           route_len, source, respawn, distance, origin, resolution)  # fmt: skip
        else:
            a = _attraction_at(x, y, attractions)
            if a < 0:
                seen[i] = -1
            elif a != seen[i]:
                seen[i] = a
                if curiosity[i] < attractions[a, 5]:
                    wait_left[i] = attractions[a, 4]
                step = curiosity[i] + GOLDEN
                curiosity[i] = step - 1.0 if step >= 1.0 else step


# ----------------------------------------------------------------------------- re-entering


@numba.njit(cache=True)
def _free_spot(cands, centre, pos, skip, robot, keep_robot, keep_ped, keep_wall, grid_origin,
               cell_size, nx, ny, starts, indices, edges, discs):  # fmt: skip
    """Index of the first candidate clear of walls, people (but `skip`) and the robot, and in
    line of sight of `centre`; -1 when none is."""
    sight = _line_of_sight(cands, centre, edges)
    for k in range(cands.shape[0]):
        cx, cy = cands[k, 0], cands[k, 1]
        if not sight[k]:
            continue
        rx, ry = cx - robot[0], cy - robot[1]
        if rx * rx + ry * ry <= keep_robot * keep_robot:
            continue
        clear = True
        for j in range(pos.shape[0]):
            px, py = cx - pos[j, 0], cy - pos[j, 1]
            if j != skip and px * px + py * py < keep_ped * keep_ped:
                clear = False
                break
        if not clear:
            continue
        d = _closest_static(cx, cy, grid_origin, cell_size, nx, ny, starts, indices, edges, discs)
        if d[2] > keep_wall:
            return k
    return -1


def respawn_spots(
    b: Behaviours,
    pos: np.ndarray,
    spawns: np.ndarray,
    halves: np.ndarray,
    group: np.ndarray,
    robot: np.ndarray,
    robot_radius: float,
    ped_radius: float,
    grid: EdgeGrid,
) -> tuple[np.ndarray, np.ndarray]:
    """People flagged to re-enter who found a free spot, and the spots (rows of `pos` updated
    in turn, so two people never land on one spot)."""
    moved, spots = [], []
    grow = 0.25 * (np.arange(RESPAWN_TRIES) // _RING)[:, None]
    for i in np.flatnonzero(b.respawn):
        g = group[i]
        unit = b.rng.uniform(-1.0, 1.0, size=(RESPAWN_TRIES, 2))
        cands = spawns[g] + unit * (halves[g] + grow)
        k = _free_spot(
            cands, spawns[g], pos, i, robot, robot_radius + ped_radius + 0.3,
            2 * ped_radius + 0.05, ped_radius + 0.05, grid.origin, grid.cell_size,
            grid.shape[0], grid.shape[1], grid.starts, grid.indices, grid.edges, grid.discs,
        )  # fmt: skip
        if k >= 0:
            pos[i] = cands[k]
            moved.append(i)
            spots.append(cands[k])
    return np.array(moved, dtype=np.int64), np.array(spots, dtype=float).reshape(-1, 2)
