"""Classical reference planners: pure pursuit, the Dynamic Window Approach, a social-force robot,
and the ``blind`` lower bound (a path follower that never brakes or yields).

Importing this package registers them as ``pure_pursuit``, ``dwa``, ``social_force`` and
``blind``.
"""

from crowdnav_bench.planning import register_planner

from .blind import BlindConfig, BlindPlanner, make_blind
from .dwa import DWAConfig, DWAPlanner, make_dwa
from .pure_pursuit import PurePursuitConfig, PurePursuitPlanner, make_pure_pursuit
from .social_force import SocialForceConfig, SocialForcePlanner, make_social_force

register_planner("pure_pursuit", make_pure_pursuit)
register_planner("dwa", make_dwa)
register_planner("social_force", make_social_force)
register_planner("blind", make_blind)

__all__ = [
    "BlindConfig",
    "BlindPlanner",
    "DWAConfig",
    "DWAPlanner",
    "PurePursuitConfig",
    "PurePursuitPlanner",
    "SocialForceConfig",
    "SocialForcePlanner",
    "make_blind",
    "make_dwa",
    "make_pure_pursuit",
    "make_social_force",
]
