"""Table 3 of the paper: PRIEST alone at 2, 10 and 12 iterations against CrowdSurfer.

Cumberland, 35 pedestrians, global plan, 20 goals, 5 seeds. PRIEST alone starts its
population from the default Gaussian around the path; CrowdSurfer starts it from 50 samples of
its learned prior and refines them with 2 PRIEST iterations. CrowdSurfer is paired against each
PRIEST variant on the same seeds. Run from the repository root:

    python experiments/table3_ablation.py [--workers 2] [--fresh]

Writes experiments/results/table3_ablation.{md,csv}.
"""

from common import (
    FIELD_NOTES,
    GLOBAL,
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
from paper import ABLATION_SUCCESS

NAME = "table3_ablation"
GRID = Grid(worlds=["cumberland"], peds=[35], modes=[GLOBAL])
VARIANTS = [
    Variant("PRIEST 2 it", "priest", {"iterations": 2}),
    Variant("PRIEST 10 it", "priest", {"iterations": 10}),
    Variant("PRIEST 12 it", "priest", {"iterations": 12}),
    Variant("CrowdSurfer", "crowdsurfer"),
]
CELL = ("cumberland", 35, "global")


def main(argv=None) -> str:
    args = parse_args(__doc__.splitlines()[0], argv)
    results = {v.label: run_variant(NAME, v, GRID, args) for v in VARIANTS}
    crowdsurfer = results["CrowdSurfer"]
    rows = []
    for variant in VARIANTS:
        m = results[variant.label].metrics(*CELL)
        against = None if variant.label == "CrowdSurfer" else crowdsurfer
        rows.append({
            "planner": variant.label,
            "own success": Figure.of(m["success_rate"]),
            "paper success": Figure.of(m["paper_success_rate"]),
            "paper's figure": ABLATION_SUCCESS[variant.label],
            "ped-caused / trial": Figure.of(m["pedestrian_contacts_per_trial"]),
            "time s": Figure.of(m["avg_time"], digits=1),
            "length m": Figure.of(m["avg_path_length"], digits=1),
            "speed m/s": Figure.of(m["avg_speed"]),
            "ped. collisions": Figure.of(m["pedestrian_collisions"], digits=1),
            "static collisions": Figure.of(m["static_collisions"], digits=1),
            "timeouts": Figure.of(m["timeouts"], digits=1),
            **field_figures(m, GRID.goals),
            **compare(against, results[variant.label], CELL, "CrowdSurfer vs this"),
        })  # fmt: skip
    write_pairs(NAME, "Table 3", GRID.pair_groups(results), GRID.env_note())
    notes = (
        f"{GRID.env_note()} "
        f"{GRID.seeds} seeds of the 20-goal protocol (Cumberland, 35 pedestrians, global "
        f"plan). {SUCCESS_NOTES} Time, length and speed over the robot's own successful "
        "trials; failures per run of 20 trials (ped. collisions: robot-caused only); mean over "
        f"seeds ± 95 % t-interval. {VERDICT_NOTES} The paper's time, length and speed for this "
        f"table are not in our reference notes. {FIELD_NOTES}"
    )
    return write_table(NAME, "Table 3: PRIEST alone vs CrowdSurfer (Cumberland, 35 pedestrians)",
                       rows, notes)  # fmt: skip


if __name__ == "__main__":
    print(main())
