"""Table 2 of the paper: a changed map. Square with 25 pedestrians and static obstacles on the
routes that are not on the prior map; the global plan is computed on the prior map, so it runs
through them. DRL-VO against CrowdSurfer, 20 goals, 3 seeds. Run from the repository root:

    python experiments/table2_changed_map.py [--workers 2] [--fresh]

Writes experiments/results/table2_changed_map.{md,csv}.
"""

from common import (
    CHANGED,
    Figure,
    Grid,
    Variant,
    group_metrics,
    parse_args,
    run_variant,
    write_table,
)

NAME = "table2_changed_map"
GRID = Grid(worlds=["square"], peds=[25], modes=[CHANGED], seeds=3)
VARIANTS = [Variant("DRL-VO", "drl_vo"), Variant("CrowdSurfer", "crowdsurfer")]


def main(argv=None) -> str:
    args = parse_args(__doc__.splitlines()[0], argv)
    rows = []
    for variant in VARIANTS:
        m = group_metrics(run_variant(NAME, variant, GRID, args))[("square", 25, "global-changed")]
        rows.append({
            "planner": variant.label,
            "success": Figure.of(m["success_rate"]),
            "paper success": None,
            "static collisions": Figure.of(m["static_collisions"], digits=1),
            "ped. collisions": Figure.of(m["pedestrian_collisions"], digits=1),
            "timeouts": Figure.of(m["timeouts"], digits=1),
            "time s": Figure.of(m["avg_time"], digits=1),
        })  # fmt: skip
    notes = (
        "Mean ± 95 % CI over 3 seeds; failures per run of 20 trials. The paper's figures for "
        "this table are not in our reference notes (n/a)."
    )
    return write_table(NAME, "Table 2: changed map (Square, 25 pedestrians)", rows, notes)


if __name__ == "__main__":
    print(main())
