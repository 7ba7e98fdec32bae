"""Two result folders, paired seed by seed (one seed: trial by trial): which planner is ahead.

    crowdnav-compare OUT_A OUT_B [--metric spl,avg_time ...]

(the same as ``python -m crowdnav_bench.eval.compare``). Each folder is a `crowdnav-eval --out`
folder. Every cell (world, pedestrians, mode) finished in both is compared with
`crowdnav_bench.eval.stats.paired_comparison` (A minus B, verdicts for A) on both success rates,
or on the run-level metrics named by ``--metric`` (`DIRECTION` lists them; the verdict of a
metric where less is better is turned round, so "ahead" always means A is better). A cell whose
seeds differ between the folders is refused, naming them; a cell in only one folder is listed
and skipped. Exit status 2 on unusable input.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence

from crowdnav_bench.eval.results import ResultsError, ResultsStore, weights_differ
from crowdnav_bench.eval.spec import RunSpec
from crowdnav_bench.eval.stats import paired_comparison

RATES = (("success_rate", "own"), ("paper_success_rate", "paper"))
# Run-level metrics that can be compared -> whether a higher value is better.
DIRECTION = {
    "success_rate": True, "paper_success_rate": True, "spl": True,
    "pedestrian_contacts_per_trial": False, "avg_time": False, "avg_path_length": False,
    "avg_speed": True, "pedestrian_collisions": False, "static_collisions": False,
    "timeouts": False, "planner_errors": False, "min_pedestrian_distance": True,
    "mean_min_pedestrian_distance": True, "personal_space_time": False,
    "personal_space_fraction": False, "path_irregularity": False,
    "min_time_to_collision": True, "mean_min_time_to_collision": True,
    "mean_acceleration": False, "max_acceleration": False, "mean_jerk": False,
    "max_jerk": False, "stalled_time": False, "progress_failures": False,
    "min_static_clearance": True, "mean_static_clearance": True, "intimate_zone_time": False,
    "personal_zone_time": False, "social_zone_time": False, "pedestrian_delay": False,
    "pedestrian_delay_fraction": False,
}  # fmt: skip


def load(out: str) -> tuple[dict[tuple, list[dict]], dict[str, dict[int, dict]]]:
    """Finished runs of a folder by cell, and its trial records."""
    store = ResultsStore(out)
    try:
        specs = [RunSpec.from_dict(d) for d in store.read_sweep()["runs"]]
    except ValueError as exc:  # ResultsError is one; a bad spec is another
        raise ResultsError(f"{out}: {exc}") from exc
    stored = store.load(specs)
    cells: dict[tuple, list[dict]] = {}
    for spec in specs:
        if spec.run_id in stored.runs:
            cells.setdefault((spec.world, spec.peds, spec.mode), []).append(
                stored.runs[spec.run_id]
            )
    return cells, stored.trials


def compare(out_a: str, out_b: str, metrics: Sequence[str] | None = None) -> list[str]:
    """The report's lines; ``metrics``: names from `DIRECTION` (default: both success rates)."""
    unknown = [m for m in metrics or () if m not in DIRECTION]
    if unknown:
        raise ResultsError(f"unknown metric(s) {', '.join(unknown)}; known: {', '.join(DIRECTION)}")
    labels = dict(RATES)
    wanted = list(metrics) if metrics else [m for m, _ in RATES]
    (cells_a, trials_a), (cells_b, trials_b) = load(out_a), load(out_b)
    lines = [f"A = {out_a}", f"B = {out_b}", "A minus B, paired by seed, [95 % interval]"]
    for cell in [c for c in cells_a if c not in cells_b] + [c for c in cells_b if c not in cells_a]:
        lines.append(f"{'/'.join(map(str, cell))}: only in {'A' if cell in cells_a else 'B'}")
    for cell in [c for c in cells_a if c in cells_b]:
        runs_a, runs_b = cells_a[cell], cells_b[cell]
        for side, runs in (("A", runs_a), ("B", runs_b)):
            if problem := weights_differ(runs):
                raise ResultsError(f"cell {'/'.join(map(str, cell))} of {side}: {problem}")
        parts = []
        for metric in wanted:
            name = labels.get(metric, metric)
            if not all(any(r["metrics"].get(metric) is not None for r in runs)
                       for runs in (runs_a, runs_b)):  # fmt: skip
                if metrics:  # asked for by name: say so; the default rates skip old results
                    parts.append(f"{name}: no values")
                continue
            try:
                got = paired_comparison(runs_a, runs_b, trials_a, trials_b, metric=metric,
                                        higher_is_better=DIRECTION[metric])  # fmt: skip
            except ValueError as exc:
                raise ResultsError(f"cell {'/'.join(map(str, cell))}: {exc}") from exc
            parts.append(_part(name, got, rate=metric in labels))
        seeds = len(runs_a)
        lines.append(f"{'/'.join(map(str, cell))} ({seeds} seeds): " + "; ".join(parts))
    return lines


def _part(name: str, got: dict, rate: bool) -> str:
    f = ".2f" if rate else ".3g"
    text = f"{name} {got['a']:{f}} vs {got['b']:{f}}: {got['difference']:+{f}}"
    if got["lo"] is None:
        return text + " (one seed: no verdict)"
    text += f" [{got['lo']:+{f}}, {got['hi']:+{f}}] {got['verdict']}"
    if "trial_pairs" in got:
        text += f" (one seed: {got['trial_pairs']} trials paired)"
    return text


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="crowdnav-compare", description=__doc__)
    parser.add_argument("out_a", metavar="OUT_A")
    parser.add_argument("out_b", metavar="OUT_B")
    parser.add_argument("--metric", action="append", metavar="NAME",
                        help="run-level metric(s) to compare, comma-separated or repeated "
                        f"(default: both rates); one of {', '.join(DIRECTION)}")  # fmt: skip
    args = parser.parse_args(argv)
    metrics = [m.strip() for item in args.metric or () for m in item.split(",") if m.strip()]
    try:
        print("\n".join(compare(args.out_a, args.out_b, metrics)))
    except ResultsError as exc:
        print(f"crowdnav-compare: error: {exc}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
