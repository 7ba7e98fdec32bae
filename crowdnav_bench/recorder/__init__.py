"""Rerun recordings of evaluation runs (needs the ``viz`` extra: ``rerun-sdk``).

Not imported by ``import crowdnav_bench``. `Recorder` logs one run to one ``.rrd`` file;
`recording_path` names the file of each run of a sweep; ``crowdnav-play FILE.rrd``
(`crowdnav_bench.recorder.play`) opens one. See docs/recorder.md.

Names are imported on first use, so ``crowdnav-play`` starts without importing rerun's Python
SDK and can say clearly when rerun-sdk is missing.
"""

from __future__ import annotations

import importlib
from typing import Any

_EXPORTS = {
    "DebugConfig": "crowdnav_bench.recorder.debug",
    "Recorder": "crowdnav_bench.recorder.recorder",
    "RecorderConfig": "crowdnav_bench.recorder.recorder",
    "RecorderError": "crowdnav_bench.recorder.recorder",
    "check_record_path": "crowdnav_bench.recorder.paths",
    "recording_path": "crowdnav_bench.recorder.paths",
    "recording_paths": "crowdnav_bench.recorder.paths",
}
__all__ = sorted(_EXPORTS)


def __getattr__(name: str) -> Any:
    module = _EXPORTS.get(name)
    if module is None:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    return getattr(importlib.import_module(module), name)
