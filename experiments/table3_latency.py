"""Table 3 as a robot runs it: PRIEST at 2, 10 and 12 iterations and CrowdSurfer when each
planner call's own wall-clock time × 3 passes before its command takes effect
(``--latency measured:3``; the previous command holds meanwhile), so an iteration budget costs
what it costs. Table 3's set-up otherwise (Cumberland, 35 pedestrians, global plan, 20 goals,
5 seeds). Each variant is paired against its own lock-step Table 3 runs (read from
experiments/results/table3_ablation/, run there if missing), and CrowdSurfer against each PRIEST
variant under the latency. A measured run records its latencies, so its stored trials replay
bit for bit (``crowdnav-eval --replay-latency``); a fresh run differs with the machine's load:
run one process per core. Run from the repository root:

    python experiments/table3_latency.py [--workers 2] [--fresh]

Writes experiments/results/table3_latency{,_pairs}.{md,csv}.
"""

from dataclasses import replace

import table3_ablation as lockstep
from common import (
    SUCCESS_NOTES,
    VERDICT_NOTES,
    Figure,
    compare,
    failure_figures,
    parse_args,
    run_variant,
    success_figures,
    write_pairs,
    write_table,
)

NAME = "table3_latency"
LATENCY = "measured:3"
GRID, CELL = lockstep.GRID, lockstep.CELL
VARIANTS = [replace(v, latency=LATENCY) for v in lockstep.VARIANTS]


def main(argv=None) -> str:
    args = parse_args(__doc__.splitlines()[0], argv)
    ideal = {v.label: run_variant(lockstep.NAME, v, GRID, args) for v in lockstep.VARIANTS}
    late = {v.label: run_variant(NAME, v, GRID, args) for v in VARIANTS}
    rows = []
    for variant in VARIANTS:
        label = variant.label
        m = late[label].metrics(*CELL)
        against = None if label == "CrowdSurfer" else late["CrowdSurfer"]
        rows.append({
            "planner": label, **success_figures(m),
            "lock-step own success": Figure.of(ideal[label].metrics(*CELL)["success_rate"]),
            **compare(late[label], ideal[label], CELL, "vs lock-step", vary=("latency",)),
            **compare(against, late[label], CELL, "CrowdSurfer vs this"),
            "compute ms": Figure.of(m["compute_median_ms"], digits=1),
            "time s": Figure.of(m["avg_time"], digits=1),
            **failure_figures(m),
        })  # fmt: skip
    write_pairs(NAME, "Table 3 under measured latency", GRID.pair_groups(late), GRID.env_note())
    notes = (
        f"{GRID.env_note()} {GRID.seeds} seeds of the 20-goal protocol (Cumberland, 35 "
        f"pedestrians, global plan), latency {LATENCY}: each command takes effect the planner "
        "call's own wall-clock time on this machine × 3 after the observation it was decided "
        "from (docs/evaluator.md). compute: the median call's wall-clock time. "
        f"{SUCCESS_NOTES} {VERDICT_NOTES} Δ vs lock-step: own / paper success under the "
        "latency minus the same planner's lock-step Table 3 runs, paired on the same seeds. "
        "Failures per run of 20 trials (ped. coll.: robot-caused only), mean over seeds ± 95 % "
        "t-interval."
    )
    return write_table(NAME, "Table 3 under measured latency (× 3)", rows, notes)


if __name__ == "__main__":
    print(main())
