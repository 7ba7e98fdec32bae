"""Env ids, registered when `crowdnav_bench` is imported (gymnasium 1.x has no plugin hooks).

The entry point is a string, so registering imports nothing heavy: the simulator (numba, pymunk)
loads only when an env is made.
"""

from __future__ import annotations

import gymnasium as gym

WORLD_IDS = {
    "Lobby": "lobby",
    "Cumberland": "cumberland",
    "Freiburg": "freiburg",
    "Autolab": "autolab",
    "Square": "square",
    "Hospital": "hospital",
}
# v1 (2026-12-18): contacts attributed, pedestrian-caused ones do not end the episode, and
# the crowd's default reaction to the robot is 'attentive' (v0: every contact ended it, 'pedsim').
VERSION = 1


def env_id(title: str) -> str:
    return f"CrowdNav-{title}-v{VERSION}"


ENV_IDS: tuple[str, ...] = tuple(env_id(title) for title in WORLD_IDS)


def register_envs() -> None:
    for title, world in WORLD_IDS.items():
        if env_id(title) in gym.registry:
            continue  # re-import (e.g. importlib.reload) keeps the first registration
        gym.register(
            id=env_id(title),
            entry_point="crowdnav_bench.envs.crowd_nav_env:CrowdNavEnv",
            kwargs={"world": world},
        )
