"""Pedestrian tracks as a robot's people tracker would give them (docs/perception.md).

`Tracker` turns the simulator's crowd and one lidar scan into the observation's tracks for the
modes ``visible`` and ``noisy`` (``ground_truth`` is `Simulator.pedestrian_tracks`, untouched;
``from_scan`` is `crowdnav_bench.sim.scan_tracker`, which reads no ground truth):

* ``visible``: a person is detected when at least ``min_beams`` beams of this scan hit their
  disc first (`Lidar.scan_hits` says which body each beam met), so a person behind a wall, an
  obstacle or another person, or outside the lidar's 270 degrees, is not; and when they are
  within the tracking radius. Detected people are reported with their true position and
  velocity.
* ``noisy``: ``visible``'s detections, each missed with probability ``miss_rate``, at positions
  with Gaussian noise (``position_std`` per axis), with velocities fitted to the track's last
  ``velocity_window`` noisy positions (a least-squares line, so they lag by about half the
  window), and with identity switches: with probability ``switch_rate`` per frame a detected
  person's track passes to the nearest other detected person within ``switch_radius``, who
  hands theirs back (or, with nobody there, the person gets a new track).

Track ids: a detected person keeps their track id when they were last detected at most
``track_gap`` seconds before; a longer absence starts a new track (a new id, no history).
Identity comes from the simulator's person index, so the association is exact; the noise and
switches of ``noisy`` are what a real tracker's mistakes are modelled by.

Randomness: ``noisy`` draws, per frame, one uniform (miss), two normals (position) and one
uniform (switch) for every person in the crowd, detected or not, from the Generator it was
given, so the stream depends only on the frame count. Arithmetic is + - x / and libm's hypot
(as `Simulator.pedestrian_tracks`), no BLAS.
"""

from __future__ import annotations

import math

import numpy as np

from crowdnav_bench.sim.config import PerceptionConfig


class Tracker:
    """The people tracker of one env: `observe` once per observation, `reset` when the robot
    is placed anew (a new crowd or a teleport)."""

    def __init__(self, cfg: PerceptionConfig, tracking_radius: float, max_tracked: int):
        if cfg.mode not in ("visible", "noisy"):
            raise ValueError(f"Tracker makes visible or noisy tracks, not {cfg.mode!r}")
        self.cfg = cfg
        self.radius = float(tracking_radius)
        self.max_tracked = int(max_tracked)
        self.noisy = cfg.mode == "noisy"
        self.rng: np.random.Generator | None = None
        self.reset()

    def reset(self, rng: np.random.Generator | None = None) -> None:
        """Forget every track; ``rng`` (needed by ``noisy``) replaces the noise stream if given."""
        if rng is not None:
            self.rng = rng
        self.track_of: dict[int, int] = {}  # person -> track id
        self.last_seen: dict[int, float] = {}  # track id -> time of its last detection
        self.history: dict[int, list[tuple[float, float, float]]] = {}  # track id -> (t, x, y)
        self.next_id = 0
        self.time: float | None = None
        self.ids = np.full(self.max_tracked, -1, dtype=np.int64)
        self.detected = 0  # people detected at the last frame (reported or beyond the radius)
        self._last: tuple[np.ndarray, np.ndarray] | None = None

    def observe(
        self, time: float, robot: tuple[float, float, float], pos: np.ndarray, vel: np.ndarray,
        hits: np.ndarray,
    ) -> tuple[np.ndarray, np.ndarray]:  # fmt: skip
        """Tracks [x, y, vx, vy] in the robot frame, nearest first, and their mask, at ``time``
        from the crowd's true ``pos``/``vel`` and the scan's per-beam ``hits``; `ids` then holds
        each row's track id (-1 for empty rows). A second call at the same time (a trial reset
        without moving the robot) returns the same tracks."""
        if self.time is not None and time == self.time and self._last is not None:
            return self._last[0].copy(), self._last[1].copy()
        cfg, n = self.cfg, len(pos)
        x, y, yaw = robot
        if n:
            beams = np.bincount(hits[hits >= 0], minlength=n)[:n]
            near = np.hypot(pos[:, 0] - x, pos[:, 1] - y) <= self.radius
            seen = (beams >= cfg.min_beams) & near
        else:
            seen = np.zeros(0, dtype=bool)
        where, speed = pos, vel
        if self.noisy:
            if self.rng is None:
                raise ValueError("perception.mode noisy needs a random Generator (Tracker.reset)")
            miss = self.rng.random(n)
            noise = self.rng.standard_normal((n, 2))
            switch = self.rng.random(n)
            seen &= miss >= cfg.miss_rate
            where = pos + cfg.position_std * noise
        people = np.flatnonzero(seen)
        self._expire(time)
        self._associate(people)
        if self.noisy:
            self._switch(people, where, switch)
        rows = []
        for k in people.tolist():
            track = self.track_of[k]
            self.last_seen[track] = time
            px, py = float(where[k, 0]), float(where[k, 1])
            if self.noisy:
                past = self.history.setdefault(track, [])
                past.append((time, px, py))
                del past[: -cfg.velocity_window]
                vx, vy = fitted_velocity(past)
            else:
                vx, vy = float(speed[k, 0]), float(speed[k, 1])
            rows.append((track, px, py, vx, vy))
        self.time = time
        self.detected = len(rows)
        tracks, mask = self._frame(rows, x, y, yaw)
        self._last = (tracks.copy(), mask.copy())
        return tracks, mask

    def _expire(self, time: float) -> None:
        """Tracks not detected for longer than the gap are dropped (their people get new ids)."""
        gap = self.cfg.track_gap + 1e-9
        dead = {t for t, seen in self.last_seen.items() if time - seen > gap}
        if not dead:
            return
        self.track_of = {k: t for k, t in self.track_of.items() if t not in dead}
        for t in dead:
            del self.last_seen[t]
            self.history.pop(t, None)

    def _associate(self, people: np.ndarray) -> None:
        for k in people.tolist():
            if k not in self.track_of:
                self.track_of[k] = self._new_track()

    def _new_track(self) -> int:
        self.next_id += 1
        return self.next_id - 1

    def _switch(self, people: np.ndarray, where: np.ndarray, draws: np.ndarray) -> None:
        """Identity switches: person k's track goes to the nearest other detected person within
        the switch radius, who takes k's (a swap); with nobody there, k gets a new track."""
        cfg = self.cfg
        for k in people.tolist():
            if not draws[k] < cfg.switch_rate:
                continue
            best, best_d = -1, cfg.switch_radius
            for j in people.tolist():
                if j == k:
                    continue
                d = math.hypot(float(where[j, 0] - where[k, 0]), float(where[j, 1] - where[k, 1]))
                if d <= best_d:
                    best, best_d = j, d
            if best < 0:
                self.track_of[k] = self._new_track()
            else:
                self.track_of[k], self.track_of[best] = self.track_of[best], self.track_of[k]

    def _frame(self, rows: list, x: float, y: float, yaw: float):
        tracks, mask, self.ids = robot_frame(rows, x, y, yaw, self.radius, self.max_tracked)
        return tracks, mask


def robot_frame(rows: list, x: float, y: float, yaw: float, radius: float, m: int):
    """Rows (track id, world x, y, vx, vy) in the robot frame (the rotation of
    `Simulator.pedestrian_tracks`), nearest first (a stable sort), within ``radius``, at most
    ``m``: (tracks (m, 4) float32, mask (m,), ids (m,), -1 for empty rows)."""
    tracks = np.zeros((m, 4), dtype=np.float32)
    mask = np.zeros(m, dtype=np.float32)
    ids = np.full(m, -1, dtype=np.int64)
    c, s = math.cos(yaw), math.sin(yaw)
    rel = []
    for track, px, py, vx, vy in rows:
        dx, dy = px - x, py - y
        rx, ry = c * dx + s * dy, -s * dx + c * dy
        rel.append((math.hypot(rx, ry), track, rx, ry, c * vx + s * vy, -s * vx + c * vy))
    rel.sort(key=lambda r: r[0])  # stable: ties keep the row order
    k = 0
    for dist, track, rx, ry, rvx, rvy in rel:
        if k == m:
            break
        if dist <= radius:
            tracks[k] = (rx, ry, rvx, rvy)
            mask[k] = 1.0
            ids[k] = track
            k += 1
    return tracks, mask, ids


def fitted_velocity(past: list[tuple[float, float, float]]) -> tuple[float, float]:
    """The slope of the least-squares line through a track's (t, x, y) samples; 0 with one."""
    n = len(past)
    if n < 2:
        return 0.0, 0.0
    tm = sum(p[0] for p in past) / n
    xm = sum(p[1] for p in past) / n
    ym = sum(p[2] for p in past) / n
    stt = sum((p[0] - tm) * (p[0] - tm) for p in past)
    if stt <= 0.0:
        return 0.0, 0.0
    sx = sum((p[0] - tm) * (p[1] - xm) for p in past)
    sy = sum((p[0] - tm) * (p[2] - ym) for p in past)
    return sx / stt, sy / stt
