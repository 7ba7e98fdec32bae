"""crowdnav_bench: a Gymnasium benchmark for robot navigation through dense crowds.

Importing the package registers the env ids ``CrowdNav-<World>-v0`` (the standard env) and
``-v1`` (the env of the results stored before 2026-12-21), and the interaction suite's
``CrowdNav-Suite-<Scenario>-v0`` (`SUITE_ENV_IDS`). It stays light: no torch, and the
simulator itself loads only when an env is made.
"""

from crowdnav_bench.envs.registration import ALL_ENV_IDS, ENV_IDS, SUITE_ENV_IDS, register_envs

__version__ = "0.2.0"
__all__ = ["ALL_ENV_IDS", "ENV_IDS", "SUITE_ENV_IDS", "__version__"]

register_envs()
