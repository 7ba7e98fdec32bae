"""`crowdnav-eval` on bad input: one line naming the problem, exit status 2, nothing lost."""

import importlib.util
import json
import sys

import pytest
from cli_helpers import FAST, fails_with, run_without

from crowdnav_bench.eval.cli import main
from crowdnav_bench.planning import register_planner, unregister_planner

CLI = "crowdnav_bench.eval.cli"


def test_unknown_planner(capsys, crowd_world, tmp_path):
    fails_with(capsys, ["--planner", "nosuch", "--world", crowd_world, "--out", str(tmp_path)],
               "unknown planner 'nosuch'", "dwa", "pure_pursuit", "social_force")  # fmt: skip


def test_unknown_world(capsys, tmp_path):
    fails_with(
        capsys, ["--world", "atlantis", "--out", str(tmp_path)], "unknown world 'atlantis'", "lobby"
    )
    fails_with(capsys, ["--world", str(tmp_path / "none.yaml")], "does not exist")


@pytest.mark.parametrize("peds", ["-1", "100000", "abc", "3.5"])
def test_negative_or_absurd_peds(capsys, crowd_world, tmp_path, peds):
    argv = [*FAST, "--peds", peds, "--world", crowd_world, "--out", str(tmp_path)]
    fails_with(capsys, argv, "--peds")


def test_peds_in_a_world_without_pedestrian_groups(capsys, empty_world, tmp_path):
    argv = [*FAST, "--peds", "3", "--world", empty_world, "--out", str(tmp_path)]
    fails_with(capsys, argv, "no pedestrian groups")


def test_other_bad_numbers_and_options(capsys, crowd_world):
    fails_with(capsys, ["--world", crowd_world, "--goals", "9"], "--goals 9", "4 goals")
    fails_with(capsys, ["--world", crowd_world, *FAST, "--seeds", "0"], "--seeds")
    fails_with(capsys, ["--world", crowd_world, *FAST, "--workers", "0"], "--workers")
    fails_with(capsys, ["--world", crowd_world, "--planner-option", "lookahead"], "KEY=VALUE")
    fails_with(capsys, ["--world", crowd_world, *FAST, "--planner-option", "nope=1"],
               "rejects its settings", "nope")  # fmt: skip
    fails_with(capsys, ["--bogus"], "unrecognized arguments")
    fails_with(capsys, ["--record", "x.txt"], ".rrd")


def test_a_value_given_twice_is_refused(capsys, crowd_world, tmp_path):
    """Repeated or comma-separated options add up; the same value twice would run (and store)
    the same runs twice."""
    out = str(tmp_path / "out")
    fails_with(capsys, ["--world", crowd_world, "--world", crowd_world, "--out", out],
               "--world gives", "twice")  # fmt: skip
    fails_with(capsys, ["--world", crowd_world, "--peds", "3,3", "--out", out], "--peds gives 3")
    fails_with(capsys, ["--world", crowd_world, "--planner", "dwa,dwa", "--out", out],
               "--planner gives 'dwa' twice")  # fmt: skip
    assert not (tmp_path / "out").exists()


def test_unwritable_out(capsys, crowd_world, tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("not a folder")
    fails_with(
        capsys,
        ["--world", crowd_world, *FAST, "--out", str(blocker / "sub")],
        "cannot write",
        "--out",
    )
    assert blocker.read_text() == "not a folder"


def test_existing_results_need_resume_and_resume_needs_results(capsys, crowd_world, tmp_path):
    (tmp_path / "trials.jsonl").write_text("")
    fails_with(capsys, ["--world", crowd_world, *FAST, "--out", str(tmp_path)], "--resume")
    fails_with(capsys, ["--resume", "--out", str(tmp_path / "empty")], "no results")


def test_corrupt_results_file_under_resume(capsys, crowd_world, tmp_path):
    out = tmp_path / "run"
    assert (
        main(["--world", crowd_world, *FAST, "--planner", "pure_pursuit", "--out", str(out)]) == 0
    )
    capsys.readouterr()
    trials = out / "trials.jsonl"
    lines = trials.read_text().splitlines(keepends=True)
    broken = lines[0] + "{this is not json\n" + "".join(lines[1:])
    trials.write_text(broken)
    fails_with(capsys, ["--resume", "--out", str(out)], "corrupt results file", "line 2")
    assert trials.read_text() == broken  # nothing touched
    sweep = out / "sweep.json"
    trials.write_text("".join(lines))
    sweep.write_text(sweep.read_text()[:40])
    fails_with(capsys, ["--resume", "--out", str(out)], "corrupt results file", "sweep.json")


def test_resume_refuses_different_options(capsys, crowd_world, tmp_path):
    out = tmp_path / "run"
    assert (
        main(["--world", crowd_world, *FAST, "--planner", "pure_pursuit", "--out", str(out)]) == 0
    )
    capsys.readouterr()
    fails_with(capsys, ["--resume", "--out", str(out), "--peds", "5"], "--peds", "differs")
    # A finished sweep resumes to the same table without running anything.
    before = (out / "trials.jsonl").read_bytes()
    assert main(["--resume", "--out", str(out), "--no-progress"]) == 0
    assert "pure_pursuit" in capsys.readouterr().out
    assert (out / "trials.jsonl").read_bytes() == before


def test_table_and_files(capsys, crowd_world, tmp_path):
    out = tmp_path / "run"
    argv = ["--world", crowd_world, *FAST, "--planner", "dwa,social_force", "--out", str(out)]
    assert main(argv) == 0
    printed = capsys.readouterr().out
    assert "success %" in printed and "dwa" in printed and "social_force" in printed
    summary = json.loads((out / "summary.json").read_text())
    assert summary["complete"] and len(summary["runs"]) == 2
    assert summary["versions"]["python"] == ".".join(map(str, sys.version_info[:3]))
    assert summary["runs"][0]["config"]["sim"]["robot"]["radius"] == 0.2
    csv_lines = (out / "summary.csv").read_text().splitlines()
    assert csv_lines[0].startswith("kind,planner,world,peds,mode,seed")
    assert len(csv_lines) == 1 + 2 + 2 * 2  # two runs, a mean and a ci95 row per group
    records = [json.loads(x) for x in (out / "trials.jsonl").read_text().splitlines()]
    assert [r["type"] for r in records].count("trial") == 4


def test_planner_options_can_name_their_planner(capsys, crowd_world, tmp_path):
    out = tmp_path / "two"
    argv = [
        "--world",
        crowd_world,
        *FAST,
        "--planner",
        "priest,dwa",
        "--out",
        str(out),
        "--planner-option",
        "priest.iterations=2",
        "--planner-option",
        "priest.num_samples=20",
    ]
    assert main(argv) == 0
    runs = {r["spec"]["planner"]: r for r in json.loads((out / "summary.json").read_text())["runs"]}
    assert json.loads(runs["priest"]["spec"]["planner_settings"]) == {
        "iterations": 2, "num_samples": 20}  # fmt: skip
    assert runs["dwa"]["spec"]["planner_settings"] == "{}"
    capsys.readouterr()
    fails_with(capsys, ["--world", crowd_world, *FAST, "--planner", "dwa",
                        "--planner-option", "priest.iterations=2"],
               "priest.iterations", "not one of the --planner planners (dwa)")  # fmt: skip


def test_env_version_is_recorded_and_decides_the_crowd(capsys, crowd_world, tmp_path):
    runs = {}
    for version in (0, 1):
        out = tmp_path / f"v{version}"
        argv = ["--world", crowd_world, *FAST, "--planner", "blind", "--out", str(out)]
        assert main([*argv, "--env-version", str(version)]) == 0
        runs[version] = json.loads((out / "summary.json").read_text())["runs"][0]
    assert runs[0]["spec"]["env_version"] == 0 and runs[1]["spec"]["env_version"] == 1
    assert runs[0]["config"]["sim"]["crowd"]["robot_reaction"] == "pedsim"
    assert runs[1]["config"]["env"] == {"version": 1, "id": None}  # a world file: no gym id
    assert runs[1]["config"]["sim"]["crowd"]["robot_reaction"] == "attentive"
    capsys.readouterr()
    fails_with(capsys, ["--world", crowd_world, *FAST, "--env-version", "9"],
               "--env-version", "unknown env version 9")  # fmt: skip


@pytest.mark.skipif(importlib.util.find_spec("rerun") is None, reason="needs rerun-sdk (viz)")
def test_record_writes_one_valid_recording_per_run(crowd_world, tmp_path):
    from rerun.chunk import RrdReader

    base = tmp_path / "rec" / "x.rrd"
    argv = ["--world", crowd_world, *FAST, "--planner", "dwa,pure_pursuit", "--out",
            str(tmp_path / "out"), "--record", str(base), "--workers", "2"]  # fmt: skip
    assert main(argv) == 0
    files = sorted(base.parent.glob("x.*.rrd"))
    assert [f.name.split(".")[1] for f in files] == ["dwa", "pure_pursuit"]
    for f in files:
        paths = {chunk.entity_path for chunk in RrdReader(f).stream()}
        assert any("pedestrians" in p for p in paths), paths


def one_line_refusal(done, *words):
    """A subprocess's one-line refusal: exit 2, one stderr line holding every word."""
    assert done.returncode == 2, (done.returncode, done.stderr)
    assert "Traceback" not in done.stderr, done.stderr
    err = done.stderr.strip()
    assert len(err.splitlines()) == 1, err
    for word in words:
        assert word in err, err
    return err


@pytest.mark.parametrize(
    ("planner", "missing", "package"),
    [
        ("drl_vo", "stable_baselines3", "stable-baselines3"),
        ("drl_vo", "torch", "torch"),
        ("crowdsurfer", "torch", "torch"),
    ],
)
def test_a_planner_whose_package_is_missing_is_refused_in_one_line(
    tmp_path, planner, missing, package
):
    out = tmp_path / "out"
    done = run_without(tmp_path, [missing], CLI, "--planner", planner, "--peds", "35",
                       "--goals", "1", "--out", str(out))  # fmt: skip
    err = one_line_refusal(done)
    assert err == (f"crowdnav-eval: error: planner {planner!r} is unavailable: "
                   f"needs {package}: pip install {package}")  # fmt: skip
    assert not out.exists()


def test_list_planners_says_which_are_unavailable_and_why(tmp_path):
    done = run_without(tmp_path, ["stable_baselines3"], CLI, "--list-planners")
    assert done.returncode == 0 and "Traceback" not in done.stderr, done.stderr
    lines = done.stdout.splitlines()
    assert "drl_vo  (unavailable: needs stable-baselines3: pip install stable-baselines3)" in lines
    for name in ("crowdsurfer", "priest", "dwa", "pure_pursuit", "social_force", "blind"):
        assert name in lines, lines  # available: the bare name
    done = run_without(tmp_path, ["torch"], CLI, "--list-planners")
    assert done.returncode == 0 and "Traceback" not in done.stderr, done.stderr
    lines = done.stdout.splitlines()
    for name in ("drl_vo", "crowdsurfer"):
        assert f"{name}  (unavailable: needs torch: pip install torch)" in lines, lines
    assert "dwa" in lines and "priest" in lines


def test_list_planners_with_everything_installed(capsys):
    assert main(["--list-planners"]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert {"blind", "crowdsurfer", "drl_vo", "dwa", "priest", "pure_pursuit",
            "social_force"} <= set(lines), lines  # fmt: skip
    assert not [line for line in lines if "unavailable" in line]


def test_record_without_rerun_is_refused_in_one_line(tmp_path, crowd_world):
    out = tmp_path / "out"
    done = run_without(tmp_path, ["rerun"], CLI, "--planner", "dwa", "--world", crowd_world,
                       *FAST, "--record", str(tmp_path / "x.rrd"), "--out", str(out))  # fmt: skip
    err = one_line_refusal(done)
    assert err == "crowdnav-eval: error: --record needs rerun-sdk: pip install 'rerun-sdk==0.41.*'"
    assert not out.exists() and not (tmp_path / "x.rrd").exists()


def test_play_without_rerun_is_refused_in_one_line(tmp_path):
    (tmp_path / "ok.rrd").write_bytes(b"RRF2" + bytes(60))
    done = run_without(tmp_path, ["rerun", "rerun_cli"], "crowdnav_bench.recorder.play",
                       str(tmp_path / "ok.rrd"))  # fmt: skip
    one_line_refusal(
        done, "crowdnav-play: error:", "needs rerun-sdk: pip install 'rerun-sdk==0.41.*'"
    )


def test_an_undeclared_missing_package_is_still_one_line(capsys, crowd_world, tmp_path):
    @register_planner("test_imports_missing")
    def make(**settings):
        import no_such_module_xyz  # noqa: F401

    try:
        fails_with(capsys, ["--planner", "test_imports_missing", "--world", crowd_world,
                            "--out", str(tmp_path / "out")],
                   "planner 'test_imports_missing' is unavailable",
                   "needs the Python module 'no_such_module_xyz'")  # fmt: skip
    finally:
        unregister_planner("test_imports_missing")


def test_resume_refuses_a_planner_that_became_unavailable(capsys, crowd_world, tmp_path):
    from crowdnav_bench.baselines.classical import make_pure_pursuit

    def make(**settings):
        return make_pure_pursuit(**settings)

    out = str(tmp_path / "out")
    argv = ["--planner", "test_resumed", "--world", crowd_world, *FAST, "--out", out]
    register_planner("test_resumed", make)
    try:
        assert main(argv) == 0
        capsys.readouterr()
        unregister_planner("test_resumed")
        register_planner("test_resumed", make, requires=("no_such_module_xyz",))
        fails_with(capsys, ["--resume", "--out", out], "planner 'test_resumed' is unavailable",
                   "needs the Python module 'no_such_module_xyz'")  # fmt: skip
    finally:
        unregister_planner("test_resumed")
