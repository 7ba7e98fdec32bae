"""The difficulty table: every crowd-reaction level against every benchmark planner.

How pedestrians treat the robot (``crowd.robot_reaction``) decides how much of the avoiding the
crowd does for the robot. For each level (invisible, pedsim, attentive, wall) every planner
runs the 20-goal protocol in Lobby at 55 pedestrians and Cumberland at 35, global plan, on
seeds 100-102, which no other experiment uses (so this table also checks the default on
held-out crowds). Per level and cell: both success rates, the pedestrian-caused contacts per
trial, and how many planner pairs a paired comparison on own success separates. The default
level is PEDSIM's (the paper's simulator), not the one this table ranks highest. Run from the
repository root:

    python experiments/difficulty.py [--workers 2] [--levels pedsim,attentive] [--planners ...]

``--levels`` / ``--planners`` run a part (e.g. two processes side by side). With every level
the tables are written to experiments/results/difficulty{,_summary,_pairs}.{md,csv}; with
``--levels`` alone the summary of those levels is printed and nothing written.
"""

import sys
import tempfile
from pathlib import Path

from common import (
    GLOBAL,
    SUCCESS_NOTES,
    Figure,
    Grid,
    Variant,
    failure_figures,
    parse_args,
    run_variant,
    subset_option,
    success_figures,
    write_pairs,
    write_table,
)

from crowdnav_bench.sim.config import REACTIONS

NAME = "difficulty"
LEVELS = tuple(REACTIONS)  # invisible, pedsim, attentive, wall
CELLS = {"lobby_55": ("lobby", 55), "cumberland_35": ("cumberland", 35)}
GRIDS = {
    key: Grid(worlds=[world], peds=[peds], modes=[GLOBAL], seeds=3, first_seed=100)
    for key, (world, peds) in CELLS.items()
}
GRID = GRIDS["lobby_55"]  # the first grid: tests check its stored specs (under STORE)
STORE = f"{NAME}/lobby_55"
PLANNERS = {
    "blind": "blind", "pure pursuit": "pure_pursuit", "DWA": "dwa",
    "social force": "social_force", "PRIEST": "priest", "DRL-VO": "drl_vo",
    "CrowdSurfer": "crowdsurfer",
}  # fmt: skip


def variant(label: str, level: str) -> Variant:
    return Variant(f"{label} {level}", PLANNERS[label], sim={"crowd": {"robot_reaction": level}})


VARIANTS = [variant(label, level) for level in LEVELS for label in PLANNERS]


def main(argv=None) -> str:
    argv = list(sys.argv[1:] if argv is None else argv)
    levels, argv = subset_option(argv, "--levels", LEVELS)
    planners, argv = subset_option(argv, "--planners", tuple(PLANNERS))
    args = parse_args(__doc__.splitlines()[0], argv)
    results = {
        (level, key, label): run_variant(f"{NAME}/{key}", variant(label, level), grid, args)
        for level in levels
        for key, grid in GRIDS.items()
        for label in planners
    }
    if planners != tuple(PLANNERS):
        return "part run; rerun without --planners to see the tables"
    if levels != LEVELS:  # tables of these levels alone, printed, not written
        with tempfile.TemporaryDirectory() as folder:
            return tables(results, levels, Path(folder))
    return tables(results)


def tables(everything: dict, levels: tuple[str, ...] = LEVELS, folder: Path | None = None) -> str:
    """The three tables from every (level, cell, planner)'s `Results`, written to ``folder``
    (default experiments/results/); returns the summary, the full table and the pair counts."""
    rows, summary, groups = [], [], []
    for level in levels:
        for key in GRIDS:
            world, peds = CELLS[key]
            cell = (world, peds, "global")
            results = {label: everything[(level, key, label)] for label in PLANNERS}
            own_line = {"level": level, "world": world, "peds": peds}
            for label, got in results.items():
                m = got.metrics(*cell)
                rows.append({
                    "level": level, "world": world, "peds": peds, "planner": label,
                    **success_figures(m), **failure_figures(m),
                })  # fmt: skip
                own_line[label] = Figure.of(m["success_rate"])
            groups.append(({"level": level}, results, cell))
            summary.append(own_line)
    note = GRID.env_note()
    counts = write_pairs(NAME, "Difficulty", groups, note, folder)
    for line, count in zip(summary, counts, strict=False):
        line["pairs separated"] = count.split(";")[0]
        own = {label: line[label].mean for label in PLANNERS}
        braking = [v for label, v in own.items() if label != "blind"]
        line["best − worst non-blind"] = f"{max(braking) - min(braking):.2f}"
        line["best − blind"] = f"{max(braking) - own['blind']:.2f}"
    seeds = f"seeds {GRID.first_seed}-{GRID.first_seed + GRID.seeds - 1}"
    notes = (
        f"{note} The level is set per run (--sim-option crowd.robot_reaction=LEVEL); Lobby at "
        f"55 and Cumberland at 35 pedestrians, global plan, {seeds} of {GRID.goals} goals. "
        f"{SUCCESS_NOTES}"
    )
    head = write_table(f"{NAME}_summary", "Difficulty: own success by crowd reaction", summary,
                       f"{notes} Pairs: of the 21 planner pairs, those a paired comparison on "
                       f"own success separates ({NAME}_pairs.md).", folder)  # fmt: skip
    table = write_table(NAME, "Difficulty: every level and planner", rows, notes, folder)
    return head + "\n" + table + "\n" + "\n".join(counts)


if __name__ == "__main__":
    print(main())
