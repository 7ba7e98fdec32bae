"""CrowdSurfer (VQ-VAE + PixelCNN prior refined by PRIEST): see docs/crowdsurfer.md.

Importing this package registers the planner ``crowdsurfer``; torch and the networks are loaded
only when the planner is made, so discovery stays cheap.
"""

from __future__ import annotations

from crowdnav_bench.planning import register_planner


@register_planner("crowdsurfer", requires=("torch",))
def make_planner(**settings):
    """The ``crowdsurfer`` planner; settings in docs/crowdsurfer.md (``weights``,
    ``num_samples``, ``iterations``, ``temperature``, ``autoregressive``, ``warm_start``,
    ``threads``, ``seed``, and any PRIEST setting)."""
    from .planner import make_crowdsurfer

    return make_crowdsurfer(**settings)
