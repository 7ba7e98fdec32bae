"""The platform fingerprint in results, `--resume` refusing a foreign one, and `--sim-option`."""

import json

from cli_helpers import FAST, fails_with

from crowdnav_bench.eval.cli import main
from crowdnav_bench.eval.platform import differences, fingerprint, fingerprint_id


def test_fingerprint_names_cpu_blas_and_kernels():
    fp = fingerprint()
    assert {"cpu", "isa", "blas", "versions", "numba_target", "torch_capability", "env"} <= set(fp)
    assert fp["versions"]["numpy"] and fp["versions"]["numba"]
    assert fp["blas"] and fp["blas"][0]["internal_api"]  # numpy's BLAS and the core it picked
    assert fingerprint_id(fp) == fingerprint_id(json.loads(json.dumps(fp)))
    assert differences(fp, {**fp, "cpu": "other"}) == [f"cpu: {fp['cpu']!r} -> 'other'"]


def sweep_with_a_pending_run(crowd_world, out):
    """A two-seed sweep with its second run cut off, as after a kill."""
    argv = ["--world", crowd_world, *FAST, "--planner", "blind", "--seeds", "2", "--out", str(out)]
    assert main(argv) == 0
    lines = (out / "trials.jsonl").read_text().splitlines()
    first_run = next(i for i, x in enumerate(lines) if json.loads(x)["type"] == "run")
    (out / "trials.jsonl").write_text("\n".join(lines[: first_run + 1]) + "\n")


def test_summary_records_the_fingerprint(capsys, crowd_world, tmp_path):
    out = tmp_path / "run"
    sweep_with_a_pending_run(crowd_world, out)
    assert main(["--resume", "--out", str(out), "--no-progress"]) == 0  # same platform
    summary = json.loads((out / "summary.json").read_text())
    assert summary["fingerprint"] == json.loads((out / "sweep.json").read_text())["fingerprint"]
    assert summary["fingerprint"]["cpu"] == fingerprint()["cpu"]
    ids = {run["platform"] for run in summary["runs"]}
    assert ids == set(summary["platforms"]) and len(ids) == 1


def test_resume_refuses_a_foreign_platform_unless_asked(capsys, crowd_world, tmp_path):
    out = tmp_path / "run"
    sweep_with_a_pending_run(crowd_world, out)
    sweep = json.loads((out / "sweep.json").read_text())
    sweep["fingerprint"]["cpu"] = "Some Other CPU"
    sweep["fingerprint"]["blas"][0]["architecture"] = "Sandybridge"
    (out / "sweep.json").write_text(json.dumps(sweep))
    capsys.readouterr()
    before = (out / "trials.jsonl").read_bytes()
    err = fails_with(capsys, ["--resume", "--out", str(out)], "another platform", "cpu",
                     "Sandybridge", "--mix-platforms")  # fmt: skip
    assert "Some Other CPU" in err
    assert (out / "trials.jsonl").read_bytes() == before  # nothing ran, nothing lost
    assert main(["--resume", "--out", str(out), "--mix-platforms", "--no-progress"]) == 0
    summary = json.loads((out / "summary.json").read_text())
    assert summary["complete"] and summary["fingerprint"]["cpu"] == "Some Other CPU"


def test_a_finished_sweep_rereads_on_any_platform(capsys, crowd_world, tmp_path):
    out = tmp_path / "run"
    assert main(["--world", crowd_world, *FAST, "--planner", "blind", "--out", str(out)]) == 0
    sweep = json.loads((out / "sweep.json").read_text())
    del sweep["fingerprint"]  # as in a sweep written before fingerprints existed
    (out / "sweep.json").write_text(json.dumps(sweep))
    assert main(["--resume", "--out", str(out), "--no-progress"]) == 0  # nothing left to run


def test_unknown_sim_option_exits_2_naming_the_field(capsys, crowd_world):
    fails_with(capsys, ["--world", crowd_world, "--sim-option", "crowd.bogus=1"],
               "crowd.bogus", "no setting 'bogus'")  # fmt: skip
    fails_with(capsys, ["--world", crowd_world, "--sim-option", "crowd.robot_reaction=shy"],
               "robot_reaction", "attentive", "pedsim")  # fmt: skip
    fails_with(capsys, ["--world", crowd_world, "--sim-option", "crowd.radius=big"],
               "crowd.radius", "float")  # fmt: skip
    fails_with(capsys, ["--world", crowd_world, "--sim-option", "radius"], "KEY=VALUE")


def test_sim_options_are_recorded(capsys, crowd_world, tmp_path):
    out = tmp_path / "run"
    sim = ["--sim-option", "crowd.robot_reaction=pedsim", "--sim-option", "crowd.radius=0.25"]
    argv = ["--world", crowd_world, *FAST, "--planner", "blind", "--out", str(out), *sim]
    assert main(argv) == 0
    summary = json.loads((out / "summary.json").read_text())
    run = summary["runs"][0]
    assert json.loads(run["spec"]["sim_overrides"]) == {
        "crowd": {"radius": 0.25, "robot_reaction": "pedsim"}
    }
    assert run["config"]["sim"]["crowd"]["robot_reaction"] == "pedsim"
    assert run["config"]["sim"]["crowd"]["radius"] == 0.25
    assert summary["options"]["sim_option"] == {
        "crowd.robot_reaction": "pedsim",
        "crowd.radius": 0.25,
    }
