"""Every registered planner: same seed, same trials bit for bit, whichever executor runs them."""

import json

import pytest

from crowdnav_bench.eval import ResultsStore, deterministic_view, expand_sweep, run_sweep
from crowdnav_bench.eval.executors import ray_available
from crowdnav_bench.planning import available_planners

# Planners that tests register for themselves are not part of the benchmark.
PLANNERS = tuple(p for p in available_planners() if not p.startswith("test_"))


def run(world, out, **kw):
    specs = expand_sweep(PLANNERS, [world], [4], (0, 1), goals=2, time_limit=20.0)
    meta = {"options": {}, "versions": {}, "runs": [s.to_dict() for s in specs]}
    store = ResultsStore(out)
    result = run_sweep(specs, store, meta, progress=False, **kw)
    assert result.errors == []
    # Per-trial records without the wall-clock compute times, in a fixed order.
    records = [json.loads(line) for line in store.trials_path.read_text().splitlines()]
    trials = sorted(
        (
            {k: v for k, v in r.items() if k != "compute_us"}
            for r in records
            if r["type"] == "trial"
        ),
        key=lambda r: (r["run_id"], r["trial"]),
    )
    return deterministic_view(result.summary), trials


@pytest.fixture(scope="module")
def reference(crowd_world, tmp_path_factory):
    return run(crowd_world, tmp_path_factory.mktemp("ref") / "out")


def test_every_benchmark_planner_is_in_the_sweep():
    assert {"crowdsurfer", "drl_vo", "priest", "dwa", "pure_pursuit", "social_force"} <= set(
        PLANNERS
    )


def test_two_workers_give_the_same_trials_as_one(crowd_world, reference, tmp_path):
    summary, trials = reference
    assert len(summary["runs"]) == 2 * len(PLANNERS) and len(trials) == 4 * len(PLANNERS)
    assert run(crowd_world, tmp_path / "w2", workers=2) == reference


@pytest.mark.parametrize("planner", PLANNERS)
def test_another_seed_gives_another_crowd(reference, planner):
    _, trials = reference
    by_seed = [
        [
            r
            for r in trials
            if r["run_id"].startswith(f"{planner}/") and r["run_id"].endswith(f"/s{s}")
        ]
        for s in (0, 1)
    ]
    assert len(by_seed[0]) == len(by_seed[1]) == 2
    assert by_seed[0] != by_seed[1]


@pytest.mark.skipif(
    not ray_available(), reason="ray is not installed (pip install crowdnav-bench[ray])"
)
def test_ray_gives_the_same_trials(crowd_world, reference, tmp_path):
    assert run(crowd_world, tmp_path / "ray", executor="ray", workers=2) == reference
