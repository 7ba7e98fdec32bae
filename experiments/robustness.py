"""The robustness table: every benchmark planner when the robot perceives and computes as a robot.

Each condition changes one thing against the benchmark's idealised default (ground-truth tracks
of everyone within 15 m, lock-step computation): the tracks (``perception.mode`` visible,
noisy, or from_scan, built from the scan alone; docs/perception.md) or the compute latency
(``measured:3``, each planner call's own wall-clock time × 3, a robot computer's slowness
against this machine; ``fixed:0.3``, the same 0.3 s for every planner; docs/evaluator.md
"Perception and compute latency"). A ``measured`` run records its latencies, so its stored
trials replay bit for bit (``crowdnav-eval --replay-latency``) though a fresh run differs with
the machine's load: run it one process per core. Lobby at 55 pedestrians, global plan, seeds
100-102 of 20 goals: the runs of the difficulty table's default level (``pedsim``), which are the
ground-truth lock-step condition here and are read from its store
(experiments/results/difficulty/lobby_55/, run there if missing), so every condition pairs with
them on the same crowds. Per condition and planner: both success rates, failures, time to goal,
and the paired difference in own success against the ground-truth lock-step runs; per condition,
how many planner pairs a paired comparison separates. Run from the repository root:

    python experiments/robustness.py [--workers 2] [--conditions visible,noisy] [--planners ...]

``--conditions`` / ``--planners`` run a part (e.g. two processes side by side); with every
condition and planner the tables are written to
experiments/results/robustness{,_summary,_pairs}.{md,csv}, otherwise only the runs are made.
Cost on this 2-core machine, one worker, all seven planners on three seeds: ``visible`` and
``noisy`` 72 minutes together; ``measured_3`` 13 minutes and CrowdSurfer's ``from_scan`` plus
all of ``latency_0.3`` another 13 (a late planner is called only once its command has taken
effect, so less often).
"""

import sys

from common import (
    GLOBAL,
    SUCCESS_NOTES,
    VERDICT_NOTES,
    Figure,
    Grid,
    Variant,
    compare,
    failure_figures,
    parse_args,
    run_variant,
    subset_option,
    success_figures,
    write_pairs,
    write_table,
)

NAME = "robustness"
GRID = Grid(worlds=["lobby"], peds=[55], modes=[GLOBAL], seeds=3, first_seed=100)
CELL = ("lobby", 55, "global")
BASELINE = "ground truth"
# condition -> (simulator overrides, latency)
CONDITIONS = {
    BASELINE: ({}, "none"),
    "visible": ({"perception": {"mode": "visible"}}, "none"),
    "noisy": ({"perception": {"mode": "noisy"}}, "none"),
    "from scan": ({"perception": {"mode": "from_scan"}}, "none"),
    "measured × 3": ({}, "measured:3"),
    "latency 0.3 s": ({}, "fixed:0.3"),
}
KEYS = {"ground truth": "ground_truth", "visible": "visible", "noisy": "noisy",
        "from scan": "from_scan",
        "measured × 3": "measured_3", "latency 0.3 s": "latency_0.3"}  # fmt: skip
VARY = ("sim_overrides", "latency")  # what a condition changes against the ground-truth runs
PLANNERS = {
    "blind": "blind", "pure pursuit": "pure_pursuit", "DWA": "dwa",
    "social force": "social_force", "PRIEST": "priest", "DRL-VO": "drl_vo",
    "CrowdSurfer": "crowdsurfer",
}  # fmt: skip


def variant(label: str, condition: str) -> tuple[str, Variant]:
    """The store and the variant of one planner under one condition; the baseline is the
    difficulty table's ``pedsim`` variant, in the difficulty store."""
    if condition == BASELINE:
        sim = {"crowd": {"robot_reaction": "pedsim"}}
        return "difficulty/lobby_55", Variant(f"{label} pedsim", PLANNERS[label], sim=sim)
    sim, latency = CONDITIONS[condition]
    return NAME, Variant(f"{label} {condition}", PLANNERS[label], sim=sim, latency=latency)


# The variants of this script's own store (the ground-truth runs are the difficulty table's).
VARIANTS = [variant(label, c)[1] for c in CONDITIONS if c != BASELINE for label in PLANNERS]


def main(argv=None) -> str:
    argv = list(sys.argv[1:] if argv is None else argv)
    conditions, argv = subset_option(argv, "--conditions", tuple(KEYS.values()))
    planners, argv = subset_option(argv, "--planners", tuple(PLANNERS.values()))
    args = parse_args(__doc__.splitlines()[0], argv)
    results = {}
    for condition, key in KEYS.items():
        for label, name in PLANNERS.items():
            if key in conditions and name in planners:
                store, v = variant(label, condition)
                results[(condition, label)] = run_variant(store, v, GRID, args)
    if len(results) < len(KEYS) * len(PLANNERS):
        return "part run; rerun without --conditions / --planners to write the tables"
    return tables(results)


def tables(results: dict) -> str:
    """The three tables from every (condition, planner)'s `Results`; returns the summary, the
    full table and the pair counts."""
    rows, summary, groups = [], [], []
    for condition in CONDITIONS:
        by_planner = {label: results[(condition, label)] for label in PLANNERS}
        line = {"condition": condition}
        for label, got in by_planner.items():
            m = got.metrics(*CELL)
            base = None if condition == BASELINE else results[(BASELINE, label)]
            rows.append({
                "condition": condition, "planner": label, **success_figures(m),
                **failure_figures(m), "time s": Figure.of(m["avg_time"], digits=1),
                "compute ms": Figure.of(m["compute_median_ms"], digits=1),
                **compare(got if base else None, base or got, CELL, "vs ground truth", VARY),
            })  # fmt: skip
            line[label] = Figure.of(m["success_rate"])
        groups.append(({"condition": condition}, by_planner, CELL))
        summary.append(line)
    note = GRID.env_note()
    counts = write_pairs(NAME, "Robustness", groups, note)
    for line, count in zip(summary, counts, strict=False):
        line["pairs separated"] = count.split(";")[0]
    seeds = f"seeds {GRID.first_seed}-{GRID.first_seed + GRID.seeds - 1}"
    notes = (
        f"{note} {CELL[0].title()} at {CELL[1]} pedestrians, global plan, {seeds} of "
        f"{GRID.goals} goals; the "
        "ground-truth condition is the difficulty table's pedsim runs. visible: only the people "
        "the lidar sees (3 beams on their disc); noisy: visible's, 10 % missed per frame, 0.1 m "
        "position noise, velocities fitted over 5 frames, 1 % identity switches per frame; from "
        "scan: tracks clustered from the scan off the prior map, no ground truth "
        "(docs/perception.md). Latency: each command takes effect S seconds after the "
        "observation it was decided from, the previous one holding, and the planner is called "
        "again once it has (docs/evaluator.md); measured × 3: S is the call's own wall-clock "
        "time on this machine × 3, recorded per call; latency 0.3 s: S = 0.3 s for every "
        "planner; compute: the median planner call's wall-clock time. "
        f"{SUCCESS_NOTES} {VERDICT_NOTES} Δ vs ground truth: this condition's own success "
        "minus the ground-truth runs' of the same planner, paired on the same seeds."
    )
    head = write_table(f"{NAME}_summary", "Robustness: own success by condition", summary,
                       f"{notes} Pairs: of the 21 planner pairs, those a paired comparison on "
                       f"own success separates ({NAME}_pairs.md).")  # fmt: skip
    table = write_table(NAME, "Robustness: every condition and planner", rows, notes)
    return head + "\n" + table + "\n" + "\n".join(counts)


if __name__ == "__main__":
    print(main())
