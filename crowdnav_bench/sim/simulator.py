"""One simulated world: robot, crowd, walls, lidar, stepped at the control period.

`Simulator.step(cmd)` runs one control step (docs/architecture.md, "One control step"): clip
and smooth the command, then for each physics substep compute social forces, hand velocities to
pymunk, step it, record contacts and sweep the robot's motion against static geometry. Sensors
are read on demand.
"""

from __future__ import annotations

import functools
import math
import time
from collections import defaultdict
from dataclasses import dataclass

import numba
import numpy as np

from crowdnav_bench.sim.config import REACTIONS, SimConfig
from crowdnav_bench.sim.contacts import ROBOT as ROBOT_CAUSED
from crowdnav_bench.sim.contacts import Contact
from crowdnav_bench.sim.crowd import Crowd
from crowdnav_bench.sim.lidar import Lidar
from crowdnav_bench.sim.navfield import NavField, build_navfield, desired_directions
from crowdnav_bench.sim.physics import PhysicsWorld, robot_sweep_hits
from crowdnav_bench.sim.robot import RobotState, clip_command, smooth_toward
from crowdnav_bench.sim.social_force import EdgeGrid, crowd_params, social_force_velocities
from crowdnav_bench.world.geometry import StaticGeometry, static_geometry
from crowdnav_bench.world.schema import Pose, World


@dataclass(frozen=True)
class StepEvents:
    """What happened to the robot during one control step."""

    contacts: tuple[Contact, ...]  # pedestrian contacts begun (or turned robot-caused) in it
    static_collision: bool

    @property
    def pedestrian_collision(self) -> bool:
        """A robot-caused pedestrian contact: the robot's own collision."""
        return any(c.cause == ROBOT_CAUSED for c in self.contacts)

    @property
    def pedestrian_caused_contacts(self) -> int:
        return sum(c.cause != ROBOT_CAUSED for c in self.contacts)

    @property
    def collision(self) -> bool:
        return self.pedestrian_collision or self.static_collision


@functools.lru_cache(maxsize=16)
def _static_parts(world: World, changed_map: bool, ped_radius: float, nav_resolution: float):
    """Geometry, edge grid and pedestrian nav field of a world; shared by envs in a process."""
    geometry = static_geometry(world, include_unmapped=changed_map)
    e = world.extent
    bounds = (e.xmin, e.xmax, e.ymin, e.ymax)
    grid = EdgeGrid.build(geometry, bounds, reach=2.0)
    targets = np.array([[w.x, w.y] for w in world.waypoints], dtype=float).reshape(-1, 2)
    nav = build_navfield(grid, bounds, targets, nav_resolution, clearance=ped_radius)
    return geometry, grid, nav


class Simulator:
    def __init__(
        self,
        world: World,
        cfg: SimConfig | None = None,
        num_pedestrians: int = 35,
        changed_map: bool = False,
    ):
        self.world = world
        self.cfg = cfg = cfg or SimConfig()
        self.substeps = cfg.substeps
        self.num_pedestrians = int(num_pedestrians)
        self.changed_map = changed_map
        parts = _static_parts(world, changed_map, cfg.crowd.radius, cfg.crowd.navfield_resolution)
        self.geometry: StaticGeometry = parts[0]
        self.edge_grid: EdgeGrid = parts[1]
        self.navfield: NavField = parts[2]
        self.lidar = Lidar(cfg.lidar, self.geometry.edges, self.geometry.discs, cfg.crowd.radius)
        self.crowd = Crowd(world, cfg.crowd, self.geometry)
        self.physics = PhysicsWorld(
            self.geometry, cfg.robot.radius, cfg.crowd.radius, cfg.crowd.mass
        )
        self._params = crowd_params(cfg.crowd)
        self._reaction = REACTIONS[cfg.crowd.robot_reaction]
        self._crowd_every = round(cfg.crowd.update_period / cfg.physics_dt)
        if (
            self._crowd_every < 1
            or abs(self._crowd_every * cfg.physics_dt - cfg.crowd.update_period) > 1e-9
        ):
            raise ValueError(
                f"crowd.update_period {cfg.crowd.update_period} must be a whole multiple of "
                f"physics_dt {cfg.physics_dt}"
            )
        s = world.robot_start
        self.robot = RobotState(s.x, s.y, s.yaw)
        self.ped_pos = np.zeros((0, 2))
        self.ped_vel = np.zeros((0, 2))
        self.time = 0.0
        self.profile = False
        self.timings: dict[str, float] = defaultdict(float)

    # ----------------------------------------------------------------- set-up
    def reset(self, rng: np.random.Generator, robot_pose: Pose | None = None) -> None:
        """New crowd, robot at `robot_pose` (the world's start by default), clock at zero."""
        pose = robot_pose or self.world.robot_start
        self.place_robot(pose)
        self.ped_pos = self.crowd.spawn(
            self.num_pedestrians, rng, np.array([pose.x, pose.y]), self.cfg.robot.radius
        )
        self.ped_vel = np.zeros_like(self.ped_pos)
        self.physics.set_pedestrians(self.ped_pos)
        self.time = 0.0

    def place_robot(self, pose: Pose) -> None:
        """Teleport the robot, at rest; the crowd keeps its state."""
        self.robot = RobotState(float(pose.x), float(pose.y), float(pose.yaw))
        self.physics.place_robot(self.robot.x, self.robot.y, self.robot.yaw)

    # ----------------------------------------------------------------- stepping
    def step(self, cmd, held=None, switch: int = 0) -> StepEvents:
        """One control period commanding ``cmd``; with ``held``, the substeps before ``switch``
        (0..substeps) still command ``held``, the one in force before (a compute latency)."""
        target = clip_command(cmd, self.cfg.robot)
        if held is not None and switch > 0:
            if not 0 < switch <= self.substeps:
                raise ValueError(f"switch must be 0..{self.substeps} substeps, got {switch!r}")
            first, target = target, clip_command(held, self.cfg.robot)
        else:
            first, switch = target, self.substeps
        dt = self.cfg.physics_dt
        contacts = self.physics.contacts
        contacts.clear()
        swept = False
        body = self.physics.robot_body
        clock = time.perf_counter if self.profile else None
        for k in range(self.substeps):
            t0 = clock() if clock else 0.0
            if k == switch:
                target = first
            smooth_toward(self.robot, target, dt, self.cfg.robot)
            robot_xy = np.array([self.robot.x, self.robot.y])
            robot_vel = self.robot.world_velocity
            crowd_update = k % self._crowd_every == 0 and len(self.ped_pos) > 0
            if crowd_update:
                if k:  # positions moved since the last read
                    self.ped_pos, self.ped_vel = self.physics.pedestrian_state()
                new_vel = self._crowd_velocities(robot_xy, robot_vel)
            t1 = clock() if clock else 0.0
            if crowd_update:
                self.physics.set_velocities(new_vel, robot_vel)
            else:
                body.velocity = (robot_vel[0], robot_vel[1])
            body.angular_velocity = self.robot.omega
            self.physics.time = round(self.time + (k + 1) * dt, 9)
            self.physics.space.step(dt)
            x, y = body.position
            self.robot.x, self.robot.y, self.robot.yaw = x, y, body.angle
            if robot_sweep_hits(self.edge_grid, robot_xy, (x, y), self.cfg.robot.radius):
                swept = True
            if clock:
                t2 = clock()
                self.timings["social_force"] += t1 - t0
                self.timings["physics"] += t2 - t1
        t0 = clock() if clock else 0.0
        if len(self.ped_pos):
            self.ped_pos, self.ped_vel = self.physics.pedestrian_state()
        if clock:
            self.timings["physics"] += clock() - t0
        self.robot.yaw = math.remainder(self.robot.yaw, 2 * math.pi)
        self.time = round(self.time + self.cfg.control_period, 9)
        return StepEvents(tuple(contacts.pedestrian), contacts.static or swept)

    def _crowd_velocities(self, robot_xy: np.ndarray, robot_vel: np.ndarray) -> np.ndarray:
        """Route bookkeeping, then the social-force model's velocities for the next period."""
        crowd, nav, grid = self.crowd, self.navfield, self.edge_grid
        crowd.update_waypoints(self.ped_pos, self.cfg.crowd.update_period, nav, self.ped_vel)
        if crowd.behaviours is not None:  # sinks and sources: people re-enter at spawn areas
            moved = crowd.respawn(self.ped_pos, robot_xy, self.cfg.robot.radius, grid)
            if len(moved):
                self.ped_vel[moved] = 0.0
                self.physics.move_pedestrians(moved, self.ped_pos[moved])
        st = crowd.state
        if len(nav.targets):
            goal_dir = desired_directions(
                self.ped_pos, st.waypoint, nav.targets, nav.origin, nav.resolution, nav.visible,
                nav.direction,
            )  # fmt: skip
        else:  # only standing groups
            goal_dir = np.zeros_like(self.ped_pos)
        crowd.standing_directions(self.ped_pos, self.ped_vel, goal_dir)  # who waits or stands
        return social_force_velocities(
            self.ped_pos, self.ped_vel, goal_dir, st.desired_speed, robot_xy, robot_vel,
            self.cfg.robot.radius, self._reaction, self._params, self.cfg.crowd.update_period,
            grid.origin, grid.cell_size, grid.shape[0], grid.shape[1], grid.starts, grid.indices,
            grid.edges, grid.discs,
        )  # fmt: skip

    # ----------------------------------------------------------------- sensors
    def scan(self, rng: np.random.Generator | None = None) -> np.ndarray:
        t0 = time.perf_counter() if self.profile else 0.0
        ranges = self.lidar.scan(self.robot.pose, self.ped_pos, rng)
        if self.profile:
            self.timings["lidar"] += time.perf_counter() - t0
        return ranges

    def scan_hits(self, rng: np.random.Generator | None = None) -> tuple[np.ndarray, np.ndarray]:
        """`scan`'s ranges and the pedestrian each beam hit first (-1: none), `Lidar.scan_hits`."""
        t0 = time.perf_counter() if self.profile else 0.0
        ranges, hits = self.lidar.scan_hits(self.robot.pose, self.ped_pos, rng)
        if self.profile:
            self.timings["lidar"] += time.perf_counter() - t0
        return ranges, hits

    def pedestrian_tracks(self) -> tuple[np.ndarray, np.ndarray]:
        """Ground-truth tracks [x, y, vx, vy] in the robot frame, nearest first, plus mask."""
        m = self.cfg.max_tracked
        if len(self.ped_pos) == 0:
            return np.zeros((m, 4), dtype=np.float32), np.zeros(m, dtype=np.float32)
        c, s = math.cos(self.robot.yaw), math.sin(self.robot.yaw)
        return _tracks(
            self.ped_pos, self.ped_vel, self.robot.x, self.robot.y, c, s,
            self.cfg.tracking_radius, m,
        )  # fmt: skip

    def min_pedestrian_distance(self) -> float:
        """Gap between the robot's and the nearest pedestrian's discs (inf without people)."""
        if len(self.ped_pos) == 0:
            return math.inf
        d = np.hypot(self.ped_pos[:, 0] - self.robot.x, self.ped_pos[:, 1] - self.robot.y)
        return float(d.min() - self.cfg.robot.radius - self.cfg.crowd.radius)


@numba.njit(cache=True)
def _tracks(pos, vel, x, y, c, s, radius, m):
    """`Simulator.pedestrian_tracks` in one compiled pass, numpy's arithmetic term for term: the
    rotation written out (`@` would call OpenBLAS, whose dgemm kernel, FMA or not, depends on the
    CPU: issue 19), the distance from libm's hypot as np.hypot, a stable sort by distance."""
    n = pos.shape[0]
    rel = np.empty((n, 2))
    rot = np.empty((n, 2))
    dist = np.empty(n)
    for i in range(n):
        dx, dy = pos[i, 0] - x, pos[i, 1] - y
        vx, vy = vel[i, 0], vel[i, 1]
        rel[i, 0], rel[i, 1] = c * dx + s * dy, -s * dx + c * dy
        rot[i, 0], rot[i, 1] = c * vx + s * vy, -s * vx + c * vy
        dist[i] = math.hypot(rel[i, 0], rel[i, 1])
    order = np.argsort(dist, kind="mergesort")
    tracks = np.zeros((m, 4), dtype=np.float32)
    mask = np.zeros(m, dtype=np.float32)
    k = 0
    for i in order:
        if k == m:
            break
        if dist[i] <= radius:
            tracks[k, 0], tracks[k, 1] = rel[i, 0], rel[i, 1]
            tracks[k, 2], tracks[k, 3] = rot[i, 0], rot[i, 1]
            mask[k] = 1.0
            k += 1
    return tracks, mask
