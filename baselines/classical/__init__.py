"""Classical reference planners: pure pursuit, the Dynamic Window Approach, a social-force robot.

Importing this package registers them as ``pure_pursuit``, ``dwa`` and ``social_force``.
"""

from crowdnav_bench.planning import register_planner

from .dwa import DWAConfig, DWAPlanner, make_dwa
from .pure_pursuit import PurePursuitConfig, PurePursuitPlanner, make_pure_pursuit
from .social_force import SocialForceConfig, SocialForcePlanner, make_social_force

register_planner("pure_pursuit", make_pure_pursuit)
register_planner("dwa", make_dwa)
register_planner("social_force", make_social_force)

__all__ = [
    "DWAConfig",
    "DWAPlanner",
    "PurePursuitConfig",
    "PurePursuitPlanner",
    "SocialForceConfig",
    "SocialForcePlanner",
    "make_dwa",
    "make_pure_pursuit",
    "make_social_force",
]
