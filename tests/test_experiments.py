"""The committed experiment results are what the committed scripts give from the shipped weights.

One stored run each of PRIEST, CrowdSurfer and DRL-VO is rerun from scratch and must match its
stored record bit for bit, a stored measured-latency run is replayed from its recorded latencies
and must match too, and every committed table is rebuilt from the stored runs and must match the
committed file. A change of weights, planner or simulator code that moves results
therefore fails here until the experiments are rerun (`make experiments
EXPERIMENTS_FLAGS=--fresh`).
"""

import importlib
import json
import shutil
import sys
from dataclasses import replace
from pathlib import Path

import pytest

from crowdnav_bench.eval import RunSpec, iter_run
from crowdnav_bench.eval.latency import replay_of
from crowdnav_bench.eval.results import ResultsStore

EXPERIMENTS = Path(__file__).resolve().parents[1] / "experiments"
RESULTS = EXPERIMENTS / "results"
# Tables whose figures come from the deterministic protocol (compute_time is wall-clock).
DETERMINISTIC = (
    "difficulty",
    "table1_comparison",
    "table2_changed_map",
    "table3_ablation",
    "all_worlds",
    "imported_scenarios",
    "interaction_suite",
    "robustness",
    "table3_latency",
)
COMMITTED = [n for n in DETERMINISTIC if (RESULTS / f"{n}.md").exists()]


def script(name):
    sys.path.insert(0, str(EXPERIMENTS))
    try:
        return importlib.import_module(name)
    finally:
        sys.path.remove(str(EXPERIMENTS))


def test_some_results_are_committed():
    assert COMMITTED, "no experiment table is committed under experiments/results/"


# One cheap stored run per kind of planner: PRIEST (no weights), and the two with shipped weights,
# so that new weights without rerun experiments fail here.
RERUN = [
    ("table3_ablation", "priest_2_it"),
    ("table2_changed_map", "crowdsurfer"),
    ("table2_changed_map", "drl_vo"),
    ("difficulty/lobby_55", "pure_pursuit_pedsim"),
    ("interaction_suite", "pure_pursuit"),  # the suite's protocol of independent trials
]


@pytest.mark.parametrize(("table", "variant"), RERUN)
def test_one_stored_run_reruns_bit_for_bit(table, variant):
    """The first seed of a stored variant, rerun from its spec (under a minute each)."""
    summary = json.loads((RESULTS / table / variant / "summary.json").read_text())
    stored = min(summary["runs"], key=lambda r: r["spec"]["seed"])
    run = list(iter_run(RunSpec.from_dict(stored["spec"])))[-1]
    assert run["run_id"] == stored["run_id"]
    # Every stored figure reproduced exactly, none missing; figures added since may be new.
    assert {k: run["metrics"].get(k, "missing") for k in stored["metrics"]} == stored["metrics"]


# A measured-latency run took its latencies from the clock, so it cannot rerun from its spec;
# it must replay from the latencies its trial records hold (PRIEST at 2 iterations: 1-4 substeps
# a call, one to three minutes).
REPLAY = [("table3_latency", "priest_2_it")]


@pytest.mark.parametrize(("table", "variant"), REPLAY)
def test_one_stored_measured_run_replays_bit_for_bit(table, variant):
    store = ResultsStore(RESULTS / table / variant)
    summary = json.loads((store.out / "summary.json").read_text())
    stored = min(summary["runs"], key=lambda r: r["spec"]["seed"])
    spec = RunSpec.from_dict(stored["spec"])
    every = [RunSpec.from_dict(r) for r in store.read_sweep()["runs"]]
    trials = store.load(every).trials[spec.run_id]
    assert len({-(-us // 25000) for t in trials.values() for us in t["latency_us"]}) > 1
    events = list(iter_run(replace(spec, replay_latency=replay_of(trials))))
    for event in events[:-1]:
        replayed = json.loads(json.dumps(event))  # as stored (tuples become lists)
        recorded = dict(trials[event["trial"]])
        for record in (replayed, recorded):
            record.pop("compute_us")  # the clock's own; every other field must match
        assert replayed == recorded, f"trial {event['trial']}"
    assert len(events) - 1 == len(trials)
    assert events[-1]["metrics"] == stored["metrics"]


@pytest.mark.parametrize("name", COMMITTED)
def test_committed_tables_are_rebuilt_from_the_stored_runs(name, tmp_path, monkeypatch):
    """With every run stored, the script runs nothing and rewrites its table identically."""
    common = script("common")
    copy = tmp_path / "results"
    shutil.copytree(RESULTS, copy)
    monkeypatch.setattr(common, "RESULTS", copy)
    for table in [*copy.glob("*.md"), *copy.glob("*.csv")]:
        table.unlink()  # so that every table the script writes is seen below
    module = script(name)
    module.main(["--no-progress"])
    written = sorted(p.name for p in [*copy.glob("*.md"), *copy.glob("*.csv")])
    assert {f"{name}.md", f"{name}.csv"} <= set(written), written
    for table in written:
        committed = (RESULTS / table).read_text()
        assert (copy / table).read_text() == committed, f"{table} is stale"
    store = RESULTS / getattr(module, "STORE", name) / module.VARIANTS[0].slug
    stored = json.loads((store / "sweep.json").read_text())["runs"]
    assert [RunSpec.from_dict(r) for r in stored] == module.GRID.specs(module.VARIANTS[0])


def test_fresh_planners_reruns_only_the_named_planners(tmp_path, monkeypatch):
    common = script("common")
    monkeypatch.setattr(common, "RESULTS", tmp_path)
    grid = common.Grid(worlds=["square"], peds=[0], seeds=1, goals=1)
    variants = [common.Variant("Blind", "blind"), common.Variant("Pure pursuit", "pure_pursuit")]
    args = common.parse_args("test", ["--workers", "1", "--no-progress"])
    for v in variants:
        common.run_variant("tiny", v, grid, args)
        (tmp_path / "tiny" / v.slug / "marker").write_text("stored before")
    args = common.parse_args(
        "test", ["--workers", "1", "--no-progress", "--fresh-planners", " blind,"]
    )
    assert args.fresh_planners == {"blind"}
    for v in variants:
        results = common.run_variant("tiny", v, grid, args)
        assert len(results.summary["runs"]) == 1
    assert not (tmp_path / "tiny" / "blind" / "marker").exists()  # deleted and run again
    assert (tmp_path / "tiny" / "pure_pursuit" / "marker").exists()  # kept, resumed
