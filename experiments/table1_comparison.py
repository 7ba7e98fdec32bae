"""Table 1 of the paper: DRL-VO against CrowdSurfer, with the global plan and without it.

Lobby (the training world), Cumberland and Square (unseen) at 35 and 55 pedestrians; the path
is the prior-map global plan, or the straight start-goal segment ("no plan"); 20 goals, 3 seeds,
mean ± 95 % CI. Run from the repository root:

    python experiments/table1_comparison.py [--workers 2] [--fresh]

Writes experiments/results/table1_comparison.{md,csv} and table1_headline.{md,csv}.
"""

from common import (
    GLOBAL,
    NO_GLOBAL,
    Figure,
    Grid,
    Variant,
    group_metrics,
    parse_args,
    run_variant,
    write_table,
)
from paper import CROWDSURFER_SUCCESS_RANGE, DRL_VO_SUCCESS, HEADLINE

NAME = "table1_comparison"
GRID = Grid(worlds=["lobby", "cumberland", "square"], peds=[35, 55], modes=[GLOBAL, NO_GLOBAL])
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
    metrics = {v.label: group_metrics(run_variant(NAME, v, GRID, args)) for v in VARIANTS}
    rows, headline = [], []
    for mode in PLAN:
        for world in GRID.worlds:
            for peds in GRID.peds:
                for variant in VARIANTS:
                    m = metrics[variant.label][(world, peds, mode)]
                    rows.append({
                        "world": world, "peds": peds, "path": PLAN[mode],
                        "planner": variant.label,
                        "success": Figure.of(m["success_rate"]),
                        "paper success": paper_success(variant.label, world, peds, mode),
                        "time s": Figure.of(m["avg_time"], digits=1),
                        "length m": Figure.of(m["avg_path_length"], digits=1),
                        "speed m/s": Figure.of(m["avg_speed"]),
                    })  # fmt: skip
                headline.append(compare(metrics, world, peds, mode))
    notes = (
        "Mean ± 95 % CI over 3 seeds of the 20-goal protocol; time, length and speed over "
        "successful trials only. The paper's per-cell CrowdSurfer figures are not in our "
        "reference notes, only their range; its time, length and speed and its no-plan "
        f"figures neither. Paper headline: {HEADLINE}."
    )
    table = write_table(NAME, "Table 1: DRL-VO vs CrowdSurfer", rows, notes)
    summary = write_table(
        "table1_headline", "Table 1 headline: CrowdSurfer's success minus DRL-VO's", headline,
        "A cell holds when CrowdSurfer's mean success is higher; 'clear' when the 95 % CIs "
        "do not overlap.",
    )  # fmt: skip
    return table + "\n" + summary


def compare(metrics, world: str, peds: int, mode: str) -> dict:
    drl = metrics["DRL-VO"][(world, peds, mode)]["success_rate"]
    cs = metrics["CrowdSurfer"][(world, peds, mode)]["success_rate"]
    gap = cs["mean"] - drl["mean"]
    overlap = abs(gap) <= (cs["ci95"] or 0.0) + (drl["ci95"] or 0.0)
    verdict = ("holds" if gap > 0 else "fails") + ("" if overlap else ", clear")
    return {"world": world, "peds": peds, "path": PLAN[mode], "DRL-VO": Figure.of(drl),
            "CrowdSurfer": Figure.of(cs), "difference": Figure(gap),
            "CrowdSurfer ahead": verdict}  # fmt: skip


if __name__ == "__main__":
    print(main())
