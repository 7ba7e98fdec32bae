"""Env ids, registered when `crowdnav_bench` is imported (gymnasium 1.x has no plugin hooks).

``CrowdNav-<World>-v<N>`` for every world and every env version (`crowdnav_bench.envs.versions`);
``-v0`` is the standard env. The interaction suite's scenarios (docs/interaction_suite.md) are
``CrowdNav-Suite-<Scenario>-v0``, at the standard env only, each with its middle density as the
default crowd. The entry point is a string, so registering imports nothing heavy:
the simulator (numba, pymunk) loads only when an env is made.

gymnasium warns that an id is "out of date" whenever a higher version number is registered;
here v1 is an older env kept for its stored results, not an upgrade of v0, so that one warning
is silenced for this package's own v0 ids (and nothing else).
"""

from __future__ import annotations

import warnings

import gymnasium as gym

from crowdnav_bench.envs.versions import ENV_VERSIONS, STANDARD_VERSION

WORLD_IDS = {
    "Lobby": "lobby",
    "Cumberland": "cumberland",
    "Freiburg": "freiburg",
    "Autolab": "autolab",
    "Square": "square",
    "Hospital": "hospital",
}


# The interaction suite: title -> (scenario, default crowd: its middle density, checked against
# the scenario file by tests/envs/test_suite_envs.py).
SUITE_IDS = {
    "FrontalApproach": ("frontal_approach", 6),
    "Overtaking": ("overtaking", 4),
    "PerpendicularCrossing": ("perpendicular_crossing", 3),
    "CrossingFlow": ("crossing_flow", 16),
    "BlindCorner": ("blind_corner", 2),
    "Doorway": ("doorway", 3),
    "NarrowCorridor": ("narrow_corridor", 2),
    "StandingGroup": ("standing_group", 6),
}


def env_id(title: str, version: int = STANDARD_VERSION) -> str:
    return f"CrowdNav-{title}-v{version}"


def gym_id(world: str, version: int) -> str | None:
    """The gym id of a built-in world's env at ``version`` (None for a world file)."""
    titles = {name: title for title, name in WORLD_IDS.items()}
    suite = {name: title for title, (name, _) in SUITE_IDS.items()}
    if world in suite and version == STANDARD_VERSION:
        return env_id(f"Suite-{suite[world]}", version)
    return env_id(titles[world], version) if world in titles else None


# The standard env's ids; `ALL_ENV_IDS` adds the older versions kept for stored results.
ENV_IDS: tuple[str, ...] = tuple(env_id(title) for title in WORLD_IDS)
ALL_ENV_IDS: tuple[str, ...] = tuple(env_id(t, v) for v in ENV_VERSIONS for t in WORLD_IDS)
SUITE_ENV_IDS: tuple[str, ...] = tuple(env_id(f"Suite-{title}") for title in SUITE_IDS)


def register_envs() -> None:
    warnings.filterwarnings(
        "ignore",
        message=r".*The environment CrowdNav-\w+-v0 is out of date",
        category=DeprecationWarning,
    )
    for version in ENV_VERSIONS:
        for title, world in WORLD_IDS.items():
            if env_id(title, version) in gym.registry:
                continue  # re-import (e.g. importlib.reload) keeps the first registration
            gym.register(
                id=env_id(title, version),
                entry_point="crowdnav_bench.envs.crowd_nav_env:CrowdNavEnv",
                kwargs={"world": world, "version": version},
            )
    for title, (scenario, peds) in SUITE_IDS.items():
        if env_id(f"Suite-{title}") not in gym.registry:
            gym.register(
                id=env_id(f"Suite-{title}"),
                entry_point="crowdnav_bench.envs.crowd_nav_env:CrowdNavEnv",
                kwargs={"world": scenario, "version": STANDARD_VERSION, "num_pedestrians": peds},
            )
