"""The plain-text table printed at the end of a sweep: one row per group of seeds.

Both success rates lead: the robot's own (no robot-caused or static collision) and the paper's
(no contact at all), each the pooled rate over all trials with its 95 % interval in brackets
(`crowdnav_bench.eval.stats.rate_interval`: asymmetric, so written lo-hi); then the
pedestrian-caused contacts per trial. Other figures are means over seeds ± their t half-width.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

COLUMNS = (
    # header, part, key, scale, decimals
    ("success %", "metrics", "success_rate", 100.0, 0),
    ("paper success %", "metrics", "paper_success_rate", 100.0, 0),
    ("ped-caused /trial", "metrics", "pedestrian_contacts_per_trial", 1.0, 2),
    ("time s", "metrics", "avg_time", 1.0, 1),
    ("path m", "metrics", "avg_path_length", 1.0, 1),
    ("speed m/s", "metrics", "avg_speed", 1.0, 2),
    ("ped coll", "metrics", "pedestrian_collisions", 1.0, 1),
    ("static coll", "metrics", "static_collisions", 1.0, 1),
    ("timeouts", "metrics", "timeouts", 1.0, 1),
    ("errors", "metrics", "planner_errors", 1.0, 1),
    ("min gap m", "metrics", "min_pedestrian_distance", 1.0, 2),
    ("<1.2 m s", "metrics", "personal_space_time", 1.0, 1),
    ("irreg rad/m", "metrics", "path_irregularity", 1.0, 2),
    ("ms median", "timing", "compute_median_ms", 1.0, 2),
    ("ms p95", "timing", "compute_p95_ms", 1.0, 2),
)


def _cell(stat: Mapping[str, Any] | None, scale: float, decimals: int) -> str:
    """'-' for a figure the summary lacks (older results) or has no value for."""
    if not stat or stat.get("mean") is None:
        return "-"
    text = f"{stat['mean'] * scale:.{decimals}f}"
    if "successes" in stat and stat.get("lo") is not None:  # a pooled rate: its own interval
        return text + f" [{stat['lo'] * scale:.{decimals}f}-{stat['hi'] * scale:.{decimals}f}]"
    if stat.get("ci95") is not None:
        text += f"±{stat['ci95'] * scale:.{decimals}f}"
    return text


def format_table(summary: Mapping[str, Any]) -> str:
    """Groups of the summary as aligned columns; intervals at 95 %."""
    header = ["planner", "world", "peds", "mode", "seeds", *(c[0] for c in COLUMNS)]
    rows = [header]
    for g in summary["groups"]:
        row = [g["planner"], g["world"], str(g["peds"]), g["mode"], str(len(g["seeds"]))]
        row += [_cell(g[part].get(key), scale, dec) for _, part, key, scale, dec in COLUMNS]
        rows.append(row)
    widths = [max(len(r[i]) for r in rows) for i in range(len(header))]
    lines = []
    for r in rows:  # text columns left-aligned, numbers right-aligned
        cells = zip(r, widths, strict=True)
        lines.append(
            "  ".join(c.rjust(w) if i > 3 else c.ljust(w) for i, (c, w) in enumerate(cells))
        )
    lines.insert(1, "  ".join("-" * w for w in widths))
    if summary["pending"]:
        lines.append(f"({len(summary['pending'])} run(s) not finished)")
    return "\n".join(lines)
