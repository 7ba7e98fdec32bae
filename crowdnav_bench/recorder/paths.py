"""Where a sweep's recordings go: ``--record runs/x.rrd`` names one file per run.

A single run is recorded to exactly the given path. A sweep of several runs writes one file per
run beside it, the run id turned into a file-name suffix, so no two workers ever share a file
and each run opens on its own in the viewer::

    runs/x.rrd  ->  runs/x.dwa.lobby.p35.global.s0.rrd, runs/x.dwa.lobby.p35.global.s1.rrd, ...
"""

from __future__ import annotations

import re
from collections.abc import Sequence
from pathlib import Path

SUFFIX = ".rrd"
_UNSAFE = re.compile(r"[^A-Za-z0-9_+-]+")


def check_record_path(path: str | Path) -> Path:
    """The path as given, if it can name a recording; ValueError with a one-line reason."""
    p = Path(path)
    if p.suffix != SUFFIX:
        raise ValueError(f"recording file must end in {SUFFIX}, got {str(path)!r}")
    if p.is_dir():
        raise ValueError(f"{str(path)!r} is a directory")
    return p


def run_slug(run_id: str) -> str:
    """A run id such as ``dwa/lobby/p35/global/s0`` as a file-name part (world paths too)."""
    parts = [_UNSAFE.sub("_", part).strip("_") for part in run_id.split("/")]
    return ".".join(p for p in parts if p)


def recording_path(base: str | Path, run_id: str, runs_in_sweep: int) -> Path:
    """The file recording ``run_id``: ``base`` itself when the sweep has one run."""
    base = check_record_path(base)
    if runs_in_sweep <= 1:
        return base
    return base.with_name(f"{base.stem}.{run_slug(run_id)}{SUFFIX}")


def recording_paths(base: str | Path, run_ids: Sequence[str]) -> dict[str, Path]:
    """Every run's file; ValueError if two run ids would share one (never for one sweep's)."""
    paths = {rid: recording_path(base, rid, len(run_ids)) for rid in run_ids}
    if len(set(paths.values())) != len(paths):
        raise ValueError("two runs of the sweep map to the same recording file")
    return paths
