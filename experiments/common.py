"""What every experiment script shares: run planner variants through the evaluator, read back the
group means, and write a markdown table and a CSV with the paper's numbers beside ours.

Each variant (a planner with fixed settings) is one evaluator sweep stored under
``experiments/results/<experiment>/<variant>/`` (the evaluator's own sweep.json, trials.jsonl,
summary.json and summary.csv). An interrupted script resumes where it stopped; ``--fresh``
deletes the stored runs first, which is what a change of weights or code needs.
"""

from __future__ import annotations

import argparse
import csv
import io
import re
import shutil
import sys
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from crowdnav_bench.eval import ResultsError, ResultsStore, RunSpec, expand_sweep, run_sweep
from crowdnav_bench.eval.results import command_line, versions

RESULTS = Path(__file__).resolve().parent / "results"
GLOBAL, NO_GLOBAL, CHANGED = (True, False), (False, False), (True, True)  # (global_plan, changed)


@dataclass(frozen=True)
class Variant:
    """One planner with fixed settings: one column or row of a table."""

    label: str
    planner: str
    settings: Mapping[str, Any] = field(default_factory=dict)

    @property
    def slug(self) -> str:
        return re.sub(r"[^a-z0-9]+", "_", self.label.lower()).strip("_")


@dataclass(frozen=True)
class Grid:
    """The configurations every variant of an experiment runs."""

    worlds: Sequence[str]
    peds: Sequence[int]
    modes: Sequence[tuple[bool, bool]] = (GLOBAL,)
    seeds: int = 3
    goals: int = 20

    def specs(self, variant: Variant) -> list[RunSpec]:
        specs = []
        for global_plan, changed_map in self.modes:
            specs += expand_sweep(
                [variant.planner], self.worlds, self.peds, range(self.seeds),
                global_plan=global_plan, changed_map=changed_map, goals=self.goals,
                planner_settings=variant.settings,
            )  # fmt: skip
        return specs


def parse_args(description: str, argv: Sequence[str] | None = None) -> argparse.Namespace:
    parser = argparse.ArgumentParser(description=description)
    parser.add_argument("--workers", type=int, default=2, help="parallel runs (default 2)")
    parser.add_argument("--fresh", action="store_true", help="delete stored runs, run again")
    parser.add_argument("--no-progress", dest="progress", action="store_false")
    args = parser.parse_args(argv)
    if args.workers < 1:
        parser.error(f"--workers must be >= 1, got {args.workers}")
    return args


def run_variant(
    experiment: str, variant: Variant, grid: Grid, args: argparse.Namespace
) -> dict[str, Any]:
    """Run (or finish) one variant's sweep; return the evaluator's summary."""
    out = RESULTS / experiment / variant.slug
    specs = grid.specs(variant)
    if args.fresh and out.exists():
        shutil.rmtree(out)
    store = ResultsStore(out)
    resume = store.has_results()
    if resume:
        try:
            stored_runs = store.read_sweep()["runs"]
        except ResultsError as exc:
            sys.exit(f"{experiment}: {exc}; rerun with --fresh")
        if stored_runs != [s.to_dict() for s in specs]:
            sys.exit(f"{experiment}: {out} holds other runs than this script's; rerun with --fresh")
    runs = [s.to_dict() for s in specs]
    sweep = {"versions": versions(), "command": command_line(),
             "options": {"variant": variant.label}, "runs": runs}  # fmt: skip
    print(f"{experiment}: {variant.label}: {len(specs)} run(s) -> {out}", file=sys.stderr)
    result = run_sweep(specs, store, sweep, workers=args.workers, resume=resume,
                       progress=args.progress)  # fmt: skip
    if result.errors:
        sys.exit(f"{experiment}: {variant.label}: " + "; ".join(result.errors))
    return result.summary


def group_metrics(summary: Mapping[str, Any]) -> dict[tuple, dict[str, Any]]:
    """(world, peds, mode) -> {metric: {mean, ci95, n}} over seeds, metrics and timing merged."""
    return {
        (g["world"], g["peds"], g["mode"]): {**g["metrics"], **g["timing"]}
        for g in summary["groups"]
    }


def mode_name(global_plan: bool, changed_map: bool) -> str:
    plan = "global" if global_plan else "noglobal"
    return f"{plan}-changed" if changed_map else plan


# ----------------------------------------------------------------------------- tables
@dataclass(frozen=True)
class Figure:
    """A mean over seeds and its 95 % CI half-width, as one table cell."""

    mean: float | None
    ci95: float | None = None
    digits: int = 2

    @classmethod
    def of(cls, stat: Mapping[str, Any] | None, scale: float = 1.0, digits: int = 2) -> Figure:
        if not stat or stat.get("mean") is None:
            return cls(None, None, digits)
        ci = stat.get("ci95")
        return cls(stat["mean"] * scale, None if ci is None else ci * scale, digits)

    def __str__(self) -> str:
        if self.mean is None:
            return "–"
        if self.ci95 is None:
            return f"{self.mean:.{self.digits}f}"
        return f"{self.mean:.{self.digits}f} ± {self.ci95:.{self.digits}f}"


def write_table(name: str, title: str, rows: Sequence[Mapping[str, Any]], notes: str = "") -> str:
    """``results/<name>.md`` (title, table, notes) and ``results/<name>.csv``; returns the md.

    In the CSV a `Figure` column becomes two numeric columns, the mean and ``<column> ci95``.
    """
    header = list(rows[0])
    lines = [f"# {title}", "", "| " + " | ".join(header) + " |",
             "| " + " | ".join("---" for _ in header) + " |"]  # fmt: skip
    lines += ["| " + " | ".join(_text(r[h]) for h in header) + " |" for r in rows]
    if notes:
        lines += ["", notes.strip()]
    markdown = "\n".join(lines) + "\n"
    RESULTS.mkdir(parents=True, exist_ok=True)
    (RESULTS / f"{name}.md").write_text(markdown)
    flat = [_flatten(r) for r in rows]
    buffer = io.StringIO()
    writer = csv.DictWriter(buffer, fieldnames=list(flat[0]), lineterminator="\n")
    writer.writeheader()
    writer.writerows(flat)
    (RESULTS / f"{name}.csv").write_text(buffer.getvalue())
    return markdown


def _text(value: Any) -> str:
    if value is None:
        return "n/a"  # a figure the paper does not give
    if isinstance(value, float):
        return f"{value:.2f}"
    return str(value)


def _flatten(row: Mapping[str, Any]) -> dict[str, Any]:
    flat: dict[str, Any] = {}
    for key, value in row.items():
        if isinstance(value, Figure):
            flat[key] = "" if value.mean is None else repr(value.mean)
            flat[f"{key} ci95"] = "" if value.ci95 is None else repr(value.ci95)
        else:
            flat[key] = "" if value is None else value
    return flat
