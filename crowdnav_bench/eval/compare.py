"""Two result folders, paired seed by seed: which planner is ahead, at 95 %.

    python -m crowdnav_bench.eval.compare OUT_A OUT_B

Each folder is a `crowdnav-eval --out` folder. Every cell (world, pedestrians, mode) finished
in both is compared with `crowdnav_bench.eval.stats.paired_comparison` on both success rates
(A minus B, verdicts for A). A cell whose seeds differ between the folders is refused, naming
them; a cell in only one folder is listed and skipped. Exit status 2 on unusable input.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence

from crowdnav_bench.eval.results import ResultsError, ResultsStore
from crowdnav_bench.eval.spec import RunSpec
from crowdnav_bench.eval.stats import paired_comparison

RATES = (("success_rate", "own"), ("paper_success_rate", "paper"))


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


def compare(out_a: str, out_b: str) -> list[str]:
    """The report's lines."""
    (cells_a, trials_a), (cells_b, trials_b) = load(out_a), load(out_b)
    lines = [f"A = {out_a}", f"B = {out_b}", "A minus B, paired by seed, [95 % interval]"]
    for cell in [c for c in cells_a if c not in cells_b] + [c for c in cells_b if c not in cells_a]:
        lines.append(f"{'/'.join(map(str, cell))}: only in {'A' if cell in cells_a else 'B'}")
    for cell in [c for c in cells_a if c in cells_b]:
        runs_a, runs_b = cells_a[cell], cells_b[cell]
        parts = []
        for metric, rule in RATES:
            if metric not in runs_a[0]["metrics"] or metric not in runs_b[0]["metrics"]:
                continue  # results from before the two success rates
            try:
                got = paired_comparison(runs_a, runs_b, trials_a, trials_b, metric=metric)
            except ValueError as exc:
                raise ResultsError(f"cell {'/'.join(map(str, cell))}: {exc}") from exc
            parts.append(f"{rule} {got['a']:.2f} vs {got['b']:.2f}: {got['difference']:+.2f} "
                         f"[{got['lo']:+.2f}, {got['hi']:+.2f}] {got['verdict']}")  # fmt: skip
        seeds = len(runs_a)
        lines.append(f"{'/'.join(map(str, cell))} ({seeds} seeds): " + "; ".join(parts))
    return lines


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="crowdnav_bench.eval.compare", description=__doc__)
    parser.add_argument("out_a", metavar="OUT_A")
    parser.add_argument("out_b", metavar="OUT_B")
    args = parser.parse_args(argv)
    try:
        print("\n".join(compare(args.out_a, args.out_b)))
    except ResultsError as exc:
        print(f"compare: error: {exc}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
