"""Settings of the simulator, one dataclass per part; defaults are the benchmark's
(docs/architecture.md, "Rules the code keeps").

Every field is recorded in result files, so changing a default changes the benchmark: bump the
env version when you do.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field, fields, is_dataclass

# The crowd's reaction to the robot: level name -> the code the social-force kernel takes.
REACTIONS = {"invisible": 0, "pedsim": 1, "attentive": 2, "wall": 3}


@dataclass(frozen=True)
class RobotConfig:
    radius: float = 0.2
    v_max: float = 1.0  # m/s, forward only
    v_min: float = 0.0
    omega_max: float = 2.0  # rad/s
    accel_max: float = 1.0  # m/s^2, velocity smoother
    alpha_max: float = 4.0  # rad/s^2, velocity smoother

    def __post_init__(self):
        if not 0.05 <= self.radius <= 1.0:
            raise ValueError(f"robot.radius must be 0.05..1.0 m, got {self.radius!r}")


@dataclass(frozen=True)
class LidarConfig:
    num_beams: int = 1080
    fov: float = 1.5 * math.pi  # 270 degrees, centred on the robot's heading
    range_min: float = 0.1
    range_max: float = 30.0
    noise_std: float = 0.0  # metres; seeded from the env's np_random when > 0

    @property
    def angle_min(self) -> float:
        return -self.fov / 2.0

    @property
    def angle_increment(self) -> float:
        return self.fov / self.num_beams


@dataclass(frozen=True)
class CrowdConfig:
    """Social-force pedestrians with PEDSIM's Moussaid-Helbing parameters."""

    radius: float = 0.3
    desired_speed_mean: float = 1.34
    desired_speed_std: float = 0.26
    desired_speed_min: float = 0.5
    desired_speed_max: float = 2.0
    relaxation_time: float = 0.5  # tau, s
    force_desired: float = 1.0
    force_social: float = 5.1
    force_obstacle: float = 10.0
    obstacle_sigma: float = 0.2  # m
    # m: the agent radius PEDSIM subtracts in its wall force (libpedsim's agentRadius); our
    # body radius (`radius`) is the 0.3 m disc pymunk collides.
    obstacle_radius: float = 0.35
    lambda_importance: float = 2.0
    gamma: float = 0.35
    n: float = 2.0
    n_prime: float = 3.0
    neighbour_cutoff: float = 10.0  # m
    obstacle_cutoff: float = 2.0  # m; exp(-2/0.2) makes farther walls irrelevant
    # A neighbour whose interaction factor exp(-d/B) is below this is skipped (saves the
    # trigonometry; at 1e-3 the skipped push is under 0.005 m/s^2 after the social factor).
    interaction_threshold: float = 1e-3
    update_period: float = 0.05  # s, social-force rate (PEDSIM runs at about 25 Hz)
    # How pedestrians treat the robot: invisible | pedsim | attentive | wall (social_force.py
    # says what each does). The default is PEDSIM's, the paper's simulator; docs/evaluator.md
    # compares it with pedsim_ros and has the difficulty table of every level.
    robot_reaction: str = "pedsim"
    robot_distance_scale: float = 0.5  # PEDSIM halves the distance to the robot
    robot_yield_distance: float = 0.3  # m of gap within which "attentive" people stop closing in
    robot_keep_off: float = 0.05  # m, decay length of the "attentive" push off the robot's disc
    stuck_time: float = 5.0  # s without 0.5 m progress toward the waypoint -> re-route
    stuck_progress: float = 0.5  # m
    mass: float = 80.0  # kg, for pymunk contact resolution only
    navfield_resolution: float = 0.2  # m, geodesic steering field around walls

    def __post_init__(self):
        if self.robot_reaction not in REACTIONS:
            raise ValueError(
                f"crowd.robot_reaction must be one of {', '.join(REACTIONS)}, "
                f"got {self.robot_reaction!r}"
            )
        if not 0.05 <= self.radius <= 1.0:
            raise ValueError(f"crowd.radius must be 0.05..1.0 m, got {self.radius!r}")
        if not self.robot_keep_off > 0.0:
            raise ValueError(f"crowd.robot_keep_off must be > 0 m, got {self.robot_keep_off!r}")
        if not self.robot_yield_distance > 0.1:
            raise ValueError(
                f"crowd.robot_yield_distance must be > 0.1 m, got {self.robot_yield_distance!r}"
            )


# What the observation's pedestrian tracks are built from (docs/perception.md).
PERCEPTION_MODES = ("ground_truth", "visible", "noisy", "from_scan")


@dataclass(frozen=True)
class PerceptionConfig:
    """How the observation's pedestrian tracks are made; docs/perception.md gives each value's
    source. ``ground_truth`` (default) is every pedestrian within the tracking radius, as
    before this setting existed; the other fields only act in the other modes."""

    mode: str = "ground_truth"  # ground_truth | visible | noisy | from_scan
    # beams whose first hit is a person's disc for the person to be detected: leg_tracker's
    # min_points_per_cluster (angusleigh/leg_tracker, the CrowdSurfer authors' fork's tracker)
    min_beams: int = 3
    # s a person may go undetected and come back under the same track id: leg_detector's
    # no_observation_timeout (wg-perception/people)
    track_gap: float = 0.5
    # noisy: m of Gaussian noise on each detected position, per axis: leg_tracker's std_obs
    position_std: float = 0.1
    # noisy: frames of a track's noisy positions its velocity is fitted over (least squares)
    velocity_window: int = 5
    # noisy: chance per frame that a detected person is missed
    miss_rate: float = 0.1
    # noisy: chance per frame that a detected person's track passes to the nearest other
    # detected person within switch_radius (or, with none there, to a new id)
    switch_rate: float = 0.01
    switch_radius: float = 1.0  # m: leg_detector's max_track_jump
    # from_scan: m between neighbouring scan points of one cluster: leg_tracker's
    # cluster_dist_euclid
    cluster_distance: float = 0.13
    # from_scan: m, the widest cluster taken for a person: leg_tracker's max_leg_pairing_dist
    max_width: float = 0.8
    # from_scan: m from the prior map's walls and obstacles within which scan points are the map
    map_margin: float = 0.1

    def __post_init__(self):
        if self.mode not in PERCEPTION_MODES:
            raise ValueError(
                f"perception.mode must be one of {', '.join(PERCEPTION_MODES)}, got {self.mode!r}"
            )
        checks = (
            ("min_beams", self.min_beams >= 1, ">= 1 beam"),
            ("track_gap", 0.0 <= self.track_gap <= 60.0, "0..60 s"),
            ("position_std", 0.0 <= self.position_std <= 5.0, "0..5 m"),
            ("velocity_window", 2 <= self.velocity_window <= 100, "2..100 frames"),
            ("miss_rate", 0.0 <= self.miss_rate < 1.0, "0 <= rate < 1"),
            ("switch_rate", 0.0 <= self.switch_rate <= 1.0, "0..1"),
            ("switch_radius", 0.0 < self.switch_radius <= 10.0, "> 0 and <= 10 m"),
            ("cluster_distance", 0.0 < self.cluster_distance <= 2.0, "> 0 and <= 2 m"),
            ("max_width", 0.0 < self.max_width <= 5.0, "> 0 and <= 5 m"),
            ("map_margin", 0.0 <= self.map_margin <= 1.0, "0..1 m"),
        )
        for name, ok, allowed in checks:
            if not ok:
                value = getattr(self, name)
                raise ValueError(f"perception.{name} must be {allowed}, got {value!r}")


@dataclass(frozen=True)
class SimConfig:
    control_period: float = 0.1  # s (10 Hz)
    physics_dt: float = 0.025  # s
    robot: RobotConfig = field(default_factory=RobotConfig)
    lidar: LidarConfig = field(default_factory=LidarConfig)
    crowd: CrowdConfig = field(default_factory=CrowdConfig)
    tracking_radius: float = 15.0  # m, pedestrians reported in the observation
    max_tracked: int = 32
    perception: PerceptionConfig = field(default_factory=PerceptionConfig)

    @property
    def substeps(self) -> int:
        n = round(self.control_period / self.physics_dt)
        if n < 1 or abs(n * self.physics_dt - self.control_period) > 1e-9:
            raise ValueError(
                f"control_period {self.control_period} must be a whole multiple of "
                f"physics_dt {self.physics_dt}"
            )
        return n


def config_to_dict(cfg) -> dict:
    """A JSON-ready dict of a (nested) settings dataclass, for result files."""
    return asdict(cfg)


def replace_nested(cfg, **changes):
    """Copy of a settings dataclass with fields changed; nested ones accept dicts.

    Unknown names raise a ValueError naming the field, so typos in user settings never pass
    silently.
    """
    known = {f.name: f for f in fields(cfg)}
    values = {}
    for name, value in changes.items():
        if name not in known:
            raise ValueError(
                f"{type(cfg).__name__} has no setting {name!r}; known: {sorted(known)}"
            )
        current = getattr(cfg, name)
        if is_dataclass(current):
            if not isinstance(value, dict):
                raise ValueError(
                    f"{type(cfg).__name__}.{name} is a group of settings: give a dict of its "
                    f"fields, not {value!r}"
                )
            value = replace_nested(current, **value)
        elif not _same_kind(current, value):
            raise ValueError(
                f"{type(cfg).__name__}.{name} takes a {type(current).__name__}, got {value!r}"
            )
        values[name] = value
    return type(cfg)(**{**{n: getattr(cfg, n) for n in known}, **values})


def _same_kind(current, value) -> bool:
    """Whether ``value`` may replace the setting ``current`` (an int may stand for a float)."""
    if isinstance(current, bool) or isinstance(value, bool):
        return isinstance(current, bool) and isinstance(value, bool)
    if isinstance(current, float):
        return isinstance(value, int | float)
    return isinstance(value, type(current))
