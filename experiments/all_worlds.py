"""Beyond the paper: every benchmark planner in all six worlds at 35 and 55 pedestrians, with
the social metrics. Global plan, 20 goals, 3 seeds. Run from the repository root:

    python experiments/all_worlds.py [--workers 2] [--fresh]

Writes experiments/results/all_worlds.{md,csv} and the success rates alone, one column per
planner, as all_worlds_success.{md,csv}.
"""

from common import (
    GLOBAL,
    Figure,
    Grid,
    Variant,
    group_metrics,
    parse_args,
    run_variant,
    write_table,
)

from crowdnav_bench.world.loader import BUILTIN_WORLDS

NAME = "all_worlds"
GRID = Grid(worlds=list(BUILTIN_WORLDS), peds=[35, 55], modes=[GLOBAL], seeds=3)
VARIANTS = [
    Variant("pure pursuit", "pure_pursuit"),
    Variant("social force", "social_force"),
    Variant("DWA", "dwa"),
    Variant("PRIEST", "priest"),
    Variant("DRL-VO", "drl_vo"),
    Variant("CrowdSurfer", "crowdsurfer"),
]


def main(argv=None) -> str:
    args = parse_args(__doc__.splitlines()[0], argv)
    metrics = {v.label: group_metrics(run_variant(NAME, v, GRID, args)) for v in VARIANTS}
    rows, success = [], []
    for world in GRID.worlds:
        for peds in GRID.peds:
            cell = len(rows)
            for variant in VARIANTS:
                m = metrics[variant.label][(world, peds, "global")]
                rows.append({
                    "world": world, "peds": peds, "planner": variant.label,
                    "success": Figure.of(m["success_rate"]),
                    "ped. coll.": Figure.of(m["pedestrian_collisions"], digits=1),
                    "static coll.": Figure.of(m["static_collisions"], digits=1),
                    "timeouts": Figure.of(m["timeouts"], digits=1),
                    "speed m/s": Figure.of(m["avg_speed"]),
                    "min gap m": Figure.of(m["min_pedestrian_distance"]),
                    "time < 1.2 m %": Figure.of(m["personal_space_fraction"], 100.0, digits=1),
                    "irregularity rad/m": Figure.of(m["path_irregularity"]),
                })  # fmt: skip
            success.append(
                {"world": world, "peds": peds} | {r["planner"]: r["success"] for r in rows[cell:]}
            )
    notes = (
        "Mean ± 95 % CI over 3 seeds; failures per run of 20 trials; min gap: the smallest "
        "distance between the robot's and a pedestrian's disc over a run (negative: contact); "
        "time < 1.2 m: share of driving time with a pedestrian within 1.2 m."
    )
    write_table(
        f"{NAME}_success", "All six worlds: success rate", success,
        "Mean ± 95 % CI over 3 seeds of 20 goals each, global plan; the full table with the "
        "failures and social metrics is all_worlds.md.",
    )  # fmt: skip
    return write_table(NAME, "All six worlds: every planner", rows, notes)


if __name__ == "__main__":
    print(main())
