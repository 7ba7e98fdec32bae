"""crowdnav_bench: a Gymnasium benchmark for robot navigation through dense crowds.

Importing the package registers the env ids ``CrowdNav-<World>-v0``. It stays light: no torch.
"""

__version__ = "0.1.0"
