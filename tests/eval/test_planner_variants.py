"""`crowdnav-eval --planner NAME,NAME@TAG`: variants of one planner as runs of their own."""

import json

import pytest
from cli_helpers import FAST, fails_with

from crowdnav_bench.eval.cli import main
from crowdnav_bench.planning import PlannerRegistryError, register_planner


def _records(out):
    return [json.loads(x) for x in (out / "trials.jsonl").read_text().splitlines()]


def _trials(out, planner):
    """The sweep's trial records of one planner, without the wall-clock figures."""
    return [
        {k: v for k, v in r.items() if k not in ("compute_us", "run_id")}
        for r in _records(out)
        if r["type"] == "trial" and r["run_id"].split("/")[0] == planner
    ]


def test_a_variant_is_a_run_of_its_own_with_its_own_settings(capsys, crowd_world, tmp_path):
    out = tmp_path / "variants"
    argv = ["--world", crowd_world, *FAST, "--planner", "pure_pursuit,pure_pursuit@slow",
            "--planner-option", "pure_pursuit@slow.cruise_speed=0.5",
            "--planner-option", "pure_pursuit.safety_margin=0.2",  # the plain one's alone
            "--planner-option", "stop_distance=0.3",  # every planner's, variants too
            "--out", str(out)]  # fmt: skip
    assert main(argv) == 0
    table = capsys.readouterr().out
    assert "pure_pursuit@slow" in table
    summary = json.loads((out / "summary.json").read_text())
    runs = {r["spec"]["planner"]: r for r in summary["runs"]}
    assert set(runs) == {"pure_pursuit", "pure_pursuit@slow"}
    plain, slow = runs["pure_pursuit"], runs["pure_pursuit@slow"]
    assert plain["run_id"].startswith("pure_pursuit/") and slow["run_id"].startswith(
        "pure_pursuit@slow/"
    )
    assert json.loads(plain["spec"]["planner_settings"]) == {"safety_margin": 0.2,
                                                             "stop_distance": 0.3}  # fmt: skip
    assert json.loads(slow["spec"]["planner_settings"]) == {"cruise_speed": 0.5,
                                                            "stop_distance": 0.3}  # fmt: skip
    # Each records the planner it made (the base name) and that planner's full settings.
    assert plain["config"]["planner"]["name"] == slow["config"]["planner"]["name"] == "pure_pursuit"
    assert slow["config"]["planner"]["variant"] == "slow"
    assert "variant" not in plain["config"]["planner"]  # a plain name's record is as before
    settings = {p: r["config"]["planner"]["settings"] for p, r in runs.items()}
    assert settings["pure_pursuit"]["cruise_speed"] == 1.0
    assert settings["pure_pursuit@slow"]["cruise_speed"] == 0.5
    assert settings["pure_pursuit"]["safety_margin"] == 0.2
    assert settings["pure_pursuit@slow"]["safety_margin"] == 0.15  # the default
    # The option matters: the variant drives slower, on another course.
    assert slow["metrics"]["avg_speed"] < plain["metrics"]["avg_speed"]
    assert _trials(out, "pure_pursuit") != _trials(out, "pure_pursuit@slow")
    # One table row (group) each.
    assert [g["planner"] for g in summary["groups"]] == ["pure_pursuit", "pure_pursuit@slow"]
    csv_planners = [line.split(",")[1] for line in (out / "summary.csv").read_text().splitlines()]
    assert "pure_pursuit@slow" in csv_planners

    # The plain run is the one a sweep of the plain planner alone makes, trial for trial.
    alone = tmp_path / "alone"
    argv = ["--world", crowd_world, *FAST, "--planner", "pure_pursuit",
            "--planner-option", "pure_pursuit.safety_margin=0.2",
            "--planner-option", "stop_distance=0.3", "--out", str(alone)]  # fmt: skip
    assert main(argv) == 0
    assert _trials(alone, "pure_pursuit") == _trials(out, "pure_pursuit")
    first = json.loads((alone / "summary.json").read_text())["runs"][0]
    assert first["run_id"] == plain["run_id"] and first["spec"] == plain["spec"]


def test_a_variant_sweep_resumes(capsys, crowd_world, tmp_path):
    out = tmp_path / "cut"
    argv = ["--world", crowd_world, *FAST, "--planner", "blind,pure_pursuit@slow", "--out",
            str(out), "--planner-option", "pure_pursuit@slow.cruise_speed=0.5"]  # fmt: skip
    assert main(argv) == 0
    whole = (out / "trials.jsonl").read_text().splitlines()
    kept = [line for line in whole if not (json.loads(line)["type"] == "run"
                                           and "@slow" in json.loads(line)["run_id"])]  # fmt: skip
    assert len(kept) == len(whole) - 1
    dropped = json.loads(kept.pop())  # and the variant's last trial: the run starts again
    assert dropped["type"] == "trial" and dropped["run_id"].startswith("pure_pursuit@slow/")
    (out / "trials.jsonl").write_text("".join(line + "\n" for line in kept))
    capsys.readouterr()
    assert main(["--resume", "--out", str(out), "--no-progress"]) == 0
    again = (out / "trials.jsonl").read_text().splitlines()
    assert _deterministic(again) == _deterministic(whole)


def _deterministic(lines):
    """Records by (type, run id, trial) without their wall-clock figures."""
    found = {}
    for line in lines:
        r = json.loads(line)
        wall = ("compute_us", "timing", "platform")
        found[r["type"], r["run_id"], r.get("trial")] = {
            k: v for k, v in r.items() if k not in wall
        }
    return found


@pytest.mark.parametrize(
    ("planner", "words"),
    [
        ("pure_pursuit@", ["'pure_pursuit@'", "variant tag", "is empty"]),
        ("pure_pursuit@a.b", ["'a.b'", "letters, digits, '_' and '-'"]),
        ("pure_pursuit@x y", ["'x y'", "letters, digits"]),
        ("pure_pursuit@a@b", ["'a@b'", "letters, digits"]),
        ("pure_pursuit@" + "x" * 41, ["1 to 40"]),
        ("@slow", ["'@slow'", "no planner name before '@'"]),
        ("nosuch@slow", ["unknown planner 'nosuch'", "pure_pursuit"]),
    ],
)
def test_a_bad_variant_is_refused_in_one_line(capsys, crowd_world, tmp_path, planner, words):
    fails_with(capsys, ["--world", crowd_world, *FAST, "--planner", planner,
                        "--out", str(tmp_path / "x")], *words)  # fmt: skip
    assert not (tmp_path / "x").exists()


def test_an_option_for_a_variant_not_in_the_sweep_is_refused(capsys, crowd_world):
    argv = ["--world", crowd_world, *FAST, "--planner", "pure_pursuit,pure_pursuit@slow"]
    fails_with(capsys, [*argv, "--planner-option", "pure_pursuit@fast.cruise_speed=1"],
               "pure_pursuit@fast.cruise_speed", "'pure_pursuit@fast' is not one of the "
               "--planner planners (pure_pursuit, pure_pursuit@slow)")  # fmt: skip
    fails_with(capsys, [*argv, "--planner-option", "pure_pursuit@slow.nosuch=1"],
               "planner 'pure_pursuit@slow' rejects its settings", "nosuch")  # fmt: skip
    # NAME.KEY with only variants of NAME in the sweep names no planner of it.
    fails_with(capsys, ["--world", crowd_world, *FAST, "--planner", "pure_pursuit@slow",
                        "--planner-option", "pure_pursuit.cruise_speed=0.5"],
               "'pure_pursuit' is not one of the --planner planners",
               "(pure_pursuit@slow)")  # fmt: skip


def test_a_planner_name_with_the_variant_mark_cannot_be_registered():
    with pytest.raises(PlannerRegistryError, match="may not hold '@'"):
        register_planner("mine@2", lambda **settings: None)
