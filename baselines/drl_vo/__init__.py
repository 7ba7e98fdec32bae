"""DRL-VO (Xie and Dames, T-RO 2023) reimplemented on stable-baselines3: see docs/drl_vo.md.

Importing this package registers the planner ``drl_vo``; torch and stable-baselines3 are
imported only when the planner is made (``requires`` lets a listing say when one is missing
without importing it), so discovery stays cheap.
"""

from __future__ import annotations

from crowdnav_bench.planning import register_planner


@register_planner("drl_vo", requires=("torch", "stable_baselines3"))
def make_planner(**settings):
    """The ``drl_vo`` planner (settings: ``weights`` path, ``threads``)."""
    from .planner import make_drl_vo

    return make_drl_vo(**settings)
