"""All PRIEST settings in one validated dataclass (documented in docs/priest.md)."""

from __future__ import annotations

from dataclasses import dataclass, fields, replace
from typing import Any


@dataclass(frozen=True)
class PriestConfig:
    # sampling optimizer (CEM)
    num_samples: int = 110
    iterations: int = 10
    elite_fraction: float = 0.2
    keep_elites: int = 4
    smoothing: float = 0.7
    temperature: float = 0.5
    sampling_std: float = 0.6
    num_guess_angles: int = 9
    guess_angle_span: float = 1.4
    seed: int = 0
    # trajectory parametrisation
    degree: int = 10
    horizon: float = 5.0
    num_steps: int = 50
    # projection
    inner_iterations: int = 10
    rho_obstacle: float = 10.0
    rho_velocity: float = 2.0
    rho_acceleration: float = 2.0
    sample_weight: float = 1.0
    projection_smoothness: float = 0.0
    pair_refresh: int = 3
    pair_slack: float = 0.3
    # robot and obstacles
    v_max: float = 1.0
    a_max: float = 1.0
    omega_max: float = 2.0
    dv_max: float = 1.0
    domega_max: float = 4.0
    control_period: float = 0.1
    robot_radius: float = 0.2
    pedestrian_radius: float = 0.3
    static_margin: float = 0.1
    dynamic_margin: float = 0.15
    max_static: int = 100
    max_dynamic: int = 10
    static_range: float = 6.0
    grid_resolution: float = 0.1
    grid_extent: float = 7.0
    # cost weights
    weight_residual: float = 50.0
    weight_smoothness: float = 0.05
    weight_tracking: float = 1.0
    weight_path: float = 0.3
    weight_clearance: float = 5.0
    clearance_distance: float = 0.4
    subgoal_distance: float = 3.0
    # command extraction
    lookahead_time: float = 0.5
    heading_gain: float = 2.0

    def __post_init__(self) -> None:
        positive = [
            "num_samples", "iterations", "inner_iterations", "degree", "horizon", "num_steps",
            "v_max", "a_max", "omega_max", "dv_max", "domega_max", "control_period",
            "robot_radius", "grid_resolution", "pair_refresh", "grid_extent", "lookahead_time",
            "sample_weight",
        ]  # fmt: skip
        for name in positive:
            if not getattr(self, name) > 0:
                raise ValueError(f"PriestConfig.{name} must be > 0, got {getattr(self, name)}")
        if not 0.0 < self.elite_fraction <= 1.0:
            raise ValueError("elite_fraction must be in (0, 1]")
        if not 0.0 < self.smoothing <= 1.0:
            raise ValueError("smoothing must be in (0, 1]")
        if self.degree < 4:
            raise ValueError("degree must be >= 4: four boundary conditions per axis")
        if self.num_steps < 2:
            raise ValueError("num_steps must be >= 2")
        if self.keep_elites < 0 or self.keep_elites >= self.num_samples:
            raise ValueError("keep_elites must be in [0, num_samples)")
        if self.max_static < 0 or self.max_dynamic < 0:
            raise ValueError("max_static and max_dynamic must be >= 0")

    @property
    def static_axis(self) -> float:
        """Ellipse semi-axis around a scan point (the point itself has no radius)."""
        return self.robot_radius + self.static_margin

    @property
    def dynamic_axis(self) -> float:
        return self.robot_radius + self.pedestrian_radius + self.dynamic_margin

    @property
    def num_elites(self) -> int:
        return max(2, round(self.elite_fraction * self.num_samples))

    def updated(self, **changes: Any) -> PriestConfig:
        """A copy with ``changes`` applied; unknown names raise (settings validated at the edge)."""
        known = {f.name for f in fields(self)}
        unknown = set(changes) - known
        if unknown:
            raise ValueError(f"unknown PriestConfig settings: {sorted(unknown)}")
        return replace(self, **changes)
