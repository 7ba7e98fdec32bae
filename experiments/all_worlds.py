"""Beyond the paper: every benchmark planner in all six worlds at 35 and 55 pedestrians, with
the social metrics; `blind` (a path follower that never brakes or yields) is the lower bound
that shows how much of the avoiding the crowd does. Global plan, 20 goals, 5 seeds; every
planner is paired against PRIEST on the same seeds. Run from the repository root:

    python experiments/all_worlds.py [--workers 2] [--fresh]

Writes experiments/results/all_worlds.{md,csv} and both success rates alone, one column per
planner, as all_worlds_success.{md,csv}. Cost at env v0: 5.5 core-hours of runs (PRIEST 3.2,
CrowdSurfer 1.6) on this project's 2-core machine, both cores busy.
"""

from dataclasses import replace

from common import (
    FIELD_NOTES,
    GLOBAL,
    SUCCESS_NOTES,
    VERDICT_NOTES,
    Figure,
    Grid,
    Variant,
    compare,
    failure_figures,
    field_figures,
    parse_args,
    run_variant,
    success_figures,
    write_pairs,
    write_table,
)

from crowdnav_bench.world.loader import BUILTIN_WORLDS

NAME = "all_worlds"
GRID = Grid(worlds=list(BUILTIN_WORLDS), peds=[35, 55], modes=[GLOBAL])
VARIANTS = [
    Variant("blind", "blind"),
    Variant("pure pursuit", "pure_pursuit"),
    Variant("social force", "social_force"),
    Variant("DWA", "dwa"),
    Variant("PRIEST", "priest"),
    Variant("DRL-VO", "drl_vo"),
    Variant("CrowdSurfer", "crowdsurfer"),
]
REFERENCE = "PRIEST"  # the planner every other one is paired against
MARKS = {"ahead": " ▲", "behind": " ▼"}  # in the success table: significantly vs PRIEST


def main(argv=None) -> str:
    args = parse_args(__doc__.splitlines()[0], argv)
    results = {v.label: run_variant(NAME, v, GRID, args) for v in VARIANTS}
    return planner_tables(NAME, "All six worlds", GRID, results)


def planner_tables(name: str, title: str, grid: Grid, results: dict) -> str:
    """``<name>.md`` (every figure, each planner paired against PRIEST) and ``<name>_success.md``
    (both success rates, one column per planner, ▲ / ▼ where significantly apart from PRIEST)."""
    rows, success = [], []
    for world in grid.worlds:
        for peds in grid.peds:
            cell = (world, peds, "global")
            own = {"world": world, "peds": peds, "success": "own"}
            paper = {"world": world, "peds": peds, "success": "paper"}
            for variant in VARIANTS:
                m = results[variant.label].metrics(*cell)
                mine = None if variant.label == REFERENCE else results[variant.label]
                versus = compare(mine, results[REFERENCE], cell, f"vs {REFERENCE}")
                rows.append({
                    "world": world, "peds": peds, "planner": variant.label,
                    **success_figures(m), **versus, **failure_figures(m),
                    "speed m/s": Figure.of(m["avg_speed"]),
                    "min gap m": Figure.of(m["min_pedestrian_distance"]),
                    "time < 1.2 m %": Figure.of(m["personal_space_fraction"], 100.0, digits=1),
                    "irregularity rad/m": Figure.of(m["path_irregularity"]),
                    **field_figures(m, grid.goals),
                })  # fmt: skip
                for line, rule in ((own, "own"), (paper, "paper")):
                    figure = rows[-1][f"{rule} success"]
                    mark = MARKS.get(versus[f"{rule} vs {REFERENCE}"], "")
                    line[variant.label] = replace(figure, mark=mark)
            success += [own, paper]
    write_pairs(name, title, grid.pair_groups(results), grid.env_note())
    notes = (
        f"{grid.env_note()} "
        f"{grid.seeds} seeds, global plan. {SUCCESS_NOTES} {VERDICT_NOTES} Verdicts are each "
        f"planner's against {REFERENCE}. Failures per run of {grid.goals} trials (ped. coll.: "
        "robot-caused only), mean over seeds ± 95 % t-interval; min gap: the smallest distance "
        "between the robot's and a pedestrian's disc over a run (negative: contact); time < "
        f"1.2 m: share of driving time with a pedestrian within 1.2 m. {FIELD_NOTES}"
    )
    write_table(
        f"{name}_success", f"{title}: both success rates", success,
        f"{grid.env_note()} {grid.seeds} seeds of {grid.goals} goals each, global plan. "
        f"{SUCCESS_NOTES} ▲ / ▼: "
        f"ahead of / behind {REFERENCE} at 95 %, paired on the same seeds ({name}.md has the "
        f"differences, the failures and the social metrics; {name}_pairs.md every pair).",
    )  # fmt: skip
    return write_table(name, f"{title}: every planner", rows, notes)


if __name__ == "__main__":
    print(main())
