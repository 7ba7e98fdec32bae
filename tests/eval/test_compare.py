"""`python -m crowdnav_bench.eval.compare`: two real (tiny) result folders, paired by seed."""

import pytest

from crowdnav_bench.eval import compare
from crowdnav_bench.eval.cli import main as evaluate

FAST = ["--goals", "2", "--peds", "2", "--time-limit", "20", "--no-progress"]


@pytest.fixture(scope="module")
def folders(crowd_world, tmp_path_factory):
    root = tmp_path_factory.mktemp("compare")
    for planner, seeds in (("dwa", "2"), ("pure_pursuit", "2"), ("social_force", "1")):
        argv = ["--world", crowd_world, *FAST, "--seeds", seeds, "--planner", planner]
        assert evaluate([*argv, "--out", str(root / planner)]) == 0
    return root


def test_paired_report_of_two_folders(folders, capsys):
    capsys.readouterr()
    assert compare.main([str(folders / "dwa"), str(folders / "pure_pursuit")]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert lines[2].startswith("A minus B")
    cell = [x for x in lines if "(2 seeds)" in x]
    assert len(cell) == 1 and "crowd_room" in cell[0] and "/2/global" in cell[0], lines
    assert "own " in cell[0] and cell[0].rstrip().endswith(("ahead", "level", "behind"))


def test_refuses_folders_on_other_seeds(folders, capsys):
    assert compare.main([str(folders / "dwa"), str(folders / "social_force")]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1
    assert "seed sets differ: a has [0, 1], b has [0]" in err, err


def test_refuses_a_folder_without_results(folders, tmp_path, capsys):
    assert compare.main([str(folders / "dwa"), str(tmp_path)]) == 2
    assert "has no results" in capsys.readouterr().err


def test_paired_verdicts_on_named_metrics(folders, capsys):
    from crowdnav_bench.eval.compare import DIRECTION

    capsys.readouterr()
    argv = [str(folders / "dwa"), str(folders / "pure_pursuit")]
    assert compare.main([*argv, "--metric", "spl", "--metric", "mean_jerk,stalled_time"]) == 0
    cell = [x for x in capsys.readouterr().out.splitlines() if "(2 seeds)" in x][0]
    parts = cell.split(": ", 1)[1].split("; ")
    assert [p.split()[0] for p in parts] == ["spl", "mean_jerk", "stalled_time"], cell
    for part in parts:
        assert part.endswith(("ahead", "level", "behind")) or "no values" in part, part
    assert DIRECTION["spl"] and not DIRECTION["mean_jerk"]
    assert compare.main([*argv, "--metric", "nonsense"]) == 2
    assert "unknown metric(s) nonsense" in capsys.readouterr().err


def test_a_lower_is_better_metric_turns_the_verdict_round():
    from crowdnav_bench.eval.stats import paired_comparison

    def runs(values, metric):
        return [{"run_id": f"r{s}", "spec": {"seed": s}, "metrics": {"trials": 20, metric: v}}
                for s, v in enumerate(values)]  # fmt: skip

    a, b = [1.0, 1.1, 0.9, 1.0], [2.0, 2.2, 2.1, 1.9]  # A clearly lower
    for metric, verdict in (("stalled_time", "ahead"), ("spl", "behind")):
        from crowdnav_bench.eval.compare import DIRECTION

        got = paired_comparison(runs(a, metric), runs(b, metric), metric=metric,
                                higher_is_better=DIRECTION[metric])  # fmt: skip
        assert got["verdict"] == verdict


def test_one_seed_of_a_suite_scenario_pairs_trial_by_trial(tmp_path, capsys):
    """The interaction suite's protocol runs one seed of fresh-crowd trials: a run-level
    figure is then compared over the trials, not left without a verdict."""
    for planner in ("pure_pursuit", "dwa"):
        argv = ["--world", "frontal_approach", "--peds", "2", "--goals", "3", "--seeds", "1"]
        assert evaluate([*argv, "--planner", planner, "--out", str(tmp_path / planner),
                         "--no-progress"]) == 0  # fmt: skip
    capsys.readouterr()
    folders = [str(tmp_path / "pure_pursuit"), str(tmp_path / "dwa")]
    assert compare.main([*folders, "--metric", "spl,mean_jerk"]) == 0
    cell = [x for x in capsys.readouterr().out.splitlines() if "(1 seeds)" in x][0]
    parts = cell.split(": ", 1)[1].split("; ")
    assert [p.split()[0] for p in parts] == ["spl", "mean_jerk"], cell
    for part in parts:
        assert part.endswith("(one seed: 3 trials paired)"), part
        assert any(f" {v} (one seed" in part for v in ("ahead", "level", "behind")), part
