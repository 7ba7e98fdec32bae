"""Small constructed worlds and rollout helpers shared by the simulator and env tests.

This module is importable by name (pytest's pythonpath holds tests/), so worker processes can
unpickle functions defined here; functions defined in test modules they could not.
"""

import hashlib

import gymnasium as gym
import numpy as np

from crowdnav_bench.world.schema import (
    Extent,
    PedestrianGroup,
    Pose,
    Region,
    Wall,
    Waypoint,
    World,
)


def room(
    size: float = 10.0,
    walls: tuple[Wall, ...] = (),
    obstacles=(),
    waypoints: tuple[Waypoint, ...] = (),
    groups: tuple[PedestrianGroup, ...] = (),
    start: Pose | None = None,
    thickness: float = 0.2,
) -> World:
    """A closed square room [0, size]^2 with optional inner walls, obstacles and a crowd."""
    s = size
    outer = Wall(((0, 0), (s, 0), (s, s), (0, s), (0, 0)), thickness)
    return World(
        name="room",
        extent=Extent(-0.5, s + 0.5, -0.5, s + 0.5),
        walls=(outer, *walls),
        obstacles=tuple(obstacles),
        unmapped_obstacles=(),
        waypoints=waypoints,
        groups=groups,
        robot_start=start or Pose(1.0, 1.0, 0.0),
        route=((s - 1.0, s - 1.0), (1.0, s - 1.0)),
        free_regions=(Region(0.5, s - 0.5, 0.5, s - 0.5),),
    )


def rollout_digest(env_id: str, seed: int = 7, steps: int = 200, **env_kwargs) -> str:
    """SHA-256 of every observation, reward, flag and pose of a seeded random rollout."""
    env = gym.make(env_id, **env_kwargs)
    env.action_space.seed(seed)
    h = hashlib.sha256()
    obs, info = env.reset(seed=seed)
    for _ in range(steps):
        for key in sorted(obs):
            h.update(obs[key].tobytes())
        h.update(info["pose"].tobytes())
        obs, reward, terminated, truncated, info = env.step(env.action_space.sample())
        h.update(np.array([reward, terminated, truncated], dtype=np.float64).tobytes())
        if terminated or truncated:
            obs, info = env.reset()
    env.close()
    return h.hexdigest()


def check_env_both(env_id: str) -> None:
    """gymnasium's and stable-baselines3's env checkers on one registered id."""
    import warnings

    import gymnasium as gym
    from gymnasium.utils.env_checker import check_env
    from stable_baselines3.common.env_checker import check_env as sb3_check_env

    env = gym.make(env_id, render_mode="rgb_array")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)  # advice on action scaling / obs shapes
        check_env(env.unwrapped)
        sb3_check_env(env.unwrapped)
    env.close()
