"""Table 1 of the paper: DRL-VO against CrowdSurfer, with the global plan and without it.

Lobby (the training world), Cumberland and Square (unseen) at 35 and 55 pedestrians; the path
is the prior-map global plan, or the straight start-goal segment ("no plan"); 20 goals, 5 seeds.
Both success rates with 95 % intervals, and CrowdSurfer against DRL-VO paired on the same seeds
in every cell. Run from the repository root:

    python experiments/table1_comparison.py [--workers 2] [--fresh]

Writes experiments/results/table1_comparison.{md,csv} and table1_headline.{md,csv}.
"""

from common import (
    FIELD_NOTES,
    GLOBAL,
    NO_GLOBAL,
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
from paper import CROWDSURFER_SUCCESS_RANGE, DRL_VO_SUCCESS, HEADLINE

NAME = "table1_comparison"
GRID = Grid(
    worlds=["lobby", "cumberland", "square"],
    peds=[35, 55],
    modes=[GLOBAL, NO_GLOBAL],
)
VARIANTS = [Variant("DRL-VO", "drl_vo"), Variant("CrowdSurfer", "crowdsurfer")]
PLAN = {"global": "global plan", "noglobal": "no plan"}


def paper_success(planner: str, world: str, peds: int, mode: str):
    if mode != "global":
        return None
    if planner == "DRL-VO":
        return DRL_VO_SUCCESS[(world, peds)]
    low, high = CROWDSURFER_SUCCESS_RANGE
    return f"{low:.2f}–{high:.2f}"


def main(argv=None) -> str:
    args = parse_args(__doc__.splitlines()[0], argv)
    results = {v.label: run_variant(NAME, v, GRID, args) for v in VARIANTS}
    rows, headline = [], []
    for mode in PLAN:
        for world in GRID.worlds:
            for peds in GRID.peds:
                cell = (world, peds, mode)
                for variant in VARIANTS:
                    m = results[variant.label].metrics(*cell)
                    rows.append({
                        "world": world, "peds": peds, "path": PLAN[mode],
                        "planner": variant.label,
                        "own success": Figure.of(m["success_rate"]),
                        "paper success": Figure.of(m["paper_success_rate"]),
                        "paper's figure": paper_success(variant.label, *cell),
                        "ped-caused / trial": Figure.of(m["pedestrian_contacts_per_trial"]),
                        "time s": Figure.of(m["avg_time"], digits=1),
                        "length m": Figure.of(m["avg_path_length"], digits=1),
                        "speed m/s": Figure.of(m["avg_speed"]),
                        **field_figures(m, GRID.goals),
                    })  # fmt: skip
                drl, cs = results["DRL-VO"], results["CrowdSurfer"]
                headline.append({
                    "world": world, "peds": peds, "path": PLAN[mode],
                    "CrowdSurfer own": Figure.of(cs.metrics(*cell)["success_rate"]),
                    "DRL-VO own": Figure.of(drl.metrics(*cell)["success_rate"]),
                    "CrowdSurfer paper": Figure.of(cs.metrics(*cell)["paper_success_rate"]),
                    "DRL-VO paper": Figure.of(drl.metrics(*cell)["paper_success_rate"]),
                    **compare(cs, drl, cell, "vs DRL-VO"),
                })  # fmt: skip
    write_pairs(NAME, "Table 1", GRID.pair_groups(results), GRID.env_note())
    notes = (
        f"{GRID.env_note()} "
        f"{GRID.seeds} seeds of the 20-goal protocol. {SUCCESS_NOTES} Time, length and speed: "
        "over the robot's own successful trials, mean over seeds ± 95 % t-interval. The "
        "paper's per-cell CrowdSurfer figures are not in our reference notes, only their "
        f"range; its time, length and speed and its no-plan figures neither. Paper headline: "
        f"{HEADLINE}. {FIELD_NOTES}"
    )
    table = write_table(NAME, "Table 1: DRL-VO vs CrowdSurfer", rows, notes)
    summary = write_table(
        "table1_headline", "Table 1 headline: CrowdSurfer against DRL-VO, paired by seed",
        headline, f"{VERDICT_NOTES} Verdicts are CrowdSurfer's. {SUCCESS_NOTES}",
    )  # fmt: skip
    return table + "\n" + summary


if __name__ == "__main__":
    print(main())
