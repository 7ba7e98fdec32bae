"""Sweeps: same summary whichever executor or worker count, and after kill + resume."""

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from crowdnav_bench.eval import ResultsStore, deterministic_view, expand_sweep, run_sweep
from crowdnav_bench.eval.cli import main
from crowdnav_bench.eval.executors import ray_available

ROOT = Path(__file__).resolve().parents[2]  # the repository root: subprocesses start there


def sweep(world, seeds=(0, 1), planners=("pure_pursuit", "dwa")):
    return expand_sweep(planners, [world], [4], seeds, goals=3, time_limit=30.0)


def sweep_meta(specs, versions=None):
    return {"options": {}, "versions": versions or {}, "runs": [s.to_dict() for s in specs]}


def run(specs, out, **kw):
    result = run_sweep(specs, ResultsStore(out), sweep_meta(specs), progress=False, **kw)
    assert result.errors == []
    return deterministic_view(result.summary)


@pytest.fixture(scope="module")
def reference(crowd_world, tmp_path_factory):
    return run(sweep(crowd_world), tmp_path_factory.mktemp("ref") / "out")


def test_two_workers_give_the_same_summary_as_one(crowd_world, reference, tmp_path):
    assert len(reference["runs"]) == 4 and not reference["pending"]
    assert run(sweep(crowd_world), tmp_path / "w2", workers=2) == reference
    # The summary is not a constant: another seed gives other figures.
    other = run(sweep(crowd_world, seeds=(5,), planners=("dwa",)), tmp_path / "other")
    assert other["runs"][0]["metrics"] != reference["runs"][2]["metrics"]


@pytest.mark.skipif(
    not ray_available(), reason="ray is not installed (pip install crowdnav-bench[ray])"
)
def test_ray_on_this_machine_gives_the_same_summary(crowd_world, reference, tmp_path):
    assert run(sweep(crowd_world), tmp_path / "ray", executor="ray", workers=2) == reference


def test_kill_half_way_then_resume_gives_the_same_summary(crowd_world, tmp_path):
    out = tmp_path / "killed"
    argv = ["--planner", "pure_pursuit,dwa", "--world", crowd_world, "--peds", "4", "--goals", "3",
            "--seeds", "2", "--time-limit", "30", "--no-progress", "--out", str(out)]  # fmt: skip
    # From the repository root, as a user of the checkout starts it.
    proc = subprocess.Popen([sys.executable, "-m", "crowdnav_bench.eval.cli", *argv], cwd=ROOT,
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)  # fmt: skip
    trials = out / "trials.jsonl"
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and proc.poll() is None:
        if trials.exists() and trials.read_bytes().count(b"\n") >= 4:
            break
        time.sleep(0.01)
    assert proc.poll() is None, "the sweep ended before it could be killed"
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait()
    lines = trials.read_bytes().count(b"\n")
    assert 4 <= lines < 4 * 3 + 4  # cut half-way: some trials and runs missing
    assert main(["--resume", "--out", str(out), "--no-progress"]) == 0
    resumed = json.loads((out / "summary.json").read_text())
    assert main([*argv[:-1], str(tmp_path / "whole")]) == 0
    whole = json.loads((tmp_path / "whole" / "summary.json").read_text())
    assert deterministic_view(resumed) == deterministic_view(whole)
    records = [json.loads(x) for x in trials.read_text().splitlines()]
    keys = [(r["run_id"], r.get("trial")) for r in records]
    assert len(keys) == len(set(keys)) == 4 * 3 + 4  # every trial and run exactly once


def test_a_record_cut_off_mid_write_is_dropped_and_rerun(crowd_world, reference, tmp_path, capsys):
    out = tmp_path / "cut"
    specs = sweep(crowd_world)
    run(specs, out)
    trials = out / "trials.jsonl"
    data = trials.read_bytes()
    cut = data[: data.index(b"\n", len(data) // 2) - 25]  # mid-line, as a kill would leave it
    trials.write_bytes(cut)
    meta = json.loads((out / "sweep.json").read_text())
    result = run_sweep(specs, ResultsStore(out), meta, resume=True, progress=False)
    assert result.notes and "cut off" in result.notes[0]
    assert deterministic_view(result.summary) == reference


def test_a_resumed_sweep_keeps_its_start_versions_and_csv_columns(crowd_world, tmp_path):
    """Resuming rewrites the summary from trials.jsonl: it must still name the versions the
    sweep started with and lay out summary.csv as the uninterrupted sweep did."""
    specs = sweep(crowd_world, seeds=(0,), planners=("pure_pursuit",))
    out = tmp_path / "resumed"
    run_sweep(specs, ResultsStore(out), sweep_meta(specs, {"git_commit": "first"}), progress=False)
    fresh_header = (out / "summary.csv").read_text().splitlines()[0]
    later = sweep_meta(specs, {"git_commit": "later"})
    result = run_sweep(specs, ResultsStore(out), later, resume=True, progress=False)
    assert result.summary["versions"] == {"git_commit": "first"}
    assert json.loads((out / "summary.json").read_text())["versions"] == {"git_commit": "first"}
    assert (out / "summary.csv").read_text().splitlines()[0] == fresh_header


def _unfinished(out: Path, edit) -> None:
    """Drop the run records (so the runs resume from their trials) and edit each trial record."""
    lines = [json.loads(x) for x in (out / "trials.jsonl").read_text().splitlines()]
    kept = [edit(r) for r in lines if r["type"] == "trial"]
    (out / "trials.jsonl").write_text("".join(json.dumps(r) + "\n" for r in kept))


def test_resume_accepts_older_trial_records_and_refuses_changed_figures(
    crowd_world, reference, tmp_path
):
    specs = sweep(crowd_world)
    older = tmp_path / "older"
    run(specs, older)
    # a record written before a figure existed: the rerun's extra figure is no difference
    _unfinished(older, lambda r: {k: v for k, v in r.items() if k != "stalled_time"})
    meta = json.loads((older / "sweep.json").read_text())
    result = run_sweep(specs, ResultsStore(older), meta, resume=True, progress=False)
    assert result.errors == [] and deterministic_view(result.summary) == reference
    changed = tmp_path / "changed"
    run(specs, changed)
    _unfinished(changed, lambda r: {**r, "path_length": r["path_length"] + 1.0})
    meta = json.loads((changed / "sweep.json").read_text())
    result = run_sweep(specs, ResultsStore(changed), meta, resume=True, progress=False)
    assert result.errors and "differs from the stored record" in result.errors[0]
