"""The paper's compute-time figure: per-step planning time of DRL-VO, PRIEST and CrowdSurfer.

Each planner drives 5 goals of Lobby with 55 pedestrians (seed 0) in the evaluator, one run
after another in this process, so each `act` runs on one CPU thread with no other run beside
it; the evaluator records every call's wall time. Timing depends on the machine and on what
else runs on it: run on an idle machine. Run from the repository root:

    python experiments/compute_time.py [--fresh]

Writes experiments/results/compute_time.{md,csv,png}.
"""

import json

import numpy as np
from common import GLOBAL, RESULTS, Figure, Grid, Variant, parse_args, run_variant, write_table

NAME = "compute_time"
GRID = Grid(worlds=["lobby"], peds=[55], modes=[GLOBAL], seeds=1, goals=5)
VARIANTS = [
    Variant("DRL-VO", "drl_vo"),
    Variant("PRIEST", "priest"),
    Variant("CrowdSurfer", "crowdsurfer"),
]


def step_times_ms(variant: Variant) -> np.ndarray:
    path = RESULTS / NAME / variant.slug / "trials.jsonl"
    records = [json.loads(line) for line in path.read_text().splitlines()]
    return np.concatenate([r["compute_us"] for r in records if r["type"] == "trial"]) / 1e3


def plot(times: dict[str, np.ndarray]) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6, 3.5))
    ax.violinplot(list(times.values()), showmedians=True)
    ax.set_xticks(range(1, len(times) + 1), list(times))
    ax.set_yscale("log")
    ax.set_ylabel("planning time per step (ms)")
    ax.set_title("Per-step planning time, one CPU thread (Lobby, 55 pedestrians)")
    ax.grid(axis="y", alpha=0.3)
    fig.tight_layout()
    fig.savefig(RESULTS / f"{NAME}.png", dpi=120)


def main(argv=None) -> str:
    args = parse_args(__doc__.splitlines()[0], argv)
    args.workers = 1  # one run at a time: nothing else competes for the core
    times = {}
    for variant in VARIANTS:
        run_variant(NAME, variant, GRID, args)
        times[variant.label] = step_times_ms(variant)
    plot(times)
    rows = [
        {"planner": label, "steps": len(t),
         "median ms": Figure(float(np.median(t))), "p95 ms": Figure(float(np.percentile(t, 95))),
         "p99 ms": Figure(float(np.percentile(t, 99))), "max ms": Figure(float(t.max()))}
        for label, t in times.items()
    ]  # fmt: skip
    notes = (
        f"{GRID.env_note()} "
        "Wall time of each `act` call as the evaluator records it (one thread, this machine; "
        "planners are built, weights loaded, before the first step). PRIEST runs its defaults "
        "(110 samples × 10 iterations), CrowdSurfer 50 samples and 2 PRIEST iterations. "
        "Picture: compute_time.png. The paper reports DRL-VO at 22 ms per step."
    )
    return write_table(NAME, "Per-step planning time", rows, notes)


if __name__ == "__main__":
    print(main())
