"""crowdnav_bench: a Gymnasium benchmark for robot navigation through dense crowds.

Importing the package registers the env ids ``CrowdNav-<World>-v1``. It stays light: no torch,
and the simulator itself loads only when an env is made.
"""

from crowdnav_bench.envs.registration import ENV_IDS, register_envs

__version__ = "0.1.0"
__all__ = ["ENV_IDS", "__version__"]

register_envs()
