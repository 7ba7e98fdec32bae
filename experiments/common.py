"""What every experiment script shares: run planner variants through the evaluator, read back the
runs and trials, and write a markdown table and a CSV with the paper's numbers beside ours.

Figures and intervals come from `crowdnav_bench.eval.stats`: success rates pooled over all
trials, and paired verdicts where two planners ran on the same seeds (`compare`).

Each variant (a planner with fixed settings) is one evaluator sweep stored under
``experiments/results/<experiment>/<variant>/`` (the evaluator's own sweep.json, trials.jsonl,
summary.json and summary.csv). An interrupted script resumes where it stopped; ``--fresh``
deletes the stored runs first, which is what a change of the simulator or the protocol needs;
``--fresh-planners crowdsurfer,drl_vo`` deletes only those planners' runs (new weights: the other
planners' runs, on the same seeds, still pair with the new ones).
"""

from __future__ import annotations

import argparse
import csv
import io
import itertools
import json
import re
import shutil
import sys
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from crowdnav_bench.envs.versions import STANDARD_VERSION, env_version
from crowdnav_bench.eval import ResultsError, ResultsStore, RunSpec, expand_sweep, run_sweep
from crowdnav_bench.eval.results import command_line, versions, weights_differ
from crowdnav_bench.eval.stats import aggregate, paired_comparison, paired_time_to_goal

RESULTS = Path(__file__).resolve().parent / "results"
# Run metrics every table reads (the protocol's two success rates and pedestrian-caused contacts).
NEEDED = ("success_rate", "paper_success_rate", "pedestrian_contacts_per_trial")
GLOBAL, NO_GLOBAL, CHANGED = (True, False), (False, False), (True, True)  # (global_plan, changed)


@dataclass(frozen=True)
class Variant:
    """One planner with fixed settings: one column or row of a table."""

    label: str
    planner: str
    settings: Mapping[str, Any] = field(default_factory=dict)
    sim: Mapping[str, Any] = field(default_factory=dict)  # simulator overrides (RunSpec)
    latency: str = "none"  # compute latency (RunSpec.latency): none, fixed:S, measured[:SCALE]

    @property
    def slug(self) -> str:
        return re.sub(r"[^a-z0-9]+", "_", self.label.lower()).strip("_")


@dataclass(frozen=True)
class Grid:
    """The configurations every variant of an experiment runs."""

    worlds: Sequence[str]
    peds: Sequence[int]
    modes: Sequence[tuple[bool, bool]] = (GLOBAL,)
    seeds: int = 5
    goals: int = 20
    first_seed: int = 0  # seeds first_seed .. first_seed + seeds - 1
    env_version: int = STANDARD_VERSION  # crowdnav_bench.envs.versions

    def specs(self, variant: Variant) -> list[RunSpec]:
        specs = []
        seeds = range(self.first_seed, self.first_seed + self.seeds)
        for global_plan, changed_map in self.modes:
            specs += expand_sweep(
                [variant.planner], self.worlds, self.peds, seeds,
                global_plan=global_plan, changed_map=changed_map, goals=self.goals,
                planner_settings=variant.settings, sim_overrides=variant.sim,
                env_version=self.env_version, latency=variant.latency,
            )  # fmt: skip
        return specs

    def cells(self) -> list[tuple[str, int, str]]:
        """Every (world, peds, mode) of the grid, as `Results.runs` takes them."""
        return [(w, n, mode_name(*m)) for m in self.modes for w in self.worlds for n in self.peds]

    def pair_groups(self, results: Mapping[str, Results]) -> list:
        """`write_pairs`' groups: every cell of the grid with every variant."""
        return [({}, results, cell) for cell in self.cells()]

    def env_note(self) -> str:
        """Which env the runs used, for a table's notes."""
        return f"Env v{self.env_version}: {env_version(self.env_version).summary}."


def parse_args(description: str, argv: Sequence[str] | None = None) -> argparse.Namespace:
    parser = argparse.ArgumentParser(description=description)
    parser.add_argument("--workers", type=int, default=2, help="parallel runs (default 2)")
    parser.add_argument("--fresh", action="store_true", help="delete stored runs, run again")
    parser.add_argument("--fresh-planners", default="", metavar="NAMES",
                        help="comma-separated planners whose stored runs alone are deleted and "
                             "run again (after new weights of those planners)")  # fmt: skip
    parser.add_argument("--no-progress", dest="progress", action="store_false")
    parser.add_argument("--mix-platforms", action="store_true",
                        help="finish runs begun on another platform")  # fmt: skip
    args = parser.parse_args(argv)
    if args.workers < 1:
        parser.error(f"--workers must be >= 1, got {args.workers}")
    args.fresh_planners = {p.strip() for p in args.fresh_planners.split(",") if p.strip()}
    return args


def subset_option(argv: list[str], flag: str, choices: tuple[str, ...]) -> tuple[tuple, list[str]]:
    """A comma-separated subset of ``choices`` after ``flag`` (all of them without it), in the
    order of ``choices``, and the other arguments."""
    if flag not in argv:
        return choices, argv
    i = argv.index(flag)
    if i + 1 == len(argv):
        sys.exit(f"{flag} needs a comma-separated list of: {', '.join(choices)}")
    wanted = tuple(x.strip() for x in argv[i + 1].split(",") if x.strip())
    unknown = [x for x in wanted if x not in choices]
    if unknown:
        sys.exit(f"{flag}: unknown {', '.join(unknown)}; choose from {', '.join(choices)}")
    return tuple(x for x in choices if x in wanted), argv[:i] + argv[i + 2 :]


def run_variant(experiment: str, variant: Variant, grid: Grid, args: argparse.Namespace) -> Results:
    """Run (or finish) one variant's sweep; return its summary and trial records."""
    out = RESULTS / experiment / variant.slug
    specs = grid.specs(variant)
    if (args.fresh or variant.planner in args.fresh_planners) and out.exists():
        shutil.rmtree(out)
    store = ResultsStore(out)
    resume = store.has_results()
    if resume:
        try:
            stored_runs = store.read_sweep()["runs"]
        except ResultsError as exc:
            sys.exit(f"{experiment}: {exc}; rerun with --fresh")
        if [RunSpec.from_dict(r) for r in stored_runs] != specs:
            sys.exit(f"{experiment}: {out} holds other runs than this script's; rerun with --fresh")
    runs = [s.to_dict() for s in specs]
    sweep = {"versions": versions(), "command": command_line(),
             "options": {"variant": variant.label}, "runs": runs}  # fmt: skip
    print(f"{experiment}: {variant.label}: {len(specs)} run(s) -> {out}", file=sys.stderr)
    try:
        result = run_sweep(specs, store, sweep, workers=args.workers, resume=resume,
                           progress=args.progress, mix_platforms=args.mix_platforms)  # fmt: skip
    except ResultsError as exc:
        sys.exit(f"{experiment}: {exc}")
    if result.errors:
        sys.exit(f"{experiment}: {variant.label}: " + "; ".join(result.errors))
    return load_results(experiment, variant, grid)


@dataclass
class Results:
    """One variant's finished sweep: the evaluator's summary and every trial record."""

    summary: Mapping[str, Any]
    trials: Mapping[str, Mapping[int, Mapping[str, Any]]]  # run_id -> trial index -> record

    def runs(self, world: str, peds: int, mode: str) -> list[dict[str, Any]]:
        """The runs of one cell (all seeds), in seed order."""
        runs = [r for r in self.summary["runs"] if _cell(r["spec"]) == (world, peds, mode)]
        return sorted(runs, key=lambda r: r["spec"]["seed"])

    def metrics(self, world: str, peds: int, mode: str) -> dict[str, Any]:
        """{figure: {mean, ci95, lo, hi, n}} of one cell, metrics and timing merged."""
        group = aggregate(self.runs(world, peds, mode))
        return {**group["metrics"], **group["timing"]}


def _cell(spec: Mapping[str, Any]) -> tuple[str, int, str]:
    return spec["world"], spec["peds"], mode_name(spec["global_plan"], spec["changed_map"])


def load_results(experiment: str, variant: Variant, grid: Grid) -> Results:
    """A variant's stored sweep, all of it finished (`run_variant` first)."""
    out, specs = RESULTS / experiment / variant.slug, grid.specs(variant)
    store = ResultsStore(out)
    try:
        summary = json.loads((out / "summary.json").read_text())
        trials = store.load(specs).trials
    except (OSError, json.JSONDecodeError, ResultsError) as exc:
        sys.exit(f"{experiment}: {variant.label}: {exc}")
    results = Results(summary, trials)
    for cell in grid.cells():
        if problem := weights_differ(results.runs(*cell)):
            sys.exit(f"{experiment}: {variant.label}: {'/'.join(map(str, cell))}: {problem}")
    for run in summary["runs"]:
        missing = [k for k in NEEDED if k not in run["metrics"]]
        if missing:  # results from before the protocol counted both kinds of contact
            sys.exit(f"{experiment}: {out / 'summary.json'}: run {run['run_id']} lacks "
                     f"{', '.join(missing)}; rerun with --fresh")  # fmt: skip
    return results


def mode_name(global_plan: bool, changed_map: bool) -> str:
    plan = "global" if global_plan else "noglobal"
    return f"{plan}-changed" if changed_map else plan


# ----------------------------------------------------------------------------- tables
@dataclass(frozen=True)
class Figure:
    """One table cell: a value and its 95 % interval.

    A rate over trials and a paired difference carry their own (asymmetric) ``lo``/``hi`` and
    print as ``0.45 [0.33, 0.58]``; a mean over seeds prints as ``12.1 ± 0.8``. ``mark`` follows
    the figure (``*`` on a significant difference).
    """

    mean: float | None
    ci95: float | None = None
    digits: int = 2
    lo: float | None = None
    hi: float | None = None
    signed: bool = False
    mark: str = ""

    @classmethod
    def of(cls, stat: Mapping[str, Any] | None, scale: float = 1.0, digits: int = 2) -> Figure:
        if not stat or stat.get("mean") is None:
            return cls(None, None, digits)
        mean, ci = stat["mean"] * scale, stat.get("ci95")
        if "successes" in stat and stat.get("lo") is not None:  # a pooled rate
            return cls(mean, None, digits, stat["lo"] * scale, stat["hi"] * scale)
        return cls(mean, None if ci is None else ci * scale, digits)

    @classmethod
    def difference(cls, comparison: Mapping[str, Any], digits: int = 2) -> Figure:
        """A `paired_comparison`: a minus b, its interval, ``*`` where it excludes 0."""
        significant = comparison["verdict"] in ("ahead", "behind")
        return cls(comparison["difference"], None, digits, comparison["lo"], comparison["hi"],
                   signed=True, mark="*" if significant else "")  # fmt: skip

    def bounds(self) -> tuple[float | None, float | None]:
        if self.lo is not None or self.mean is None or self.ci95 is None:
            return self.lo, self.hi
        return self.mean - self.ci95, self.mean + self.ci95

    def __str__(self) -> str:
        if self.mean is None:
            return "–"
        sign = "+" if self.signed else ""
        text = f"{self.mean:{sign}.{self.digits}f}"
        if self.lo is not None:
            text += f" [{self.lo:{sign}.{self.digits}f}, {self.hi:{sign}.{self.digits}f}]"
        elif self.ci95 is not None:
            text += f" ± {self.ci95:.{self.digits}f}"
        return text + self.mark


def compare(a: Results | None, b: Results, cell: tuple[str, int, str], name: str, vary=()) -> dict:
    """Cells for a against b on one cell's seeds: both success rates' paired differences and
    verdicts (for a). With ``a`` None the same cells, blank (a table's reference row). ``vary``:
    the spec fields a and b may differ in (`paired_comparison`)."""
    row: dict[str, Any] = {}
    for metric, rule in (("success_rate", "own"), ("paper_success_rate", "paper")):
        if a is None:
            row[f"{rule} Δ {name}"], row[f"{rule} {name}"] = Figure(None), "–"
            continue
        got = paired_comparison(a.runs(*cell), b.runs(*cell), a.trials, b.trials, metric=metric,
                                vary=vary)  # fmt: skip
        row[f"{rule} Δ {name}"] = Figure.difference(got)
        row[f"{rule} {name}"] = got["verdict"]
    return row


def success_figures(m: Mapping[str, Any]) -> dict[str, Figure]:
    """A cell's two success rates (`Results.metrics`), as table columns."""
    return {"own success": Figure.of(m["success_rate"]),
            "paper success": Figure.of(m["paper_success_rate"])}  # fmt: skip


def failure_figures(m: Mapping[str, Any]) -> dict[str, Figure]:
    """A cell's pedestrian-caused contacts and failures per run, as table columns."""
    return {
        "ped-caused / trial": Figure.of(m["pedestrian_contacts_per_trial"]),
        "ped. coll.": Figure.of(m["pedestrian_collisions"], digits=1),
        "static coll.": Figure.of(m["static_collisions"], digits=1),
        "timeouts": Figure.of(m["timeouts"], digits=1),
    }


def field_figures(m: Mapping[str, Any], goals: int) -> dict[str, Figure]:
    """The field's social-navigation metrics of a cell (docs/evaluator.md, "Metrics"), as table
    columns. Runs stored before these metrics existed show "–"."""
    return {
        "SPL": Figure.of(m.get("spl")),
        "min TTC s": Figure.of(m.get("mean_min_time_to_collision"), digits=1),
        "jerk m/s³": Figure.of(m.get("mean_jerk"), digits=1),
        "intimate s / trial": Figure.of(m.get("intimate_zone_time"), 1.0 / goals),
        "ped. delay %": Figure.of(m.get("pedestrian_delay_fraction"), 100.0, digits=1),
        "wall clearance m": Figure.of(m.get("min_static_clearance")),
    }


FIELD_NOTES = (
    "SPL: success weighted by the prior-map path length over the length driven. min TTC: each "
    "trial's smallest time to collision with a pedestrian (constant-velocity discs), mean over "
    "trials. jerk: mean |jerk| of the robot. intimate: time with a pedestrian closer than "
    "0.45 m, edge to edge. ped. delay: the time the robot costs the people near it, as a share "
    "of their time near it. wall clearance: the smallest gap to static geometry over a run. "
    "Each a mean over seeds ± 95 % t-interval; definitions in docs/evaluator.md."
)


SUCCESS_NOTES = (
    "Two success rates: *own*, the robot's own (goal reached with no collision it caused and "
    "no static collision, in time; a pedestrian walking into it does not fail the trial), and "
    "*paper*, the paper's rule (goal reached with no contact at all). The paper's published "
    "figures compare with the paper's rule. Rates are pooled over every trial of a cell, "
    "[95 % interval]: the wider of the Wilson interval and a seed-clustered bootstrap "
    "(trials of one seed share a crowd). ped-caused / trial: contacts a pedestrian caused "
    "(counted, the trial goes on), mean over seeds ± 95 % t-interval."
)
VERDICT_NOTES = (
    "Δ: a paired difference on the same seeds (same crowds), [95 % interval]: the wider of a "
    "paired seed-clustered bootstrap and the exact McNemar interval on trial pairs matched by "
    "(seed, trial). Verdict at 95 %: ahead / behind when the whole interval is above / below "
    "0 (marked *), level otherwise."
)


def write_table(
    name: str, title: str, rows: Sequence[Mapping[str, Any]], notes: str = "",
    folder: Path | None = None,
) -> str:  # fmt: skip
    """``results/<name>.md`` (title, table, notes) and ``results/<name>.csv``; returns the md.

    In the CSV a `Figure` column becomes three numeric columns: the value, ``<column> lo`` and
    ``<column> hi`` (its 95 % interval; empty where there is none).
    """
    header = list(rows[0])
    lines = [f"# {title}", "", "| " + " | ".join(header) + " |",
             "| " + " | ".join("---" for _ in header) + " |"]  # fmt: skip
    lines += ["| " + " | ".join(_text(r[h]) for h in header) + " |" for r in rows]
    if notes:
        lines += ["", notes.strip()]
    markdown = "\n".join(lines) + "\n"
    folder = RESULTS if folder is None else folder
    folder.mkdir(parents=True, exist_ok=True)
    (folder / f"{name}.md").write_text(markdown)
    flat = [_flatten(r) for r in rows]
    buffer = io.StringIO()
    writer = csv.DictWriter(buffer, fieldnames=list(flat[0]), lineterminator="\n")
    writer.writeheader()
    writer.writerows(flat)
    (folder / f"{name}.csv").write_text(buffer.getvalue())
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
            lo, hi = value.bounds()
            for column, number in ((key, value.mean), (f"{key} lo", lo), (f"{key} hi", hi)):
                flat[column] = "" if number is None else repr(number)
        else:
            flat[key] = "" if value is None else value
    return flat


# ----------------------------------------------------------------------------- every pair
SEPARATED = ("ahead", "behind")


def pair_rows(results: Mapping[str, Results], cell: tuple[str, int, str]) -> list[dict[str, Any]]:
    """Every pair of variants (a before b in ``results``' order) on one cell: paired on own
    success and, over the trials both complete, on time to goal."""
    rows = []
    for (la, a), (lb, b) in itertools.combinations(results.items(), 2):
        ra, rb = a.runs(*cell), b.runs(*cell)
        own = paired_comparison(ra, rb, a.trials, b.trials, metric="success_rate")
        time = paired_time_to_goal(ra, rb, a.trials, b.trials)
        rows.append({
            "world": cell[0], "peds": cell[1], "mode": cell[2], "a": la, "b": lb,
            "own Δ (a − b)": Figure.difference(own), "own": own["verdict"],
            "time Δ s (a − b)": _time_figure(time), "time": time["verdict"] or "–",
            "both done": time["pairs"],
        })  # fmt: skip
    return rows


def _time_figure(time: Mapping[str, Any]) -> Figure:
    if time["difference"] is None:
        return Figure(None)
    marked = time["verdict"] in ("faster", "slower")
    return Figure(time["difference"], None, 1, time["lo"], time["hi"], signed=True,
                  mark="*" if marked else "")  # fmt: skip


def separated_line(rows: Sequence[Mapping[str, Any]]) -> str:
    """ "N of M pairs separated" on own success, and how many of the level ones time ranks."""
    level = [r for r in rows if r["own"] not in SEPARATED]
    timed = sum(r["time"] in ("faster", "slower") for r in level)
    n = len(rows) - len(level)
    return (f"{n} of {len(rows)} pairs separated on own success; of the {len(level)} level "
            f"ones, {timed} separated on time to goal")  # fmt: skip


def write_pairs(
    name: str, title: str, groups, env_note: str, folder: Path | None = None
) -> list[str]:
    """``<name>_pairs.{md,csv}``: every pair of variants in each group, and per group (and in
    all) how many pairs the table separates. ``groups``: (leading columns, {label: Results},
    cell) triples, e.g. ``({}, results, ("lobby", 55, "global"))`` per cell of a table.
    Returns each group's `separated_line`, then the one of all pairs."""
    rows, counts, lines = [], [], []
    for columns, results, cell in groups:
        got = [{**columns, **row} for row in pair_rows(results, cell)]
        rows += got
        counts.append(separated_line(got))
        where = ", ".join([*map(str, columns.values()), cell[0], f"{cell[1]} pedestrians", cell[2]])
        lines.append(f"- {where}: {counts[-1]}.")
    counts.append(separated_line(rows))
    lines.append(f"- In all: {counts[-1]}.")
    notes = "\n".join([
        f"{env_note} Own success: the robot's own success rate. {VERDICT_NOTES} Time Δ: a's "
        "time to goal minus b's, mean over the trials both complete (paired by seed and "
        "trial: the same leg in the same crowd), [95 % interval]: the wider of a paired "
        "seed-clustered bootstrap and a t-interval over the pairs; faster / slower (marked *) "
        "when the whole interval is below / above 0.", "", *lines,
    ])  # fmt: skip
    write_table(f"{name}_pairs", f"{title}: every pair of planners", rows, notes, folder)
    return counts
