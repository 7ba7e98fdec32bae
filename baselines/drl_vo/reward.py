"""DRL-VO's reward, as a gymnasium wrapper around the raw env.

    r = r_goal + r_obstacle + r_rotation + r_heading

with the constants of the DRL-VO paper and its public training code (Xie and Dames, T-RO 2023):

* r_goal: +20 on arrival, -20 on timeout, otherwise 3.2 x (metres gained toward the goal).
* r_obstacle: -20 on a collision; otherwise -0.2 x (0.9 - d) when the nearest front scan
  return d is closer than 0.9 m (three times the original robot's 0.3 m radius).
* r_rotation: -0.1 x |omega| when the commanded turn rate exceeds 1 rad/s.
* r_heading (the velocity-obstacle term): 0.6 x (pi/6 - |theta|), where theta is the heading
  (robot frame) nearest the sub-goal direction that leaves the robot, at its commanded speed,
  outside every collision cone of the pedestrians within 7 m (cones of half-angle
  asin(0.9 / distance)). With no pedestrian in range theta is the sub-goal direction; with no
  free heading theta is pi/2, the original's fallback.

Arrival, collision and timeout come from the env's ``info["outcome"]`` rather than from the
scan, so the reward agrees with the episode end (the original inferred collisions from scan
ranges below the robot radius).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass

import gymnasium as gym
import numpy as np

from crowdnav_bench.baselines.classical.common import path_point

from .preprocess import PreprocessConfig, front_indices


@dataclass(frozen=True)
class RewardConfig:
    arrival: float = 20.0
    waypoint: float = 3.2  # per metre of progress toward the goal
    collision: float = -20.0
    scan: float = -0.2  # per metre inside obstacle_distance
    obstacle_distance: float = 0.9  # m
    rotation: float = -0.1  # per rad/s of |omega| above rotation_threshold
    rotation_threshold: float = 1.0  # rad/s
    angle: float = 0.6
    angle_threshold: float = math.pi / 6
    vo_range: float = 7.0  # m; farther pedestrians make no cone
    vo_radius: float = 0.9  # m; combined radius of a collision cone
    vo_headings: int = 72  # candidate headings evenly over the circle (original: 60 random)
    subgoal_distance: float = 2.0  # m, as the observation's sub-goal


def goal_reward(outcome: str | None, progress: float, cfg: RewardConfig) -> float:
    if outcome == "success":
        return cfg.arrival
    if outcome == "timeout":
        return -cfg.arrival
    return cfg.waypoint * progress


def obstacle_reward(outcome: str | None, min_scan: float, cfg: RewardConfig) -> float:
    if outcome in ("pedestrian_collision", "static_collision"):
        return cfg.collision
    if min_scan < cfg.obstacle_distance:
        return cfg.scan * (cfg.obstacle_distance - min_scan)
    return 0.0


def rotation_reward(omega: float, cfg: RewardConfig) -> float:
    return cfg.rotation * abs(omega) if abs(omega) > cfg.rotation_threshold else 0.0


def wrap(angle: np.ndarray | float) -> np.ndarray | float:
    return (np.asarray(angle) + math.pi) % (2 * math.pi) - math.pi


def vo_heading(
    goal_direction: float, speed: float, pedestrians: np.ndarray, cfg: RewardConfig
) -> float:
    """The heading (robot frame) nearest ``goal_direction`` outside all collision cones.

    A heading theta is blocked by a pedestrian at p with velocity u when the relative velocity
    speed * (cos theta, sin theta) - u points into the cone of half-angle asin(r / |p|) around
    p's bearing (the whole circle when the pedestrian is already inside r).
    """
    peds = np.asarray(pedestrians, np.float64).reshape(-1, 4)
    dist = np.hypot(peds[:, 0], peds[:, 1])
    peds, dist = peds[dist <= cfg.vo_range], dist[dist <= cfg.vo_range]
    if len(peds) == 0:
        return goal_direction
    grid = -math.pi + 2 * math.pi * np.arange(cfg.vo_headings) / cfg.vo_headings
    candidates = np.concatenate([[goal_direction], grid])  # (H,)
    rel_x = speed * np.cos(candidates)[:, None] - peds[None, :, 2]  # (H, P)
    rel_y = speed * np.sin(candidates)[:, None] - peds[None, :, 3]
    bearing = np.arctan2(peds[:, 1], peds[:, 0])
    half = np.arcsin(np.clip(cfg.vo_radius / np.maximum(dist, 1e-9), 0.0, 1.0))
    inside = np.abs(wrap(np.arctan2(rel_y, rel_x) - bearing[None, :])) <= half[None, :]
    # No relative motion never closes the gap (atan2(0, 0) would read as "straight at it").
    inside &= np.hypot(rel_x, rel_y) > 1e-6
    inside[:, dist <= cfg.vo_radius] = True  # already overlapping: every heading is blocked
    free = ~inside.any(axis=1)
    if not free.any():
        return math.pi / 2
    off_goal = np.abs(wrap(candidates - goal_direction))
    return float(candidates[free][np.argmin(off_goal[free])])


def heading_reward(obs: Mapping[str, np.ndarray], speed: float, cfg: RewardConfig) -> float:
    goal = path_point(obs, cfg.subgoal_distance)
    peds = np.asarray(obs["pedestrians"])[np.asarray(obs["pedestrians_mask"]) > 0.5]
    theta = vo_heading(math.atan2(goal[1], goal[0]), speed, peds, cfg)
    return cfg.angle * (cfg.angle_threshold - abs(theta))


class DrlVoReward(gym.Wrapper):
    """Replaces the env's reward with DRL-VO's; ``info["reward_terms"]`` holds the four parts.

    Wrap the raw env (before `DrlVoObservation` and `DrlVoAction`): it reads the raw scan,
    pedestrians and path, and the action in physical units (v m/s, omega rad/s).
    """

    def __init__(self, env: gym.Env, cfg: RewardConfig = RewardConfig()):
        super().__init__(env)
        self.cfg = cfg
        self._front = front_indices(env.unwrapped.env_info()["lidar"], PreprocessConfig())
        self._distance = 0.0

    def reset(self, **kwargs):
        obs, info = self.env.reset(**kwargs)
        self._distance = float(info["distance_to_goal"])
        return obs, info

    def step(self, action):
        obs, _, terminated, truncated, info = self.env.step(action)
        low, high = self.action_space.low, self.action_space.high
        v, omega = np.clip(np.asarray(action, np.float64), low, high)
        terms = self.terms(obs, info, float(v), float(omega))
        info["reward_terms"] = terms
        return obs, float(sum(terms.values())), terminated, truncated, info

    def terms(self, obs, info, v: float, omega: float) -> dict[str, float]:
        """The four reward parts after a step with command (v, omega)."""
        outcome = info["outcome"]
        distance = float(info["distance_to_goal"])
        progress, self._distance = self._distance - distance, distance
        min_scan = float(np.min(np.asarray(obs["scan"])[self._front]))
        return {
            "goal": goal_reward(outcome, progress, self.cfg),
            "obstacle": obstacle_reward(outcome, min_scan, self.cfg),
            "rotation": rotation_reward(omega, self.cfg),
            "heading": heading_reward(obs, v, self.cfg),
        }
