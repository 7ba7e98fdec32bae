"""How many pedestrians the observation tracks per step under each perception mode.

Pure pursuit drives the 20-goal protocol in Lobby at 55 pedestrians (global plan, seeds
100-102, the robustness and difficulty tables' crowds) once per mode (ground_truth, visible,
noisy, from_scan; docs/perception.md); every observation the planner is handed is counted: the
rows of its ``pedestrians_mask``. Pure pursuit reads only the path and the scan, so the runs of
a seed drive the same way and the counts compare the same situations. Deterministic (lock-step,
seeded), about a minute. Run from the repository root:

    python experiments/perception_tracks.py

Writes experiments/results/perception_tracks.{md,csv}.
"""

import numpy as np
from common import Figure, write_table

from crowdnav_bench.eval import RunSpec, iter_run
from crowdnav_bench.eval.spec import canonical_json
from crowdnav_bench.planning import make_planner

NAME = "perception_tracks"
MODES = ("ground_truth", "visible", "noisy", "from_scan")
SEEDS = (100, 101, 102)
PLANNER = "pure_pursuit"


class Counting:
    """A planner that counts the tracked pedestrians of every observation it is handed."""

    def __init__(self, planner):
        self.planner = planner
        self.name, self.control_period = planner.name, planner.control_period
        self.counts: list[float] = []

    def reset(self, env_info):
        return self.planner.reset(env_info)

    def act(self, obs):
        self.counts.append(float(obs["pedestrians_mask"].sum()))
        return self.planner.act(obs)

    @property
    def debug(self):
        return getattr(self.planner, "debug", None)


def tracked(mode: str, seed: int) -> tuple[list[float], float]:
    """Every step's tracked count of one run, and its own success rate."""
    sim = {} if mode == "ground_truth" else {"perception": {"mode": mode}}
    spec = RunSpec(planner=PLANNER, world="lobby", peds=55, seed=seed, goals=20,
                   sim_overrides=canonical_json(sim))  # fmt: skip
    planner = Counting(make_planner(PLANNER))
    run = list(iter_run(spec, planner=planner))[-1]
    return planner.counts, run["metrics"]["success_rate"]


def main() -> str:
    rows = []
    for mode in MODES:
        per_run = [tracked(mode, seed) for seed in SEEDS]
        means = [float(np.mean(counts)) for counts, _ in per_run]
        steps = sum(len(counts) for counts, _ in per_run)
        spread = float(np.std(means, ddof=1)) * 4.303 / np.sqrt(len(means))  # t(0.975, 2)
        rows.append({
            "mode": mode, "steps": steps,
            "tracked per step": Figure(float(np.mean(means)), spread),
            "per seed": ", ".join(f"{m:.2f}" for m in means),
            "own success": Figure(float(np.mean([s for _, s in per_run])), digits=2),
        })  # fmt: skip
    notes = (
        f"{PLANNER} drives Lobby's 20 goals at 55 pedestrians (env v0, global plan), seeds "
        f"{SEEDS[0]}-{SEEDS[-1]}, once per perception mode; every observation handed to the "
        "planner is counted (its pedestrians_mask rows, at most 32 within 15 m). Tracked per "
        "step: mean over the seeds of each run's mean, ± 95 % t-interval. Pure pursuit steers "
        "along the path and brakes on the scan alone, so its runs are the same in every mode "
        "(the same steps and outcomes): the counts are of the same situations."
    )
    return write_table(NAME, "Tracked pedestrians per step, by perception mode", rows, notes)


if __name__ == "__main__":
    print(main())
