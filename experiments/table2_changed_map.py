"""Table 2 of the paper: a changed map. Square with 25 pedestrians and static obstacles on the
routes that are not on the prior map; the global plan is computed on the prior map, so it runs
through them. DRL-VO against CrowdSurfer, 20 goals, 5 seeds, CrowdSurfer paired against DRL-VO
on the same seeds. Run from the repository root:

    python experiments/table2_changed_map.py [--workers 2] [--fresh]

Writes experiments/results/table2_changed_map.{md,csv}.
"""

from common import (
    CHANGED,
    FIELD_NOTES,
    SUCCESS_NOTES,
    VERDICT_NOTES,
    Figure,
    Grid,
    Variant,
    compare,
    field_figures,
    parse_args,
    run_variant,
    write_pairs,
    write_table,
)

NAME = "table2_changed_map"
GRID = Grid(worlds=["square"], peds=[25], modes=[CHANGED])
VARIANTS = [Variant("DRL-VO", "drl_vo"), Variant("CrowdSurfer", "crowdsurfer")]
CELL = ("square", 25, "global-changed")


def main(argv=None) -> str:
    args = parse_args(__doc__.splitlines()[0], argv)
    results = {v.label: run_variant(NAME, v, GRID, args) for v in VARIANTS}
    rows = []
    for variant in VARIANTS:
        m = results[variant.label].metrics(*CELL)
        against = results["CrowdSurfer"] if variant.label == "DRL-VO" else None
        rows.append({
            "planner": variant.label,
            "own success": Figure.of(m["success_rate"]),
            "paper success": Figure.of(m["paper_success_rate"]),
            "paper's figure": None,
            "ped-caused / trial": Figure.of(m["pedestrian_contacts_per_trial"]),
            "static collisions": Figure.of(m["static_collisions"], digits=1),
            "ped. collisions": Figure.of(m["pedestrian_collisions"], digits=1),
            "timeouts": Figure.of(m["timeouts"], digits=1),
            "time s": Figure.of(m["avg_time"], digits=1),
            **field_figures(m, GRID.goals),
            **compare(against, results[variant.label], CELL, "CrowdSurfer vs this"),
        })  # fmt: skip
    write_pairs(NAME, "Table 2", GRID.pair_groups(results), GRID.env_note())
    notes = (
        f"{GRID.env_note()} "
        f"{GRID.seeds} seeds. {SUCCESS_NOTES} Failures per run of 20 trials, mean over seeds "
        f"± 95 % t-interval (ped. collisions: robot-caused only). {VERDICT_NOTES} The paper's "
        f"figures for this table are not in our reference notes (n/a). {FIELD_NOTES}"
    )
    return write_table(NAME, "Table 2: changed map (Square, 25 pedestrians)", rows, notes)


if __name__ == "__main__":
    print(main())
