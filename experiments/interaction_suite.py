"""The interaction suite: every benchmark planner in each scenario of worlds/suite/ (frontal
approach, overtaking a slower group, perpendicular crossing, crossing flow, blind corner,
doorway, narrow corridor, standing group) at each of its three densities, by the suite's own
protocol (docs/interaction_suite.md): 8 short trials per cell, each from the scenario's start to
its one goal in a fresh crowd seeded by (seed 0, trial), the same crowds for every planner.
Every planner is paired against PRIEST on the same trials. Run from the repository root:

    python experiments/interaction_suite.py [--workers 2] [--fresh] [--planners blind,dwa]
    python experiments/interaction_suite.py --scenes   # docs/images/interaction_suite_scenes.png

``--planners`` runs some of them (two processes side by side, or the cheap ones first),
prints their own success and draws the picture of them alone; with all of them the tables are
written to
experiments/results/interaction_suite{,_success,_pairs}.{md,csv}, with the success-by-scenario
picture interaction_suite.png.
"""

import sys
import tempfile
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, replace
from pathlib import Path

import common
from all_worlds import MARKS, REFERENCE, VARIANTS
from common import (
    FIELD_NOTES,
    SUCCESS_NOTES,
    VERDICT_NOTES,
    Figure,
    Grid,
    compare,
    failure_figures,
    field_figures,
    parse_args,
    run_variant,
    subset_option,
    success_figures,
    write_pairs,
    write_table,
)

from crowdnav_bench.envs.versions import STANDARD_VERSION
from crowdnav_bench.eval.stats import mcnemar, wilson
from crowdnav_bench.world.loader import SUITE_SCENARIOS, load_world

NAME = "interaction_suite"
TRIALS = 8  # per cell (scenario x density): about 1 core-hour for the whole table


@dataclass(frozen=True)
class SuiteGrid:
    """Each scenario at its own densities (a `Grid` runs every world at every crowd size);
    the same interface as `Grid` for `run_variant` and the tables."""

    densities: Mapping[str, Sequence[int]]
    seeds: int = 1
    goals: int = TRIALS  # an interaction scenario's run: this many trials
    first_seed: int = 0
    env_version: int = STANDARD_VERSION

    def parts(self) -> list[Grid]:
        return [Grid(worlds=[w], peds=list(p), seeds=self.seeds, goals=self.goals,
                     first_seed=self.first_seed, env_version=self.env_version)
                for w, p in self.densities.items()]  # fmt: skip

    def specs(self, variant):
        return [spec for grid in self.parts() for spec in grid.specs(variant)]

    def cells(self) -> list[tuple[str, int, str]]:
        return [cell for grid in self.parts() for cell in grid.cells()]

    def pair_groups(self, results):
        return [({}, results, cell) for cell in self.cells()]

    def env_note(self) -> str:
        return self.parts()[0].env_note()


GRID = SuiteGrid({name: load_world(name).interaction.peds for name in SUITE_SCENARIOS})
LABELS = tuple(v.label for v in VARIANTS)


def main(argv=None) -> str:
    argv = list(sys.argv[1:] if argv is None else argv)
    if argv == ["--scenes"]:
        return str(scenes(Path(__file__).resolve().parents[1] / "docs" / "images"))
    chosen, argv = subset_option(argv, "--planners", tuple(v.planner for v in VARIANTS))
    args = parse_args(__doc__.splitlines()[0], argv)
    results = {v.label: run_variant(NAME, v, GRID, args) for v in VARIANTS if v.planner in chosen}
    if len(results) < len(VARIANTS):  # a part: own success printed, no verdicts, no tables
        lines = success_lines(results)
        plot(lines, tuple(results))  # the picture of the planners run so far
        with tempfile.TemporaryDirectory() as folder:
            title = "Interaction suite (part): own success"
            return write_table(f"{NAME}_part", title, lines, "No verdicts.", Path(folder))
    return tables(results)


# ----------------------------------------------------------------------------- pooled cells
def trial_records(got, cells) -> list[dict]:
    """Every trial record of ``cells``, in cell, seed and trial order."""
    return [got.trials[run["run_id"]][i] for cell in cells for run in got.runs(*cell)
            for i in sorted(got.trials[run["run_id"]])]  # fmt: skip


def pooled(results, cells, label: str) -> tuple[Figure, str]:
    """``label``'s own success over the trials of several cells, with its Wilson interval
    (the suite's trials are independent: each has its own crowd), and its McNemar verdict
    against the reference on the same trials ("" for the reference, or without it)."""
    mine = [r["success"] for r in trial_records(results[label], cells)]
    lo, hi = wilson(sum(mine), len(mine))
    figure = Figure(sum(mine) / len(mine), None, 2, lo, hi)
    if label == REFERENCE or REFERENCE not in results:
        return figure, ""
    theirs = [r["success"] for r in trial_records(results[REFERENCE], cells)]
    test = mcnemar(list(zip(mine, theirs, strict=True)))
    verdict = "ahead" if test["lo"] > 0 else "behind" if test["hi"] < 0 else "level"
    return figure, verdict


# ----------------------------------------------------------------------------- tables
def tables(results: dict) -> str:
    """The three tables and the picture from every planner's `Results`; returns the success
    table."""
    rows, success = [], []
    for scenario, densities in GRID.densities.items():
        cells = [(scenario, n, "global") for n in densities]
        for cell in cells:
            line = {"scenario": scenario, "peds": cell[1]}
            for variant in VARIANTS:
                got = results[variant.label]
                m = got.metrics(*cell)
                mine = None if variant.label == REFERENCE else got
                versus = compare(mine, results[REFERENCE], cell, f"vs {REFERENCE}")
                rows.append({
                    "scenario": scenario, "peds": cell[1], "planner": variant.label,
                    **success_figures(m), **versus, **failure_figures(m),
                    "time s": Figure.of(m["avg_time"], digits=1),
                    **field_figures(m, GRID.goals),
                })  # fmt: skip
                mark = MARKS.get(versus[f"own vs {REFERENCE}"], "")
                line[variant.label] = replace(rows[-1]["own success"], mark=mark)
            success.append(line)
        success.append(pooled_line(results, scenario, cells))
    success.append(pooled_line(results, "every scenario", GRID.cells()))
    write_pairs(NAME, "Interaction suite", GRID.pair_groups(results), GRID.env_note())
    protocol = (
        f"{GRID.env_note()} The interaction suite's protocol: {GRID.goals} trials per "
        "scenario and density, each from the scenario's start to its one goal in a fresh "
        f"crowd (seed {GRID.first_seed}, trials 0-{GRID.goals - 1}: the same crowds for every "
        "planner), global plan; docs/interaction_suite.md."
    )
    write_table(NAME, "Interaction suite: every planner", rows, (
        f"{protocol} {SUCCESS_NOTES} {VERDICT_NOTES} Verdicts are each planner's against "
        f"{REFERENCE}. Failures: trials of the {GRID.goals} failed that way (ped. coll.: "
        f"robot-caused only). time: mean time to goal over the successful trials. {FIELD_NOTES}"
    ))  # fmt: skip
    plot(success, LABELS)
    return write_table(f"{NAME}_success", "Interaction suite: own success", success, (
        f"{protocol} Own success (goal reached with no collision the robot caused and no "
        "static collision, in time), [95 % interval]. Per density: the Wilson interval of "
        f"its {GRID.goals} trials; rows *all*: pooled over the scenario's densities (and "
        "over every scenario), Wilson over the pooled trials, which are independent (each "
        "its own crowd). ▲ / ▼: ahead of / behind "
        f"{REFERENCE} at 95 % by McNemar's exact test on the same trials ({NAME}.md has the "
        f"differences, failures and social metrics; {NAME}_pairs.md every pair; the picture "
        f"{NAME}.png)."
    ))  # fmt: skip


def pooled_line(results, scenario: str, cells) -> dict:
    line = {"scenario": scenario, "peds": "all"}
    for label in results:
        figure, verdict = pooled(results, cells, label)
        line[label] = replace(figure, mark=MARKS.get(verdict, ""))
    return line


def success_lines(results) -> list[dict]:
    """Own success per cell and pooled, of the planners in ``results`` (no verdicts)."""
    lines = []
    for scenario, densities in GRID.densities.items():
        cells = [(scenario, n, "global") for n in densities]
        for cell in cells:
            lines.append({"scenario": scenario, "peds": cell[1]} | {
                label: Figure.of(got.metrics(*cell)["success_rate"])
                for label, got in results.items()})  # fmt: skip
        lines.append(pooled_line(results, scenario, cells))
    return [*lines, pooled_line(results, "every scenario", GRID.cells())]


def plot(success: list[dict], labels: tuple[str, ...]) -> None:
    """interaction_suite.png: one panel per scenario, a bar per planner (of ``labels``) and crowd
    size (own success) with its 95 % interval."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(2, 4, figsize=(14, 6.2), sharey=True)
    width = 0.8 / len(labels)
    for ax, (scenario, densities) in zip(axes.flat, GRID.densities.items(), strict=True):
        lines = {line["peds"]: line for line in success if line["scenario"] == scenario}
        for k, label in enumerate(labels):
            x = [i + (k - (len(labels) - 1) / 2) * width for i in range(len(densities))]
            figures = [lines[n][label] for n in densities]
            y = [f.mean for f in figures]
            err = [[f.mean - f.lo for f in figures], [f.hi - f.mean for f in figures]]
            ax.bar(x, y, width, color=f"C{LABELS.index(label)}", label=label)
            ax.errorbar(x, y, yerr=err, fmt="none", ecolor="0.3", elinewidth=0.8, capsize=1.5)
        ax.set_xticks(range(len(densities)), [str(n) for n in densities])
        ax.set_title(scenario.replace("_", " "))
        ax.set_ylim(0, 1.05)
        ax.grid(axis="y", alpha=0.3)
    for ax in axes[1]:
        ax.set_xlabel("pedestrians")
    for ax in axes[:, 0]:
        ax.set_ylabel("own success")
    fig.legend(*axes[0, 0].get_legend_handles_labels(), loc="lower center", ncol=len(labels),
               frameon=False)  # fmt: skip
    fig.suptitle(f"Interaction suite: own success by scenario and crowd size ({GRID.goals} "
                 "trials each, 95 % Wilson intervals)")  # fmt: skip
    fig.tight_layout(rect=(0, 0.05, 1, 1))
    fig.savefig(common.RESULTS / f"{NAME}.png", dpi=110)  # common's: tests point it elsewhere
    plt.close(fig)


def scenes(folder: Path) -> Path:
    """interaction_suite_scenes.png: every scenario at its gym id's (middle) density as a trial
    begins (seed 0): walls, the robot (red) with its global path and goal, the crowd."""
    import gymnasium as gym
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    import crowdnav_bench

    fig, axes = plt.subplots(2, 4, figsize=(14, 7))
    for ax, env_id in zip(axes.flat, crowdnav_bench.SUITE_ENV_IDS, strict=True):
        env = gym.make(env_id, render_mode="rgb_array").unwrapped
        env.reset(seed=0)
        ax.imshow(env.render())
        ax.set_title(f"{env.world.name.replace('_', ' ')} ({env.num_pedestrians} people)")
        ax.set_axis_off()
    fig.tight_layout()
    path = folder / f"{NAME}_scenes.png"
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return path


if __name__ == "__main__":
    print(main())
