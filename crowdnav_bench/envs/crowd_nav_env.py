"""The Gymnasium env: one navigation trial through a running crowd per episode."""

from __future__ import annotations

import math
import os
import time
from collections.abc import Iterable
from dataclasses import dataclass
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from crowdnav_bench.envs.env_setup import (
    build_sim_config,
    make_tracker,
    perception_rng,
    planning_parts,
    resolve_world,
)
from crowdnav_bench.envs.latency import Actuation, parse_latency, step_with_latency
from crowdnav_bench.envs.path_ahead import PathAhead
from crowdnav_bench.envs.render import TopDownRenderer
from crowdnav_bench.envs.versions import STANDARD_VERSION, env_version
from crowdnav_bench.sim.config import SimConfig, config_to_dict
from crowdnav_bench.sim.global_planner import path_length, straight_line
from crowdnav_bench.sim.robot import clip_command
from crowdnav_bench.sim.scan_tracker import ScanTracker
from crowdnav_bench.sim.simulator import Simulator
from crowdnav_bench.world.geometry import obstacle_geometry, static_geometry
from crowdnav_bench.world.schema import Pose, World

PED_SPEED_BOUND = 5.0  # m/s; observed velocities are clipped to this (contacts can exceed v0)
# m; the bound of the goal and path entries of the observation space, the same in every world so
# that a policy trained in one world loads with another's env (SB3 compares the spaces). A world
# file spans at most MAX_EXTENT_SIDE (200 m) a side, so its diagonal + 1 m (about 284 m), the
# clip the values get, stays inside it.
OBS_DISTANCE_BOUND = 300.0

# The entries of the info of `CrowdNavEnv.step` and `reset`, in the order `_info` builds them.
INFO_KEYS: tuple[str, ...] = (
    "outcome", "time", "trial_time", "time_limit", "pose", "goal_world", "distance_to_goal",
    "min_pedestrian_distance", "pedestrian_collision", "static_collision", "contacts",
    "trial_pedestrian_contacts",
)  # fmt: skip


@dataclass(frozen=True)
class RewardConfig:
    """The default shaped reward; DRL-VO's own reward is a wrapper in baselines/drl_vo."""

    progress: float = 1.0  # per metre of distance to the goal gained
    goal: float = 10.0
    collision: float = -10.0
    time: float = -0.01  # per control step


class CrowdNavEnv(gym.Env):
    """Navigate a differential-drive robot to a goal through a social-force crowd.

    ## Description
    A 2D world (pymunk) with thick walls, static obstacles and pedestrians who walk looping
    waypoint routes in groups under the Moussaid-Helbing social-force model and react to the
    robot. The robot is a disc of radius 0.2 m with unicycle kinematics and a velocity smoother.
    Each episode is one trial from a start to a goal; with ``reset(options={"keep_crowd": True,
    ...})`` the crowd keeps running across trials, as in the paper's 20-goal protocol.

    ## Observation Space
    A ``Dict`` of finite ``Box`` es, robot frame x forward / y left (REP-103), SI units:

    * ``scan`` (1080,): lidar ranges over 270 deg, beam i at ``angle_min + i * angle_increment``
      (see ``env_info()["lidar"]``), 0.1-30 m, beams without a hit read ``range_max``.
    * ``pedestrians`` (max_tracked, 4): ground-truth tracks [x, y, vx, vy] within the tracking
      radius, nearest first; velocities are world velocities rotated into the robot frame.
      ``sim_config={"perception": {"mode": "visible"}}`` (or ``"noisy"``) reports only the
      people the lidar sees (and, noisy, with a tracker's errors); ``"from_scan"`` builds the
      tracks from the scan and the prior map alone: docs/perception.md. Each row's track id is
      then in ``env.track_ids``.
    * ``pedestrians_mask`` (max_tracked,): 1 for valid rows.
    * ``goal`` (2,): the trial goal.
    * ``path`` (path_points, 2): the next points of the global path, ``path_spacing`` apart;
      past the goal the rows repeat it. With ``global_plan=False`` it is the straight line.
      The goal and path boxes are ``±OBS_DISTANCE_BOUND`` (300 m) in every world, so the spaces
      (and a policy trained on them) are the same in every world; their values are clipped to
      the world's diagonal + 1 m, which only a goal given outside the world reaches.
    * ``velocity`` (2,): the robot's current (v, omega).

    ## Action Space
    ``Box([v_min, -omega_max], [v_max, omega_max])`` = ``[0, -2] .. [1, 2]``: commanded forward
    speed (m/s) and turn rate (rad/s). An action is any array-like holding exactly two numbers
    (a ``(1, 2)`` batch of one is flattened). Finite values outside the box are clipped to it.
    NaN or inf, or any other number of elements, raise ``ValueError`` (``InvalidCommandError``)
    naming the bad action before anything moves: the env's state is then unchanged.

    ## Rewards
    ``progress * (distance gained toward the goal) + time`` each step, plus ``goal`` on arrival
    and ``collision`` on the robot's own collision (see `RewardConfig`; defaults 1.0, -0.01,
    +10, -10).

    ## Episode End
    ``terminated`` when the robot is within ``goal_tolerance`` (0.5 m) of the goal, touches a
    wall or an obstacle, or causes a pedestrian contact; ``truncated`` when the trial time limit
    passes (default ``60 s + 3 * global-path length / v_max``, or an interaction scenario's own
    limit, docs/interaction_suite.md). ``info["outcome"]`` says which.
    Every robot-pedestrian contact is attributed at its first substep (crowdnav_bench.sim.contacts
    has the rule): a robot-caused one ends the episode (outcome ``pedestrian_collision``), a
    pedestrian-caused one (someone walking into a parked robot, or into its side or back) is
    counted and the episode goes on. ``info["contacts"]`` lists the contacts that began in the
    step (time, place, speeds, bearing, cause); ``info["trial_pedestrian_contacts"]`` counts the
    pedestrian-caused ones of the trial so far.

    ## Info
    ``step`` and ``reset`` return the entries named in `INFO_KEYS`: ``outcome`` (None while the
    trial runs), ``time`` (simulation clock), ``trial_time``, ``time_limit``, ``pose`` (world x,
    y, yaw), ``goal_world``, ``distance_to_goal``, ``min_pedestrian_distance`` (disc gap to the
    nearest person), ``pedestrian_collision``, ``static_collision``, ``contacts`` and
    ``trial_pedestrian_contacts``. The evaluation protocol, the recorder and the DRL-VO reward
    read several of them, so the default is all. ``info_keys`` narrows the dict to the named
    entries, in `INFO_KEYS` order; it changes nothing else the env returns. It is meant for
    vectorised RL training, where ``gym.make_vec(..., vectorization_mode="async")`` pickles
    every worker's info each step and merges it key by key in the parent process:
    ``info_keys=("outcome",)`` keeps what a success rate needs and cuts that parent work
    (docs/performance.md).

    ## Arguments
    * ``world``: built-in name (lobby, cumberland, freiburg, autolab, square, hospital, or an
      interaction scenario such as doorway: docs/interaction_suite.md, where ``reset()`` with no
      start and goal begins the scenario's trial with a fresh crowd), the path of a world file,
      or the path of a PEDSIM scenario (``.xml``, docs/worlds.md).
    * ``num_pedestrians``: crowd size (35 and 55 in the paper).
    * ``global_plan``: path from the prior-map planner (True) or the straight line (False).
    * ``changed_map``: add the world's unmapped obstacles to the simulation; the global plan
      stays on the prior map.
    * ``version``: the env version (see Version History; the gym id's ``-v<N>`` sets it). It
      fixes the crowd's reaction to the robot, the wall force's radius and the global search;
      ``sim_config`` and ``global_search`` given here still override them.
    * ``global_search``: how the global plan is searched, ``"astar"`` or ``"dijkstra"`` (same
      path costs; where several paths are equally cheap they may pick different ones; A* is
      several times faster). None (default): the version's.
    * ``control_period``: seconds per step (0.1); ``sim_config``: a dict of overrides on top of
      the version's settings, e.g. ``{"crowd": {"robot_reaction": "attentive", "radius":
      0.25}}`` (the crowd's reaction to the robot: invisible, pedsim, attentive or wall), or a
      whole `SimConfig`, taken as it is; ``goal_tolerance``;
      ``time_limit`` (seconds, None = from the path length);
      ``min_goal_distance`` / ``max_goal_distance`` for random start/goal pairs;
      ``path_points`` / ``path_spacing``; ``reward``: a `RewardConfig`; ``render_mode``:
      ``"rgb_array"`` or None.
    * ``info_keys``: the info entries to return (see Info), e.g. ``("outcome",)`` or ``()``;
      None (default) returns all of them. An unknown key raises ``ValueError``.
    * ``latency``: ``"none"`` (default, lock-step), ``"fixed:S"`` or ``"measured[:SCALE]"``
      (crowdnav_bench.envs.latency): the action given to ``step`` takes effect S seconds (the
      wall time since the last observation x SCALE, with ``measured``) later, the previous one
      holding meanwhile; ``step`` then runs control periods until the agent is free again and
      returns the observation of that tick, with the reward summed over them.

    ## Version History
    * v0 (standard since 2026-12-21): PEDSIM's own reaction to the robot (``pedsim``: it is one
      more agent of the social force, seen at half its distance, as in the pedsim_ros fork the
      paper used; docs/evaluator.md compares the two), PEDSIM's 0.35 m agent radius in the wall
      force, A* global search. The README's
      commands and new results use it. (The v0 ids first named the env before contacts were
      attributed, when every contact ended the episode; no stored result uses that env.)
    * v1 (2026-12-18): contacts attributed, pedestrian-caused ones do not end the episode; the
      ``attentive`` crowd (nobody walks into the robot), the 0.3 m body radius in the wall
      force and Dijkstra's global search. The
      experiment results stored before 2026-12-21 ran v1 (their run specs say
      ``env_version``; records without one are v1).
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 10}

    def __init__(
        self,
        world: str | os.PathLike | World = "lobby",
        num_pedestrians: int = 35,
        global_plan: bool = True,
        changed_map: bool = False,
        version: int = STANDARD_VERSION,
        global_search: str | None = None,
        control_period: float | None = None,
        sim_config: SimConfig | dict | None = None,
        goal_tolerance: float = 0.5,
        time_limit: float | None = None,
        min_goal_distance: float = 4.0,
        max_goal_distance: float = 20.0,
        path_points: int = 32,
        path_spacing: float = 0.25,
        reward: RewardConfig | None = None,
        render_mode: str | None = None,
        info_keys: Iterable[str] | None = None,
        latency: str | None = None,
    ):
        self.version = env_version(version)
        cfg = build_sim_config(sim_config, control_period, self.version)
        global_search = global_search or self.version.global_search
        self.info_keys = _info_keys(info_keys)
        if render_mode not in (None, "rgb_array"):
            raise ValueError(f"render_mode must be None or 'rgb_array', got {render_mode!r}")
        if int(num_pedestrians) != num_pedestrians or num_pedestrians < 0:
            raise ValueError(f"num_pedestrians must be an integer >= 0, got {num_pedestrians!r}")
        self.world = resolve_world(world)
        self.cfg = cfg
        self.num_pedestrians = int(num_pedestrians)
        self.global_plan = bool(global_plan)
        self.changed_map = bool(changed_map)
        self.goal_tolerance = float(goal_tolerance)
        self.time_limit_setting = time_limit
        self.goal_distance_range = (float(min_goal_distance), float(max_goal_distance))
        self.path_points, self.path_spacing = int(path_points), float(path_spacing)
        self.reward_cfg = reward or RewardConfig()
        self.render_mode = render_mode
        self.sim = Simulator(self.world, cfg, self.num_pedestrians, self.changed_map)
        self.planner, self.free_space = planning_parts(self.world, cfg.robot.radius, global_search)
        self._renderer: TopDownRenderer | None = None
        self._build_spaces()
        self._path: PathAhead | None = None
        self._path_world = np.zeros((0, 2))
        self.goal = np.zeros(2)
        self.trial_time = 0.0
        self.trial_contacts = 0  # pedestrian-caused contacts in the current trial
        self.time_limit = 0.0
        self._prev_goal_dist = 0.0
        # docs/perception.md: None for ground_truth, whose tracks are Simulator.pedestrian_tracks
        ground_truth = cfg.perception.mode == "ground_truth"
        self.tracker = None if ground_truth else make_tracker(cfg, self.world)
        self.track_ids = np.full(cfg.max_tracked, -1, dtype=np.int64)
        self.latency = parse_latency(latency)
        self.actuation = (
            None if self.latency.kind == "none" else Actuation(cfg.substeps, cfg.physics_dt)
        )
        self.returned_at = 0.0  # wall clock when reset last returned (latency "measured")

    # ----------------------------------------------------------------- spaces
    def _build_spaces(self) -> None:
        cfg, e = self.cfg, self.world.extent
        # Goal and path are clipped to the world's diagonal + 1 m, which no point of the world
        # exceeds (only a goal given outside it is cut), and never past the bound of the space.
        span = min(float(math.hypot(e.width, e.height)) + 1.0, OBS_DISTANCE_BOUND)
        bound = OBS_DISTANCE_BOUND
        m, r = cfg.max_tracked, cfg.tracking_radius
        ped_hi = np.tile(np.array([r, r, PED_SPEED_BOUND, PED_SPEED_BOUND], np.float32), (m, 1))
        rob = cfg.robot
        self.observation_space = spaces.Dict(
            {
                "scan": spaces.Box(0.0, cfg.lidar.range_max, (cfg.lidar.num_beams,), np.float32),
                "pedestrians": spaces.Box(-ped_hi, ped_hi, dtype=np.float32),
                "pedestrians_mask": spaces.Box(0.0, 1.0, (m,), np.float32),
                "goal": spaces.Box(-bound, bound, (2,), np.float32),
                "path": spaces.Box(-bound, bound, (self.path_points, 2), np.float32),
                "velocity": spaces.Box(
                    np.array([rob.v_min, -rob.omega_max], np.float32),
                    np.array([rob.v_max, rob.omega_max], np.float32),
                ),
            }
        )
        self.action_space = spaces.Box(
            np.array([rob.v_min, -rob.omega_max], np.float32),
            np.array([rob.v_max, rob.omega_max], np.float32),
        )
        self._span = span

    def env_info(self) -> dict[str, Any]:
        """Static metadata a planner needs (world, robot, lidar, timing), JSON-ready."""
        lidar = self.cfg.lidar
        return {
            "world": self.world.name,
            "control_period": self.cfg.control_period,
            "robot": config_to_dict(self.cfg.robot),
            "pedestrian_radius": self.cfg.crowd.radius,
            "lidar": {
                "angle_min": lidar.angle_min,
                "angle_increment": lidar.angle_increment,
                "range_min": lidar.range_min,
                "range_max": lidar.range_max,
                "num_beams": lidar.num_beams,
            },
            "goal_tolerance": self.goal_tolerance,
            "global_plan": self.global_plan,
            "changed_map": self.changed_map,
            "path_spacing": self.path_spacing,
        }

    # ----------------------------------------------------------------- episode
    def reset(self, *, seed: int | None = None, options: dict | None = None):
        """Start a trial.

        ``options`` (all optional): ``start`` (x, y[, yaw]) and ``goal`` (x, y) of the trial;
        ``keep_crowd=True`` keeps the running crowd (the robot is teleported to ``start`` if
        given, else continues from where it is). Without start/goal a reachable pair is drawn
        from the world's free space; in an interaction scenario the trial is the scenario's:
        from the world's start to its one goal.
        """
        super().reset(seed=seed)
        options = dict(options or {})
        unknown = set(options) - {"start", "goal", "keep_crowd"}
        if unknown:
            raise ValueError(
                f"unknown reset option(s) {sorted(unknown)}; known: start, goal, keep_crowd"
            )
        keep = bool(options.get("keep_crowd", False)) and self._path is not None
        start, goal = self._trial_endpoints(options, keep)
        if keep:
            if start is not None:
                self.sim.place_robot(start)
        else:
            self.sim.reset(self.np_random, start)
        if self.tracker is not None and (not keep or start is not None):
            self.tracker.reset(perception_rng(self.np_random, seed, self.tracker.rng))
        if self.actuation is not None:
            self.actuation.reset()
        self._begin_trial(goal)
        obs, info = self._observation(), self._info(None)
        if self.latency.kind == "measured":
            self.returned_at = time.perf_counter()
        return obs, info

    def _trial_endpoints(self, options: dict, keep: bool) -> tuple[Pose | None, np.ndarray]:
        start = options.get("start")
        goal = options.get("goal")
        if self.world.interaction is not None and start is None and goal is None and not keep:
            start, goal = self.world.robot_start, self.world.route[0]
        if start is not None:
            start = _as_pose(start, "start")
        if goal is None:
            origin = None if start is None and not keep else start
            if origin is None and keep:
                origin = Pose(self.sim.robot.x, self.sim.robot.y, self.sim.robot.yaw)
            start_xy, goal = self._sample_pair(origin)
            if start is None and not keep:
                start = Pose(*start_xy, float(self.np_random.uniform(-math.pi, math.pi)))
        goal = np.asarray(goal, dtype=float).reshape(-1)
        if goal.shape != (2,) or not np.all(np.isfinite(goal)):
            raise ValueError(f"reset option 'goal' must be two finite numbers, got {goal.tolist()}")
        return start, goal

    def _sample_pair(self, origin: Pose | None) -> tuple[np.ndarray, np.ndarray]:
        lo, hi = self.goal_distance_range
        if origin is None:
            return self.free_space.sample_pair(self.np_random, lo, hi)
        here = np.array([origin.x, origin.y])
        for _ in range(1000):
            goal = self.free_space.sample(self.np_random)[0]
            if lo <= np.hypot(*(goal - here)) <= hi:
                return here, goal
        raise ValueError(f"no goal {lo}-{hi} m from {here.tolist()} in world {self.world.name!r}")

    def _begin_trial(self, goal: np.ndarray) -> None:
        here = np.array([self.sim.robot.x, self.sim.robot.y])
        path = self.planner.plan(here, goal) if self.global_plan else straight_line(here, goal)
        self._path_world = path
        self._path = PathAhead(path, self.path_spacing, self.path_points)
        self.goal = goal
        self.trial_time = 0.0
        self.trial_contacts = 0
        if self.time_limit_setting is not None:
            self.time_limit = float(self.time_limit_setting)
        elif self.world.interaction is not None:
            self.time_limit = self.world.interaction.time_limit
        else:
            self.time_limit = 60.0 + 3.0 * path_length(path) / self.cfg.robot.v_max
        self._prev_goal_dist = self._goal_distance()

    def step(self, action):
        if self.actuation is not None:
            return step_with_latency(self, action)
        return self._advance(self.sim.step(action))

    def decide(self, action, latency_us: int) -> None:
        """With a latency: hand over the command decided at this tick, taking effect
        ``latency_us`` microseconds later (`Actuation`); only while ``actuation.free``. A bad
        action raises here, before anything moves."""
        clip_command(action, self.cfg.robot)
        self.actuation.decide(np.asarray(action, dtype=np.float64).reshape(-1), latency_us)

    def tick(self):
        """With a latency: one control period under the commands in force and in flight; the
        same return as ``step``."""
        return self._advance(self.sim.step(*self.actuation.plan_tick()))

    def _advance(self, events):
        self.trial_time = round(self.trial_time + self.cfg.control_period, 9)
        self.trial_contacts += events.pedestrian_caused_contacts
        robot = self.sim.robot
        self._path.update(robot.x, robot.y)
        dist = self._goal_distance()
        rc = self.reward_cfg
        reward = rc.progress * (self._prev_goal_dist - dist) + rc.time
        self._prev_goal_dist = dist
        outcome = None
        if events.pedestrian_collision:
            outcome = "pedestrian_collision"
        elif events.static_collision:
            outcome = "static_collision"
        elif dist <= self.goal_tolerance:
            outcome = "success"
        elif self.trial_time >= self.time_limit - 1e-9:
            outcome = "timeout"
        if outcome == "success":
            reward += rc.goal
        elif outcome in ("pedestrian_collision", "static_collision"):
            reward += rc.collision
        terminated = outcome not in (None, "timeout")
        truncated = outcome == "timeout"
        return (
            self._observation(),
            float(reward),
            terminated,
            truncated,
            self._info(outcome, events),
        )

    def _goal_distance(self) -> float:
        return float(math.hypot(self.goal[0] - self.sim.robot.x, self.goal[1] - self.sim.robot.y))

    # ----------------------------------------------------------------- observation
    def _observation(self) -> dict[str, np.ndarray]:
        sim, robot = self.sim, self.sim.robot
        scan = None
        if self.tracker is None:
            tracks, mask = sim.pedestrian_tracks()
        elif isinstance(self.tracker, ScanTracker):  # the scan, the pose and the map alone
            scan = sim.scan(self.np_random)
            tracks, mask = self.tracker.observe(sim.time, (robot.x, robot.y, robot.yaw), scan)
            self.track_ids = self.tracker.ids.copy()
        else:
            scan, hits = sim.scan_hits(self.np_random)
            tracks, mask = self.tracker.observe(
                sim.time, (robot.x, robot.y, robot.yaw), sim.ped_pos, sim.ped_vel, hits
            )
            self.track_ids = self.tracker.ids.copy()
        vel = tracks[:, 2:]  # clipped in place; maximum then minimum is np.clip without NaNs
        np.minimum(np.maximum(vel, -PED_SPEED_BOUND, out=vel), PED_SPEED_BOUND, out=vel)
        c, s = math.cos(robot.yaw), math.sin(robot.yaw)
        gx, gy = self.goal[0] - robot.x, self.goal[1] - robot.y
        goal = np.array([c * gx + s * gy, -s * gx + c * gy], dtype=np.float32)
        path = self._path.ahead_robot(robot.x, robot.y, robot.yaw).astype(np.float32)
        span = self._span
        for a in (goal, path):
            np.minimum(np.maximum(a, -span, out=a), span, out=a)
        return {
            "scan": sim.scan(self.np_random) if scan is None else scan,
            "pedestrians": tracks,
            "pedestrians_mask": mask,
            "goal": goal,
            "path": path,
            "velocity": np.array([robot.v, robot.omega], dtype=np.float32),
        }

    def _info(self, outcome: str | None, events=None) -> dict[str, Any]:
        robot = self.sim.robot
        info = {
            "outcome": outcome,
            "time": self.sim.time,
            "trial_time": self.trial_time,
            "time_limit": self.time_limit,
            "pose": np.array([robot.x, robot.y, robot.yaw]),
            "goal_world": self.goal.copy(),
            "distance_to_goal": self._goal_distance(),
            "min_pedestrian_distance": self.sim.min_pedestrian_distance(),
            "pedestrian_collision": bool(events and events.pedestrian_collision),
            "static_collision": bool(events and events.static_collision),
            "contacts": [c.to_dict() for c in events.contacts] if events else [],
            "trial_pedestrian_contacts": self.trial_contacts,
        }
        if self.info_keys is INFO_KEYS:
            return info
        return {key: info[key] for key in self.info_keys}  # built whole: a few us, worker-side

    @property
    def global_path(self) -> np.ndarray:
        """The current trial's global path in the world frame."""
        return self._path_world

    # ----------------------------------------------------------------- render
    def render(self):
        if self.render_mode != "rgb_array":
            return None
        if self._renderer is None:
            unmapped = (
                obstacle_geometry(self.world.unmapped_obstacles) if self.changed_map else None
            )
            self._renderer = TopDownRenderer(
                self.world.extent, static_geometry(self.world), unmapped
            )
        robot = self.sim.robot
        angles = self.sim.lidar.angles + robot.yaw
        ranges = self.sim.lidar.scan(robot.pose, self.sim.ped_pos)
        hit = ranges < self.cfg.lidar.range_max
        hits = np.stack([robot.x + ranges * np.cos(angles), robot.y + ranges * np.sin(angles)], 1)
        return self._renderer.frame(
            robot.pose, self.cfg.robot.radius, self.sim.ped_pos, self.cfg.crowd.radius,
            path=self._path_world, goal=self.goal, scan_points=hits[hit],
        )  # fmt: skip


def _as_pose(value, name: str) -> Pose:
    if isinstance(value, Pose):
        return value
    arr = np.asarray(value, dtype=float).reshape(-1)
    if arr.shape not in ((2,), (3,)) or not np.all(np.isfinite(arr)):
        raise ValueError(f"reset option {name!r} must be (x, y) or (x, y, yaw), got {value!r}")
    return Pose(float(arr[0]), float(arr[1]), float(arr[2]) if len(arr) == 3 else 0.0)


def _info_keys(keys: Iterable[str] | None) -> tuple[str, ...]:
    if keys is None:
        return INFO_KEYS
    if isinstance(keys, str):
        keys = (keys,)  # a single name, not its letters
    wanted = set(keys)
    unknown = sorted(wanted - set(INFO_KEYS))
    if unknown:
        raise ValueError(f"unknown info key(s) {unknown}; known: {', '.join(INFO_KEYS)}")
    chosen = tuple(key for key in INFO_KEYS if key in wanted)
    return INFO_KEYS if chosen == INFO_KEYS else chosen
