"""The experiment tables and the CLI's table, built from constructed runs with known outcomes.

Each planner variant gets constructed runs for exactly the specs its script's grid expands to
(same run ids, seeds and cells), with a success rate fixed per planner, so the paired verdicts
the tables print are known: far apart -> ahead / behind, equal -> level.
"""

import csv
import importlib
import io
import sys
import zlib
from pathlib import Path

import numpy as np
import pytest

from crowdnav_bench.eval import stats
from crowdnav_bench.eval.table import format_table

EXPERIMENTS = Path(__file__).resolve().parents[1] / "experiments"
# Own success rate of each planner in the constructed runs.
RATE = {"drl_vo": 0.3, "crowdsurfer": 0.9, "priest": 0.6, "blind": 0.05, "pure_pursuit": 0.6,
        "social_force": 0.55, "dwa": 0.6}  # fmt: skip


def script(name):
    sys.path.insert(0, str(EXPERIMENTS))
    try:
        return importlib.import_module(name)
    finally:
        sys.path.remove(str(EXPERIMENTS))


def constructed_run(spec):
    """A run record and its trials for one spec; outcomes drawn from the run id's own seed."""
    rate = RATE[spec.planner]
    if spec.planner == "priest":  # iterations change PRIEST's rate as in the paper's table
        rate = {2: 0.2, 10: 0.3, 12: 0.6}.get(spec.settings().get("iterations"), rate)
    rng = np.random.default_rng(zlib.crc32(spec.run_id.encode() + spec.planner_settings.encode()))
    own = rng.random(spec.goals) < rate
    paper = own & (rng.random(spec.goals) < 0.8)
    contacts = rng.integers(0, 3, spec.goals)
    trials = {
        i: {"type": "trial", "run_id": spec.run_id, "trial": i, "success": bool(own[i]),
            "paper_success": bool(paper[i]), "pedestrian_contacts": int(contacts[i]),
            "time": 20.0 + 10.0 * rate + rng.random()}  # the better, the slower here
        for i in range(spec.goals)
    }  # fmt: skip
    n = spec.goals
    metrics = {
        "trials": n, "successes": int(own.sum()), "success_rate": own.sum() / n,
        "paper_successes": int(paper.sum()), "paper_success_rate": paper.sum() / n,
        "pedestrian_caused_contacts": int(contacts.sum()),
        "pedestrian_contacts_per_trial": contacts.sum() / n,
        "avg_time": 20.0 + rng.random() if own.any() else None,
        "avg_path_length": 15.0 + rng.random(), "avg_speed": 0.7 + rng.random() / 10,
        "pedestrian_collisions": int(n - own.sum()), "static_collisions": 0, "timeouts": 0,
        "planner_errors": 0, "min_pedestrian_distance": -0.05,
        "personal_space_fraction": 0.4, "path_irregularity": 0.2,
    }  # fmt: skip
    metrics = {k: float(v) if isinstance(v, np.floating) else v for k, v in metrics.items()}
    run = {"run_id": spec.run_id, "spec": spec.to_dict(), "metrics": metrics,
           "timing": {"compute_median_ms": 5.0, "compute_p95_ms": 9.0}}  # fmt: skip
    return run, trials


def constructed_results(common):
    def run_variant(experiment, variant, grid, args):
        runs, trials = [], {}
        for spec in grid.specs(variant):
            run, trials[spec.run_id] = constructed_run(spec)
            runs.append(run)
        return common.Results({"runs": runs}, trials)

    return run_variant


def build(name, tmp_path, monkeypatch):
    """Run the script's table code on constructed runs; return {file name: text}."""
    common = script("common")
    monkeypatch.setattr(common, "RESULTS", tmp_path)
    module = script(name)
    monkeypatch.setattr(module, "run_variant", constructed_results(common))
    module.main(["--no-progress"])
    return {p.name: p.read_text() for p in sorted(tmp_path.iterdir())}


def rows(markdown):
    lines = [x for x in markdown.splitlines() if x.startswith("| ")]
    header = [c.strip() for c in lines[0].strip("|").split("|")]
    cells = [[c.strip() for c in x.strip("|").split("|")] for x in lines[2:]]
    return [dict(zip(header, row, strict=True)) for row in cells]


def test_grids_run_five_seeds():
    for name in ("table1_comparison", "table2_changed_map", "table3_ablation", "all_worlds"):
        assert script(name).GRID.seeds == 5, name


def test_table1_carries_both_rates_and_cs_against_drl_vo(tmp_path, monkeypatch):
    files = build("table1_comparison", tmp_path, monkeypatch)
    table = rows(files["table1_comparison.md"])
    assert len(table) == 2 * 3 * 2 * 2
    for row in table:
        for column in ("own success", "paper success", "ped-caused / trial"):
            assert "[" in row[column] or "±" in row[column], (column, row)
    headline = rows(files["table1_headline.md"])
    assert len(headline) == 12
    assert {r["own vs DRL-VO"] for r in headline} == {"ahead"}  # 0.9 against 0.3 over 100
    assert all(r["own Δ vs DRL-VO"].endswith("*") for r in headline)
    flat = list(csv.DictReader(io.StringIO(files["table1_headline.csv"])))
    for row in flat:
        lo, mid, hi = (float(row[f"own Δ vs DRL-VO{s}"]) for s in (" lo", "", " hi"))
        assert 0 < lo < mid < hi


def test_table2_and_table3_verdicts(tmp_path, monkeypatch):
    t2 = rows(build("table2_changed_map", tmp_path / "t2", monkeypatch)["table2_changed_map.md"])
    assert [r["own CrowdSurfer vs this"] for r in t2] == ["ahead", "–"]
    t3 = rows(build("table3_ablation", tmp_path / "t3", monkeypatch)["table3_ablation.md"])
    assert [r["planner"] for r in t3] == ["PRIEST 2 it", "PRIEST 10 it", "PRIEST 12 it",
                                          "CrowdSurfer"]  # fmt: skip
    assert [r["own CrowdSurfer vs this"] for r in t3] == ["ahead", "ahead", "ahead", "–"]
    assert t3[0]["paper's figure"] == "0.20"


def test_all_worlds_pairs_every_planner_with_priest(tmp_path, monkeypatch):
    files = build("all_worlds", tmp_path, monkeypatch)
    table = rows(files["all_worlds.md"])
    blind = [r for r in table if r["planner"] == "blind"]
    assert len(blind) == 12 and {r["own vs PRIEST"] for r in blind} == {"behind"}
    priest = [r for r in table if r["planner"] == "PRIEST"]
    assert {r["own vs PRIEST"] for r in priest} == {"–"}
    # Same constructed rate as PRIEST: never a significant difference at this size.
    assert {r["own vs PRIEST"] for r in table if r["planner"] == "DWA"} <= {"level"}
    success = rows(files["all_worlds_success.md"])
    assert [r["success"] for r in success[:2]] == ["own", "paper"]
    assert all(r["blind"].endswith("▼") for r in success if r["success"] == "own")
    assert all(not r["PRIEST"].endswith(("▲", "▼")) for r in success)


def test_every_pair_of_table3_is_compared_on_success_and_time(tmp_path, monkeypatch):
    files = build("table3_ablation", tmp_path, monkeypatch)
    pairs = rows(files["table3_ablation_pairs.md"])
    assert len(pairs) == 6  # 4 variants
    got = {(r["a"], r["b"]): r for r in pairs}
    # constructed rates 0.2 / 0.3 / 0.6 / 0.9 over 100 trials
    assert got[("PRIEST 2 it", "CrowdSurfer")]["own"] == "behind"
    assert got[("PRIEST 12 it", "CrowdSurfer")]["own"] == "behind"
    # the constructed times rise by 10 s per unit of rate: the better planner is slower
    assert got[("PRIEST 2 it", "CrowdSurfer")]["time"] == "faster"
    assert got[("PRIEST 2 it", "CrowdSurfer")]["time Δ s (a − b)"].startswith("-7.")
    separated = sum(r["own"] in ("ahead", "behind") for r in pairs)
    assert f"{separated} of 6 pairs separated on own success" in files["table3_ablation_pairs.md"]


def test_difficulty_counts_separated_pairs_per_level(tmp_path, monkeypatch):
    files = build("difficulty", tmp_path, monkeypatch)
    summary = rows(files["difficulty_summary.md"])
    assert [(r["level"], r["world"]) for r in summary[:2]] == [
        ("invisible", "lobby"), ("invisible", "cumberland")]  # fmt: skip
    assert len(summary) == 8 and len(rows(files["difficulty.md"])) == 8 * 7
    assert len(rows(files["difficulty_pairs.md"])) == 8 * 21
    # constructed rates: CrowdSurfer 0.9 the best, DRL-VO 0.3 the worst braking one, blind 0.05
    assert all(float(r["best − blind"]) > 0.7 for r in summary)
    assert all(0.4 < float(r["best − worst non-blind"]) < 0.8 for r in summary)
    assert all(r["pairs separated"].endswith("of 21 pairs separated on own success")
               for r in summary)  # fmt: skip
    assert "Env v0" in files["difficulty.md"]


def test_table3_latency_pairs_each_budget_with_its_lock_step_runs(tmp_path, monkeypatch):
    files = build("table3_latency", tmp_path, monkeypatch)
    table = rows(files["table3_latency.md"])
    assert [r["planner"] for r in table] == ["PRIEST 2 it", "PRIEST 10 it", "PRIEST 12 it",
                                             "CrowdSurfer"]  # fmt: skip
    # constructed rates do not depend on the latency: level against the lock-step runs
    assert {r["own vs lock-step"] for r in table} == {"level"}
    assert [r["own CrowdSurfer vs this"] for r in table] == ["ahead", "ahead", "ahead", "–"]
    assert len(rows(files["table3_latency_pairs.md"])) == 6
    assert "measured:3" in files["table3_latency.md"]


def test_robustness_pairs_every_condition_with_ground_truth(tmp_path, monkeypatch):
    files = build("robustness", tmp_path, monkeypatch)
    robustness = script("robustness")
    table = rows(files["robustness.md"])
    assert len(table) == len(robustness.CONDITIONS) * 7
    baseline = [r for r in table if r["condition"] == "ground truth"]
    assert {r["own vs ground truth"] for r in baseline} == {"–"}
    assert {r["own vs ground truth"] for r in table if r not in baseline} <= {"level"}
    summary = rows(files["robustness_summary.md"])
    assert [r["condition"] for r in summary] == list(robustness.CONDITIONS)
    assert all(r["pairs separated"].endswith("of 21 pairs separated on own success")
               for r in summary)  # fmt: skip


def test_tables_rebuild_bit_for_bit(tmp_path, monkeypatch):
    first = build("table3_ablation", tmp_path / "a", monkeypatch)
    assert build("table3_ablation", tmp_path / "b", monkeypatch) == first


def test_figure_prints_rates_and_differences():
    common = script("common")
    rate = stats.aggregate([constructed_run_for_cli(s, k)[0] for s, k in enumerate([9, 11])])
    figure = common.Figure.of(rate["metrics"]["success_rate"])
    assert str(figure) == f"0.50 [{figure.lo:.2f}, {figure.hi:.2f}]" and figure.lo < 0.4
    assert str(common.Figure.of(rate["metrics"]["avg_time"], digits=1)) == "21.0 ± 12.7"
    diff = common.Figure.difference({"difference": 0.25, "lo": 0.1, "hi": 0.4, "verdict": "ahead"})
    assert str(diff) == "+0.25 [+0.10, +0.40]*"
    assert str(common.Figure(None)) == "–"


def constructed_run_for_cli(seed, successes, planner="dwa"):
    n = 20
    run = {"run_id": f"{planner}/lobby/p35/global/s{seed}",
           "spec": {"planner": planner, "world": "lobby", "peds": 35, "seed": seed},
           "metrics": {"trials": n, "successes": successes, "success_rate": successes / n,
                       "avg_time": 20.0 + seed * 2},
           "timing": {"compute_median_ms": 1.5}}  # fmt: skip
    return run, None


def test_cli_table_has_both_rates_and_contacts():
    runs = []
    for seed, (k, paper, contacts) in enumerate([(10, 8, 4), (12, 9, 6)]):
        run, _ = constructed_run_for_cli(seed, k)
        run["metrics"].update(paper_successes=paper, paper_success_rate=paper / 20,
                              pedestrian_contacts_per_trial=contacts / 20)  # fmt: skip
        runs.append(run)
    group = {"planner": "dwa", "world": "lobby", "peds": 35, "mode": "global",
             **stats.aggregate(runs)}  # fmt: skip
    text = format_table({"groups": [group], "pending": ["x"]})
    header, _, row, pending = text.splitlines()
    assert "success %" in header and "paper success %" in header and "ped-caused /trial" in header
    own = group["metrics"]["success_rate"]
    assert f"55 [{own['lo'] * 100:.0f}-{own['hi'] * 100:.0f}]" in row
    assert "0.25±" in row and pending == "(1 run(s) not finished)"
    # A summary from before the two rates (no paper_success_rate): a dash, no crash.
    del group["metrics"]["paper_success_rate"]
    assert " - " in format_table({"groups": [group], "pending": []})


@pytest.mark.parametrize("name", ["table1_comparison", "all_worlds"])
def test_paired_cells_refuse_mismatched_seeds(name, tmp_path, monkeypatch):
    common = script("common")
    monkeypatch.setattr(common, "RESULTS", tmp_path)
    module = script(name)
    real = constructed_results(common)

    def one_seed_short(experiment, variant, grid, args):
        got = real(experiment, variant, grid, args)
        if variant.planner in ("crowdsurfer", "blind"):
            got.summary["runs"] = [r for r in got.summary["runs"] if r["spec"]["seed"] != 4]
        return got

    monkeypatch.setattr(module, "run_variant", one_seed_short)
    with pytest.raises(ValueError, match="seed sets differ"):
        module.main(["--no-progress"])
